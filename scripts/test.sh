#!/usr/bin/env bash
# Installs what is missing, builds roboplace (Release) with its tests and benchmarks, and runs
# the whole test suite, then builds examples/plan_scene against the installed package and runs
# it. Usage: scripts/test.sh [BUILD_DIR]
# The tests and benchmarks are switched on explicitly, so a build folder configured without them
# (scripts/quickstart.sh) is reconfigured, and ctest fails when it finds no test to run.
set -euo pipefail
cd "$(dirname "$0")/.."
build_dir="${1:-build}"
bash scripts/install-deps.sh
# The Python module too (python/), built for Debian's python3 whatever python3 comes first on the
# PATH, so that ctest runs its tests.
cmake -S . -B "$build_dir" -DCMAKE_BUILD_TYPE=Release \
  -DROBOPLACE_BUILD_TESTS=ON -DROBOPLACE_BUILD_BENCHMARKS=ON -DROBOPLACE_WERROR=ON \
  -DROBOPLACE_BUILD_PYTHON=ON -DPython3_EXECUTABLE=/usr/bin/python3
cmake --build "$build_dir" -j "$(nproc)"
ctest --test-dir "$build_dir" --output-on-failure --no-tests=error -j "$(nproc)"
# The installed package, as a C++ user links it: examples/plan_scene built against it, run on
# the installed default scene.
install_dir="$build_dir/install-check"
rm -rf "$install_dir" "$build_dir/example-check"
cmake --install "$build_dir" --prefix "$install_dir" > /dev/null
cmake -S examples/plan_scene -B "$build_dir/example-check" -DCMAKE_BUILD_TYPE=Release \
  -DCMAKE_PREFIX_PATH="$(cd "$install_dir" && pwd)" > /dev/null
cmake --build "$build_dir/example-check" -j "$(nproc)" > /dev/null
"$build_dir/example-check/plan_scene" "$install_dir/share/roboplace/scenes/phantom_dual_kr6.yaml"
