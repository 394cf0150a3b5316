#!/usr/bin/env bash
# Installs the Debian packages granwave needs to build, test and draw its figures.
# Idempotent: packages already present are not reinstalled, and apt is not touched at all
# when everything is there. Usage: scripts/install-deps.sh [--bench] [--fuzz]
#   --bench  also installs the reference code (Debian's lammps) for benchmarks/comparisons.
#   --fuzz   also installs clang with libFuzzer and its sanitizer runtimes (clang-14 on Debian 12)
#            and llvm-symbolizer, for scripts/fuzz.sh.
set -euo pipefail

packages=(
  build-essential cmake pkg-config git
  libeigen3-dev libfftw3-dev libhdf5-dev libtomlplusplus-dev libcli11-dev
  libfmt-dev libspdlog-dev libgtest-dev libgmock-dev libbenchmark-dev
  python3 python3-dev python3-numpy python3-h5py python3-matplotlib python3-pytest pybind11-dev
  python3-h5netcdf netcdf-bin   # tests: results.h5 read as netCDF (its dimension scales)
  libopenmpi-dev openmpi-bin
)
for flag in "$@"; do
  case "$flag" in
    --bench) packages+=(lammps) ;;
    # libclang-rt-14-dev: libFuzzer and the ASan/UBSan runtimes (only recommended by clang-14).
    --fuzz) packages+=(clang libclang-rt-14-dev llvm-14) ;;
    *) echo "install-deps: unknown option $flag (use --bench, --fuzz)" >&2; exit 2 ;;
  esac
done

missing=()
for p in "${packages[@]}"; do
  if ! dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed"; then
    missing+=("$p")
  fi
done

if [[ ${#missing[@]} -eq 0 ]]; then
  echo "install-deps: all ${#packages[@]} packages present"
  exit 0
fi

echo "install-deps: installing ${missing[*]}"
SUDO=""
if [[ $(id -u) -ne 0 ]]; then SUDO="sudo"; fi
export DEBIAN_FRONTEND=noninteractive
$SUDO apt-get update -qq
$SUDO apt-get install -y -qq --no-install-recommends "${missing[@]}"
