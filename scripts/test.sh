#!/usr/bin/env bash
# Installs the dependencies, builds granwave and runs the whole test suite through ctest.
set -euo pipefail
cd "$(dirname "$0")/.."
scripts/install-deps.sh --bench   # LAMMPS too: tests compare against it
cmake -S . -B build -DCMAKE_BUILD_TYPE=Release -DGRANWAVE_TESTS=ON
cmake --build build -j "$(nproc)"
ctest --test-dir build --output-on-failure -j "$(nproc)"
