#!/usr/bin/env bash
# The main job on a fresh Debian 12 machine: install what is missing, build in Release, run the
# paper's experiment on the digital twin with figures. Results: out/paper/latest/.
set -euo pipefail
cd "$(dirname "$0")/.."
bash scripts/install-deps.sh
cmake -S . -B build -DCMAKE_BUILD_TYPE=Release -DCADAPT_BUILD_TESTS=OFF -DCADAPT_BUILD_BENCHMARKS=OFF
cmake --build build -j"$(nproc)" --target cadapt_cli
./build/cadapt simulate "$@"
