#!/usr/bin/env bash
# The main job on a fresh Debian 12 machine: install what is missing, build in Release (the
# command-line tool and, when pybind11 and Python's headers are there, the Python module the
# README's Python lines use: PYTHONPATH=build/python), run the paper's experiment on the digital
# twin with figures. Results: out/paper/latest/.
set -euo pipefail
cd "$(dirname "$0")/.."
bash scripts/install-deps.sh
cmake -S . -B build -DCMAKE_BUILD_TYPE=Release -DCADAPT_BUILD_TESTS=OFF -DCADAPT_BUILD_BENCHMARKS=OFF
targets=(cadapt_cli)
# The module is a target only when CMake found Python 3 and pybind11 (CMakeLists.txt).
if grep -q '^CADAPT_HAS_PYTHON_MODULE:INTERNAL=ON' build/CMakeCache.txt; then
  targets+=(cadapt_python)
else
  echo "run-paper: Python 3 headers or pybind11 not found: the Python module is not built" >&2
fi
cmake --build build -j"$(nproc)" --target "${targets[@]}"
./build/cadapt simulate "$@"
