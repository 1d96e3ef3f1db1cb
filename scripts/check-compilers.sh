#!/usr/bin/env bash
# Checks that a clang build plans the same bytes as the GCC build: builds the roboplace program
# alone with clang++ (Release, as scripts/test.sh builds it) in build-clang, plans
# data/scenes/phantom_dual_kr6.yaml and data/scenes/paper_ronna.yaml with --json from both
# builds and compares the outputs and the exit codes. timing.solver_seconds, the one wall time in
# a plan (docs/plan-format.md), is left out of the comparison.
# Usage: scripts/check-compilers.sh [GCC_BUILD_DIR]   (default build; its roboplace is used as is)
# ROBOPLACE_JOBS sets the build parallelism (default: the number of cores).
set -euo pipefail
cd "$(dirname "$0")/.."
gcc_build="${1:-build}"
clang_build=build-clang
jobs="${ROBOPLACE_JOBS:-$(nproc)}"
scenes=(phantom_dual_kr6 paper_ronna)
if ! command -v clang++ >/dev/null; then
  echo "check-compilers: clang++ not found (apt-get install clang)" >&2
  exit 2
fi
if [[ ! -x "$gcc_build/app/roboplace" ]]; then
  echo "check-compilers: $gcc_build/app/roboplace not found: build it first (scripts/test.sh)" >&2
  exit 2
fi
start=$(date +%s)
cmake -S . -B "$clang_build" -DCMAKE_CXX_COMPILER=clang++ -DCMAKE_BUILD_TYPE=Release \
  -DROBOPLACE_BUILD_TESTS=OFF -DROBOPLACE_BUILD_BENCHMARKS=OFF -DROBOPLACE_BUILD_PYTHON=OFF \
  > /dev/null
cmake --build "$clang_build" -j "$jobs" --target roboplace
built=$(date +%s)

out="$clang_build/check-compilers"
mkdir -p "$out"
failed=()
for scene in "${scenes[@]}"; do
  for compiler in gcc clang; do
    build="$gcc_build"
    [[ $compiler == clang ]] && build="$clang_build"
    # A plan whose verification fails exits 1 and still writes its JSON: the code is compared too.
    status=0
    "$build/app/roboplace" plan "data/scenes/$scene.yaml" --json > "$out/$scene.$compiler.raw.json" \
      || status=$?
    echo "exit $status" > "$out/$scene.$compiler.json"
    grep -v '"solver_seconds":' "$out/$scene.$compiler.raw.json" >> "$out/$scene.$compiler.json"
  done
  if cmp "$out/$scene.gcc.json" "$out/$scene.clang.json"; then
    echo "check-compilers: $scene: GCC and clang plan the same bytes"
  else
    failed+=("$scene")
    diff "$out/$scene.gcc.json" "$out/$scene.clang.json" | head -20 >&2 || true
  fi
done
end=$(date +%s)
echo "check-compilers: clang build $((built - start)) s, plans $((end - built)) s"
if ((${#failed[@]})); then
  echo "check-compilers: GCC and clang plan different bytes for ${failed[*]} (outputs in $out/)" >&2
  exit 1
fi
