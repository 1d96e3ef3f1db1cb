#!/usr/bin/env bash
# Installs what is missing, builds roboplace, and runs the main job: plans the default scene and
# writes the plan (out/plan.json) and its report (out/plan.html).
set -euo pipefail
cd "$(dirname "$0")/.."
bash scripts/install-deps.sh
cmake -S . -B build -DCMAKE_BUILD_TYPE=Release -DROBOPLACE_BUILD_TESTS=OFF -DROBOPLACE_BUILD_BENCHMARKS=OFF \
  -DPython3_EXECUTABLE=/usr/bin/python3
cmake --build build -j "$(nproc)" --target roboplace
mkdir -p out
./build/app/roboplace plan data/scenes/phantom_dual_kr6.yaml -o out/plan.json --report out/plan.html
