#!/usr/bin/env bash
# The main job: installs the dependencies, builds granwave, and reproduces the reference study
# (four packings: relax, excite, record, analyse) with its table and figures in out/paper.
# Extra arguments go to `granwave paper` (e.g. --seeds 5, --out DIR).
set -euo pipefail
cd "$(dirname "$0")/.."
scripts/install-deps.sh
cmake -S . -B build -DCMAKE_BUILD_TYPE=Release
cmake --build build -j "$(nproc)" --target granwave
build/granwave paper --out out/paper --force "$@"
