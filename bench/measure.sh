#!/usr/bin/env bash
# Wall time per particle-step and peak memory of LAMMPS (serial) and granwave (--threads 1, 2)
# on the bench cases; a measurement aid until the benchmark script proper exists.
#
#   bench/measure.sh [GRANWAVE_BINARY] [WORKDIR] [CASES...]     (defaults: build/granwave,
#                                                                out/bench-measure, paper large)
#
# Per case: granwave relax -> packing.h5 -> packing.data (bench/packing_to_lammps.py); then
# /usr/bin/time -v on 'lmp -in bench/lammps/in.wave' and on 'granwave run --packing' with the
# same steps and recording (sigma_zz per layer + kinetic energy every 10 steps in both).
# Prints one line per run: case, code, threads, particles, steps, loop seconds, ns per
# particle-step, max RSS [MiB]. LAMMPS: 'Loop time of'; granwave: results.h5 stepping_seconds.
set -euo pipefail
here="$(cd "$(dirname "$0")" && pwd)"
gw="$(realpath "${1:-$here/../build/granwave}")"
work="${2:-$here/../out/bench-measure}"
shift $(( $# > 2 ? 2 : $# )) || true
cases=("$@")
[[ ${#cases[@]} -gt 0 ]] || cases=(paper large)
py=/usr/bin/python3
lmp=/usr/bin/lmp
mkdir -p "$work"

rss_mib() { awk -F': ' '/Maximum resident set size/ {printf "%.1f", $2/1024}' "$1"; }

printf "%-6s %-8s %7s %9s %6s %10s %12s %9s\n" case code threads particles steps loop_s ns/p-step rss_MiB
for c in "${cases[@]}"; do
  case_file="$here/cases/$c.toml"
  d="$work/$c"
  mkdir -p "$d"
  "$gw" relax "$case_file" --out "$d/relax" --force --quiet > "$d/relax.log" 2>&1
  "$py" "$here/packing_to_lammps.py" "$d/relax/packing.h5" "$d/packing.data" > /dev/null
  read -r n layers steps every skin < <("$py" - "$d/relax/packing.h5" "$case_file" <<'EOF'
import sys, tomllib, h5py
with h5py.File(sys.argv[1]) as f:
    n, layers = len(f["radius"]), int(f.attrs["layers"])
with open(sys.argv[2], "rb") as f:
    cfg = tomllib.load(f)
w = cfg["wave"]
print(n, layers, round(w["duration"] / w["time_step"]), round(w["sample_interval"] / w["time_step"]),
      cfg.get("neighbours", {}).get("skin", 0.05) * cfg["packing"]["radius"])
EOF
)
  mkdir -p "$d/lammps"
  OMP_NUM_THREADS=1 /usr/bin/time -v -o "$d/lammps/time.txt" "$lmp" -in "$here/lammps/in.wave" \
    -log "$d/lammps/log.lammps" -screen none -var data "$d/packing.data" -var out "$d/lammps" \
    -var steps "$steps" -var layers "$layers" -var every "$every" -var skin "$skin"
  loop=$(awk '/^Loop time of/ {t=$4} END {print t}' "$d/lammps/log.lammps")
  printf "%-6s %-8s %7s %9s %6s %10.3f %12.1f %9s\n" "$c" lammps 1 "$n" "$steps" "$loop" \
    "$(awk -v t="$loop" -v n="$n" -v s="$steps" 'BEGIN {print 1e9*t/(n*s)}')" "$(rss_mib "$d/lammps/time.txt")"
  for t in 1 2; do
    out="$d/granwave-t$t"
    /usr/bin/time -v -o "$d/granwave-t$t.time.txt" "$gw" run "$case_file" --packing "$d/relax/packing.h5" \
      --out "$out" --force --quiet --threads "$t" > "$d/granwave-t$t.log" 2>&1
    secs=$("$py" -c "import h5py,sys; print(h5py.File(sys.argv[1]).attrs['stepping_seconds'])" "$out/results.h5")
    printf "%-6s %-8s %7s %9s %6s %10.3f %12.1f %9s\n" "$c" granwave "$t" "$n" "$steps" "$secs" \
      "$(awk -v t="$secs" -v n="$n" -v s="$steps" 'BEGIN {print 1e9*t/(n*s)}')" "$(rss_mib "$d/granwave-t$t.time.txt")"
  done
done
