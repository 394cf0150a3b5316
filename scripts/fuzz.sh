#!/usr/bin/env bash
# Builds the libFuzzer targets of fuzz/ with clang (Debian's clang-14) in build-fuzz, with
# AddressSanitizer + UndefinedBehaviorSanitizer, and fuzzes each for a bounded time over its seed
# corpus in fuzz/corpus/. Fails if a target crashes, leaks, runs out of memory, hangs or trips a
# sanitizer in granwave's code (for fuzz_packing, libhdf5's own bugs are only warnings: below).
#
#   scripts/fuzz.sh                 # install deps, build, fuzz each target for FUZZ_TIME s
#   scripts/fuzz.sh --corpus-only   # only replay the seed corpus and fuzz/findings/ once
#   FUZZ_TIME=600 scripts/fuzz.sh   # fuzz longer
#
# Targets (fuzz/*.cpp; seeds in fuzz/corpus/<name>, <name> = target less "fuzz_"):
#   fuzz_config          granwave::parse_config on arbitrary text (dictionary fuzz/config.dict)
#   fuzz_packing         granwave::load_packing on arbitrary bytes. Most mutations hit libhdf5's
#                        own parser, and Debian's libhdf5 1.10.8 crashes, hangs and leaks on
#                        some corrupted files. So this target runs in libFuzzer's fork mode
#                        (fuzzing goes on after a failure), fuzz/triage.py replays each crash
#                        and fails the run only for granwave's bugs (crash in granwave's code
#                        or on granwave's memory); libhdf5's own crashes and hangs are listed
#                        as warnings, its leaks suppressed (fuzz/lsan.supp).
#   fuzz_packing_fields  granwave::load_packing on valid HDF5 files whose attributes/datasets
#                        the input replaces (types, shapes, values): granwave's reader logic.
#   fuzz_hdf5_structure  load_packing, read_case_data and describe_file on valid packing and
#                        results files whose HDF5 structure the input changes: datatypes (class,
#                        size, byte order, float layout), dataspaces, attributes and objects
#                        added/removed/retyped, the checksum kept, dropped or recomputed.
# The repository's corpus is read, never written: new inputs go to build-fuzz/corpus/<name>/
# (the first corpus folder given to libFuzzer), and a failing input is saved as
# build-fuzz/artifacts/<target>/crash-* (or leak-*, oom-*, timeout-*). Reproduce one with
#   build-fuzz/fuzz/fuzz_config build-fuzz/artifacts/fuzz_config/crash-...
# Known failing inputs that wait for a fix live in fuzz/findings/<name>/ (replayed only by
# --corpus-only); once fixed, move them to fuzz/corpus/<name>/ as regression seeds. To fold new
# interesting inputs into a seed folder without growing it much:
#   build-fuzz/fuzz/<target> -merge=1 fuzz/corpus/<name> build-fuzz/corpus/<name>
# Environment knobs: FUZZ_TIME (seconds per target, default 60), FUZZ_BUILD (default
# build-fuzz), FUZZ_TARGETS (default all four), JOBS (build jobs, default nproc).
set -euo pipefail
cd "$(dirname "$0")/.."

corpus_only=0
for arg in "$@"; do
  case "$arg" in
    --corpus-only) corpus_only=1 ;;
    *) echo "fuzz.sh: unknown option $arg (use --corpus-only)" >&2; exit 2 ;;
  esac
done

build="${FUZZ_BUILD:-build-fuzz}"
time_per_target="${FUZZ_TIME:-60}"
targets=(${FUZZ_TARGETS:-fuzz_config fuzz_packing fuzz_packing_fields fuzz_hdf5_structure})
jobs="${JOBS:-$(nproc)}"

scripts/install-deps.sh --fuzz

start=$SECONDS
# No OpenMP (libomp is not needed by the parsers, and the fuzzers are single-threaded), no
# tests or benchmarks: only the library and the fuzz targets are built.
cmake -S . -B "$build" -DCMAKE_CXX_COMPILER=clang++ -DCMAKE_BUILD_TYPE=RelWithDebInfo \
  -DGRANWAVE_FUZZ=ON -DGRANWAVE_SANITIZE=address,undefined -DGRANWAVE_OPENMP=OFF \
  -DGRANWAVE_TESTS=OFF -DGRANWAVE_BENCH=OFF -DGRANWAVE_PYTHON=OFF
cmake --build "$build" -j "$jobs" --target "${targets[@]}"
echo "fuzz: build took $((SECONDS - start)) s"

