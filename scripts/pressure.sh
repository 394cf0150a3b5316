#!/usr/bin/env bash
# The second study: random Hertz-Mindlin packings of glass beads at five pressures (10 kPa ..
# 10 MPa), three seeds each; P and S speeds against pressure beside the affine, relaxed and
# Walton/Digby theories; tables and figures in out/pressure (about 7 minutes on one core).
# Extra arguments go to `granwave study pressure` (e.g. --seeds 5, --pressures 1e4,1e5, --out DIR).
set -euo pipefail
cd "$(dirname "$0")/.."
scripts/install-deps.sh
cmake -S . -B build -DCMAKE_BUILD_TYPE=Release
cmake --build build -j "$(nproc)" --target granwave
build/granwave study pressure --out out/pressure --force "$@"
