#!/usr/bin/env bash
# Runs clang-tidy with the checked-in .clang-tidy on the project's sources (core/, planner/,
# report/, app/: every .cc that the build compiles there, and the project headers they include),
# with the compile commands of a configured build folder. Every enabled check is an error: the
# script exits non-zero on any finding. The tests, benchmarks, fuzzers and the Python module are
# not checked. Usage: scripts/clang-tidy.sh [BUILD_DIR]   (default build; configured by
# scripts/test.sh or the README's cmake line, which export compile_commands.json)
# ROBOPLACE_JOBS sets the parallelism (default 2).
set -euo pipefail
cd "$(dirname "$0")/.."
build_dir="${1:-build}"
jobs="${ROBOPLACE_JOBS:-2}"
if ! command -v run-clang-tidy-14 >/dev/null; then
  echo "clang-tidy: run-clang-tidy-14 not found (apt-get install clang-tidy)" >&2
  exit 2
fi
if [[ ! -f "$build_dir/compile_commands.json" ]]; then
  echo "clang-tidy: $build_dir/compile_commands.json not found: configure the build first" >&2
  exit 2
fi
root="$(pwd)"
start=$(date +%s)
# The file regex selects the translation units by their path; the header filter of .clang-tidy
# selects which of their headers are reported. -quiet: without clang-tidy's counts of the
# suppressed warnings (those of third-party headers).
run-clang-tidy-14 -quiet -j "$jobs" -p "$build_dir" -clang-tidy-binary clang-tidy-14 \
  "^$root/(core|planner|report|app)/.*\.cc$"
echo "clang-tidy: no findings ($(($(date +%s) - start)) s)"
