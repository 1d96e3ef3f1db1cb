#!/usr/bin/env bash
# Installs what is missing, builds roboplace (Release) with its tests and benchmarks, and runs
# the whole test suite. Usage: scripts/test.sh [BUILD_DIR]
# The tests and benchmarks are switched on explicitly, so a build folder configured without them
# (scripts/quickstart.sh) is reconfigured, and ctest fails when it finds no test to run.
set -euo pipefail
cd "$(dirname "$0")/.."
build_dir="${1:-build}"
bash scripts/install-deps.sh
cmake -S . -B "$build_dir" -DCMAKE_BUILD_TYPE=Release \
  -DROBOPLACE_BUILD_TESTS=ON -DROBOPLACE_BUILD_BENCHMARKS=ON
cmake --build "$build_dir" -j "$(nproc)"
ctest --test-dir "$build_dir" --output-on-failure --no-tests=error -j "$(nproc)"