symbolizer=$(command -v llvm-symbolizer || command -v llvm-symbolizer-14 || true)
if [[ -n "$symbolizer" ]]; then export ASAN_SYMBOLIZER_PATH="$symbolizer"; fi
export ASAN_OPTIONS="${ASAN_OPTIONS:-detect_leaks=1:strict_string_checks=1:check_initialization_order=1}"
export UBSAN_OPTIONS="${UBSAN_OPTIONS:-print_stacktrace=1:halt_on_error=1}"
export LSAN_OPTIONS="${LSAN_OPTIONS:-suppressions=$PWD/fuzz/lsan.supp:print_suppressions=0}"
# Scratch files of fuzz_packing go to a private temporary folder, removed at the end.
scratch_tmp=$(mktemp -d)
trap 'rm -rf "$scratch_tmp"' EXIT
export TMPDIR="$scratch_tmp"

failed=()
hangs=()
for t in "${targets[@]}"; do
  name=${t#fuzz_}
  seeds="fuzz/corpus/$name"
  work="$build/corpus/$name"
  artifacts="$build/artifacts/$t/"
  rm -rf "$artifacts"
  mkdir -p "$work" "$artifacts"
  options=(-timeout=10 -rss_limit_mb=2048 -artifact_prefix="$artifacts" -print_final_stats=1)
  if [[ -f "fuzz/$name.dict" ]]; then options+=(-dict="fuzz/$name.dict"); fi
  if [[ $corpus_only -eq 1 ]]; then
    # Replays every seed (and every saved finding) once, no mutation.
    inputs=("$seeds")
    if [[ -d "fuzz/findings/$name" ]]; then inputs+=("fuzz/findings/$name"); fi
    echo "fuzz: $t replaying ${inputs[*]}"
    if ! "$build/fuzz/$t" "${options[@]}" -runs=0 "${inputs[@]}"; then failed+=("$t"); fi
    continue
  fi
  triage=0
  if [[ $t == fuzz_packing ]]; then
    # Fork mode: a child that crashes, hangs or runs out of memory has its input saved and
    # fuzzing goes on; fuzz/triage.py then replays each saved crash and fails the run only for
    # granwave's bugs, not for those inside libhdf5 on its own memory (Debian's 1.10.8 has
    # known ones on corrupted files, which granwave cannot fix).
    options+=(-timeout=5 -fork=1 -ignore_timeouts=1 -ignore_ooms=1 -ignore_crashes=1)
    triage=1
  fi
  echo "fuzz: $t for $time_per_target s over $seeds (new inputs in $work)"
  # timeout: a safety net if libFuzzer itself wedges (its -max_total_time is the real bound).
  status=0
  timeout --signal=TERM --kill-after=30 "$((time_per_target + 120))" \
    "$build/fuzz/$t" "${options[@]}" -max_total_time="$time_per_target" "$work" "$seeds" || status=$?
  if [[ $triage -eq 1 ]]; then
    # libFuzzer's exit status reports the ignored failures too: judge by the saved inputs.
    found=()
    for f in "$artifacts"crash-* "$artifacts"leak-* "$artifacts"oom-*; do
      if [[ -e $f ]]; then found+=("$f"); fi
    done
    if [[ ${#found[@]} -gt 0 ]]; then
      echo "fuzz: $t: triage of ${#found[@]} failing inputs"
      python3 fuzz/triage.py "$build/fuzz/$t" "${found[@]}" | tee "$build/artifacts/$t.triage.txt" || failed+=("$t")
    elif [[ $status -ne 0 ]] && ! compgen -G "${artifacts}timeout-*" >/dev/null; then
      failed+=("$t")  # failed without saving an input: libFuzzer itself went wrong
    fi
    for f in "$artifacts"timeout-*; do
      if [[ -e $f ]]; then hangs+=("$f"); fi
    done
  elif [[ $status -ne 0 ]]; then
    failed+=("$t")
  fi
done

if [[ ${#hangs[@]} -gt 0 ]]; then
  echo "fuzz: warning: inputs that hang (libhdf5 on corrupted files, see fuzz/README.md): ${hangs[*]}" >&2
fi
if [[ ${#failed[@]} -gt 0 ]]; then
  echo "fuzz: FAILED: ${failed[*]}; the inputs are in $build/artifacts/" >&2
  ls -l "$build"/artifacts/*/ >&2 || true
  # last, what the triage blamed on granwave (with the start of each report)
  for t in "${failed[@]}"; do
    if [[ -f "$build/artifacts/$t.triage.txt" ]]; then grep -E "^triage: (granwave|\|)" "$build/artifacts/$t.triage.txt" >&2 || true; fi
  done
  exit 1
fi
echo "fuzz: ${targets[*]}: no crash found in granwave"
