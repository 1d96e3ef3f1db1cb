#!/usr/bin/env bash
# Builds the libFuzzer targets (clang, ASan + UBSan) in build-fuzz and runs each for SECONDS
# (default 60), starting from its seed corpus fuzz/corpus/<target>/. New inputs go to
# build-fuzz/corpus/<target>/ (the tree is left alone); a crash leaves its input in
# build-fuzz/artifacts/<target>/ and makes the script fail. Usage: scripts/fuzz.sh [SECONDS]
# ROBOPLACE_JOBS sets the build parallelism (default: the number of cores);
# ROBOPLACE_FUZZERS limits the targets (default "scene urdf plan_json repl");
# ROBOPLACE_SANITIZED_TESTS names test modules ("core", "core planner", ...) to build in the same
# sanitized tree and run under ASan + UBSan before fuzzing (default none; .ci/run runs "core").
set -euo pipefail
cd "$(dirname "$0")/.."
seconds="${1:-60}"
build_dir=build-fuzz
jobs="${ROBOPLACE_JOBS:-$(nproc)}"
targets=(${ROBOPLACE_FUZZERS:-scene urdf plan_json repl})
test_modules=(${ROBOPLACE_SANITIZED_TESTS:-})
if ! command -v clang++ >/dev/null; then
  echo "fuzz: clang++ not found (apt-get install clang libclang-rt-14-dev)" >&2
  exit 2
fi
start=$(date +%s)
cmake -S . -B "$build_dir" -DCMAKE_CXX_COMPILER=clang++ -DCMAKE_BUILD_TYPE=RelWithDebInfo \
  -DCMAKE_CXX_FLAGS_RELWITHDEBINFO="-O1 -gline-tables-only -DNDEBUG" -DROBOPLACE_BUILD_FUZZERS=ON \
  -DROBOPLACE_BUILD_TESTS=ON -DROBOPLACE_BUILD_BENCHMARKS=OFF
# Only the targets named are built: the test binaries not asked for stay unbuilt.
test_targets=()
for module in "${test_modules[@]}"; do test_targets+=("roboplace_${module}_tests"); done
cmake --build "$build_dir" -j "$jobs" --target "${targets[@]/#/roboplace_fuzz_}" "${test_targets[@]}"
echo "fuzz: built in $(($(date +%s) - start)) s"

if ((${#test_targets[@]})); then
  # The unit tests of those modules, every sanitizer report fatal, leaks included. ctest lists
  # the unbuilt binaries as <target>_NOT_BUILT; those are left out, and so are the Slurm tests
  # (they run the roboplace executable, which this build does not make).
  tests_start=$(date +%s)
  ASAN_OPTIONS="detect_leaks=1:detect_stack_use_after_return=1:check_initialization_order=1:strict_init_order=1" \
    UBSAN_OPTIONS="print_stacktrace=1:halt_on_error=1" \
    ctest --test-dir "$build_dir" --output-on-failure -j "$jobs" -E '_NOT_BUILT$' -LE slurm
  echo "fuzz: ${test_modules[*]} tests under ASan + UBSan in $(($(date +%s) - tests_start)) s"
fi

export ASAN_OPTIONS="detect_leaks=1:allocator_may_return_null=1"
export UBSAN_OPTIONS="print_stacktrace=1:halt_on_error=1"
failed=()
for target in "${targets[@]}"; do
  corpus="$build_dir/corpus/$target"
  artifacts="$build_dir/artifacts/$target"
  mkdir -p "$corpus" "$artifacts"
  log="$build_dir/fuzz-$target.log"
  # -rss_limit_mb: the loaders may legitimately use a few hundred MB on a large mesh.
  if "$build_dir/fuzz/roboplace_fuzz_$target" "$corpus" "fuzz/corpus/$target" \
      -max_total_time="$seconds" -timeout=30 -rss_limit_mb=4096 -max_len=65536 \
      -print_final_stats=1 -artifact_prefix="$artifacts/" >"$log" 2>&1; then
    status=ok
  else
    status=FAILED
    failed+=("$target")
  fi
  runs=$(sed -n 's/^stat::number_of_executed_units: *//p' "$log" | tail -1)
  rate=$(sed -n 's/^stat::average_exec_per_sec: *//p' "$log" | tail -1)
  cov=$(grep -o 'cov: [0-9]*' "$log" | tail -1)
  echo "fuzz: $target: $status, ${runs:-?} runs in ${seconds} s (${rate:-?} exec/s), ${cov:-cov: ?}, log $log"
  if [[ $status == FAILED ]]; then
    grep -m 5 -E 'ERROR|runtime error|deadly signal|Test unit written' "$log" >&2 || true
  fi
done
if ((${#failed[@]})); then
  echo "fuzz: crashes in ${failed[*]}; inputs in $build_dir/artifacts/" >&2
  exit 1
fi
