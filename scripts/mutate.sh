#!/usr/bin/env bash
# Mutation testing: applies each mutant of scripts/mutants.toml to the source, rebuilds (in its
# own build folder, build-mutate, incrementally) and runs the tests; a mutant is killed when a
# test fails. Not part of CI (.ci/run): it takes tens of minutes. See scripts/README-mutate.md.
#
#   scripts/mutate.sh              every mutant
#   scripts/mutate.sh --only ID    one mutant (repeatable)
#   scripts/mutate.sh --list       the list: id, state (ok / stale / ambiguous), file, description
#
# Options: --jobs N (build and ctest, default 2), --build-dir DIR (default build-mutate),
# --no-full (skip the whole-suite stage), --full-explained (give the mutants that mutants.toml
# explains, as equivalent (`why`) or as a known gap (`gap`), the whole suite too; by default they
# get their own room's tests only).
#
# Before the mutants, the tests of their rooms run once on the unmutated source; the run stops
# if one fails (it would kill every mutant of its room).
# Per mutant: stage 1 builds only the targets behind its own tests (`tests` in mutants.toml) and
# runs those (stopping at the first failure); a survivor of stage 1 gets stage 2, a full build
# and the rest of the suite, stopping at
# the first failure. A build that fails is counted as "did not compile", not as killed. A
# snippet that no longer occurs exactly once is reported "stale" (or "ambiguous"): the source
# moved on and the entry is to be re-pointed.
#
# The source is always restored: each mutated file is copied aside first and put back after
# the mutant (and on exit or interrupt, by a trap); at the end `git diff` must show src/ clean.
set -uo pipefail
cd "$(dirname "$0")/.."
ROOT=$(pwd)
PY=/usr/bin/python3
HELPER="$PY scripts/mutants.py"
JOBS=2
BUILD=build-mutate
FULL=1
FULL_EXPLAINED=0
LIST=0
ONLY=()
ROOM_TIMEOUT=${GRANWAVE_MUTATE_ROOM_TIMEOUT:-900}
SUITE_TIMEOUT=${GRANWAVE_MUTATE_SUITE_TIMEOUT:-1200}

while [[ $# -gt 0 ]]; do
  case "$1" in
    --only) ONLY+=("$2"); shift 2 ;;
    --list) LIST=1; shift ;;
    --jobs) JOBS="$2"; shift 2 ;;
    --build-dir) BUILD="$2"; shift 2 ;;
    --no-full) FULL=0; shift ;;
    --full-explained) FULL_EXPLAINED=1; shift ;;
    -h|--help) sed -n '2,25p' "$0"; exit 0 ;;
    *) echo "mutate.sh: unknown option '$1' (see --help)" >&2; exit 2 ;;
  esac
done

$HELPER check || { echo "mutate.sh: scripts/mutants.toml is malformed" >&2; exit 2; }

if [[ $LIST == 1 ]]; then
  n=0
  while IFS=$'\t' read -r id file st tests why desc; do
    n=$((n + 1))
    printf '%-34s %-9s %-44s %s%s\n' "$id" "$st" "$file" "$desc" "$(case $why in 1) echo ' [explained as equivalent]' ;; 2) echo ' [known gap]' ;; esac)"
  done < <($HELPER tsv)
  echo "$n mutants"
  exit 0
fi

if ! git diff --quiet -- src/ || [[ -n $(git status --porcelain -- src/) ]]; then
  echo "mutate.sh: src/ has uncommitted changes; commit or stash them first (the runner checks with git diff that it left src/ as it found it)" >&2
  exit 2
fi

START=$(date +%s)
WORK=$(mktemp -d "${TMPDIR:-/tmp}/granwave-mutate.XXXXXX")
LOGS="$BUILD/mutate-logs"
CURRENT_FILE=""  # the file mutated right now (restored by restore_current)
CURRENT_OBJ=""

# The object of a library source in the build tree (Unix Makefiles and Ninja use the same path).
object_of() { echo "$BUILD/CMakeFiles/granwave_lib.dir/$1.o"; }

save_current() {
  CURRENT_FILE="$1"
  cp -p "$CURRENT_FILE" "$WORK/original"
  CURRENT_OBJ=""
  local obj
  obj=$(object_of "$CURRENT_FILE")
  if [[ $CURRENT_FILE == *.cpp && -f $obj ]]; then
    # The object of the unmutated source: put back afterwards (newer than the source, so it is
    # not compiled again; the library is re-archived and the targets relinked).
    CURRENT_OBJ="$obj"
    cp -p "$obj" "$WORK/original.o"
    [[ -f $obj.d ]] && cp -p "$obj.d" "$WORK/original.o.d"
  fi
}

restore_current() {
  [[ -n $CURRENT_FILE ]] || return 0
  cp -p "$WORK/original" "$CURRENT_FILE"
  if [[ -n $CURRENT_OBJ ]]; then
    cp -p "$WORK/original.o" "$CURRENT_OBJ"
    [[ -f $WORK/original.o.d ]] && cp -p "$WORK/original.o.d" "$CURRENT_OBJ.d"
    touch "$CURRENT_OBJ"
  else
    touch "$CURRENT_FILE"  # a header (or no object yet): what was compiled with the mutant is older
  fi
  CURRENT_FILE=""
  CURRENT_OBJ=""
}

on_exit() {
  restore_current
  rm -rf "$WORK"
}
trap on_exit EXIT
trap 'echo; echo "mutate.sh: interrupted; source restored" >&2; exit 130' INT TERM

mkdir -p "$BUILD"
if [[ ! -f $BUILD/CMakeCache.txt ]]; then
  echo "== configuring $BUILD"
  cmake -S . -B "$BUILD" -DCMAKE_BUILD_TYPE=Release -DGRANWAVE_TESTS=ON -DGRANWAVE_BENCH=OFF > "$WORK/configure.log" 2>&1 ||
    { cat "$WORK/configure.log"; echo "mutate.sh: configure failed" >&2; exit 2; }
fi
mkdir -p "$LOGS"
echo "== building the unmutated source in $BUILD"
if ! cmake --build "$BUILD" -j "$JOBS" > "$LOGS/baseline-build.log" 2>&1; then
  tail -30 "$LOGS/baseline-build.log"
  echo "mutate.sh: the unmutated source does not build" >&2
  exit 2
fi

# Runs ctest with the given arguments; prints the failed entries (one per line) to $2's file.
# Returns 0 when every selected test passed, 1 when some failed, 2 when none ran.
run_ctest() {
  local limit="$1" failed_file="$2" log="$3"
  shift 3
  timeout -k 20 "$limit" ctest --test-dir "$BUILD" -j "$JOBS" --output-on-failure "$@" > "$log" 2>&1
  local rc=$?
  sed -n '/The following tests FAILED:/,$p' "$log" | sed -n 's/^[[:space:]]*[0-9]\{1,\} - \(.*\) (\(.*\))$/\1 (\2)/p' | sed 's/  # GetParam() = [^(]*(/ (/' > "$failed_file"
  if [[ $rc == 124 || $rc == 137 ]]; then
    echo "ctest ran past ${limit}s (timeout)" >> "$failed_file"
    return 1
  fi
  if grep -q "No tests were found" "$log"; then return 2; fi
  [[ $rc == 0 ]] && return 0
  [[ -s $failed_file ]] || echo "ctest exit $rc" > "$failed_file"
  return 1
}

declare -a IDS FILES STATES TESTS WHYS DESCS
while IFS=$'\t' read -r id file st tests why desc; do
  if [[ ${#ONLY[@]} -gt 0 ]]; then
    keep=0
    for o in "${ONLY[@]}"; do [[ $o == "$id" ]] && keep=1; done
    [[ $keep == 1 ]] || continue
  fi
  IDS+=("$id"); FILES+=("$file"); STATES+=("$st"); TESTS+=("$tests"); WHYS+=("$why"); DESCS+=("$desc")
done < <($HELPER tsv)
if [[ ${#ONLY[@]} -gt 0 && ${#IDS[@]} -ne ${#ONLY[@]} ]]; then
  echo "mutate.sh: --only names a mutant that is not in scripts/mutants.toml (see --list)" >&2
  exit 2
fi

N=${#IDS[@]}

# The rooms' tests must pass on the unmutated source: a test that fails anyway would "kill"
# every mutant of its room (stage 1 stops at the first failure).
rooms=""
for ((k = 0; k < N; ++k)); do
  [[ ${STATES[k]} == ok ]] || continue
  case "|$rooms|" in *"|(${TESTS[k]})|"*) ;; *) rooms="${rooms:+$rooms|}(${TESTS[k]})" ;; esac
done
if [[ -n $rooms ]]; then
  echo "== the rooms' tests on the unmutated source"
  run_ctest "$SUITE_TIMEOUT" "$WORK/failed" "$LOGS/baseline-rooms.log" -R "$rooms"
  if [[ $? == 1 ]]; then
    sed 's/^/   /' "$WORK/failed"
    echo "mutate.sh: these tests fail without any mutant (see $LOGS/baseline-rooms.log); fix them first, or every mutant of their rooms would count as killed" >&2
    exit 2
  fi
fi

declare -a RESULT DETAIL SECONDS_TAKEN
for ((k = 0; k < N; ++k)); do
  id=${IDS[k]}; file=${FILES[k]}
  t0=$(date +%s)
  printf '[%2d/%d] %-34s ' $((k + 1)) "$N" "$id"
  if [[ ${STATES[k]} != ok ]]; then
    RESULT[k]=${STATES[k]}
    DETAIL[k]="the original snippet does not occur exactly once in $file: re-point the entry"
    SECONDS_TAKEN[k]=0
    echo "${RESULT[k]}"
    continue
  fi
  save_current "$file"
  $HELPER apply "$id" || { restore_current; RESULT[k]=stale; DETAIL[k]="could not apply"; echo stale; continue; }
  targets=$($HELPER targets "$BUILD" "${TESTS[k]}")
  # shellcheck disable=SC2086
  if ! cmake --build "$BUILD" -j "$JOBS" --target $targets > "$LOGS/$id.build.log" 2>&1; then
    restore_current
    RESULT[k]="did-not-compile"
    DETAIL[k]="see $LOGS/$id.build.log"
  else
    run_ctest "$ROOM_TIMEOUT" "$WORK/failed" "$LOGS/$id.room.log" --stop-on-failure -R "${TESTS[k]}"
    rc=$?
    if [[ $rc == 1 ]]; then
      RESULT[k]=killed
      DETAIL[k]="room: $(head -3 "$WORK/failed" | paste -sd ';' | sed 's/;/; /g')"
    elif [[ $rc == 2 ]]; then
      RESULT[k]="no-tests"
      DETAIL[k]="its tests regex selects no ctest entry"
    else
      RESULT[k]=survived-room
      DETAIL[k]=""
    fi
    restore_current
  fi
  SECONDS_TAKEN[k]=$(( $(date +%s) - t0 ))
  echo "${RESULT[k]} (${SECONDS_TAKEN[k]} s)${DETAIL[k]:+  ${DETAIL[k]}}"
done

# Stage 2: the whole suite for the survivors of their own room's tests.
for ((k = 0; k < N; ++k)); do
  [[ ${RESULT[k]} == survived-room ]] || continue
  id=${IDS[k]}
  if [[ $FULL == 0 ]] || [[ ${WHYS[k]} != 0 && $FULL_EXPLAINED == 0 ]]; then
    RESULT[k]=survived
    case ${WHYS[k]} in
      1) DETAIL[k]="equivalent: $($HELPER field "$id" why)" ;;
      2) DETAIL[k]="KNOWN GAP (not equivalent): $($HELPER field "$id" gap)" ;;
      *) DETAIL[k]="room tests only (--no-full)" ;;
    esac
    continue
  fi
  t0=$(date +%s)
  printf '[whole suite] %-34s ' "$id"
  save_current "${FILES[k]}"
  $HELPER apply "$id"
  if ! cmake --build "$BUILD" -j "$JOBS" > "$LOGS/$id.full-build.log" 2>&1; then
    restore_current
    RESULT[k]="did-not-compile"
    DETAIL[k]="whole build: see $LOGS/$id.full-build.log"
  else
    run_ctest "$SUITE_TIMEOUT" "$WORK/failed" "$LOGS/$id.suite.log" --stop-on-failure -E "${TESTS[k]}"
    rc=$?
    restore_current
    if [[ $rc == 1 ]]; then
      RESULT[k]=killed
      DETAIL[k]="whole suite: $(head -3 "$WORK/failed" | paste -sd ';' | sed 's/;/; /g')"
    else
      RESULT[k]=survived
      case ${WHYS[k]} in
        1) DETAIL[k]="equivalent: $($HELPER field "$id" why)" ;;
        2) DETAIL[k]="KNOWN GAP (not equivalent): $($HELPER field "$id" gap)" ;;
        *) DETAIL[k]="UNEXPLAINED: no test fails" ;;
      esac
    fi
  fi
  SECONDS_TAKEN[k]=$(( SECONDS_TAKEN[k] + $(date +%s) - t0 ))
  echo "${RESULT[k]} ($(( $(date +%s) - t0 )) s)"
done
restore_current

echo
echo "== mutants"
killed=0; survived=0; explained=0; gaps=0; unexplained=0; stale=0; nocompile=0; notests=0
for ((k = 0; k < N; ++k)); do
  printf '%-16s %-34s %-44s %s\n' "${RESULT[k]}" "${IDS[k]}" "${FILES[k]#src/granwave/}" "${DESCS[k]}"
  [[ -n ${DETAIL[k]} ]] && printf '%16s %s\n' "" "${DETAIL[k]}"
  case "${RESULT[k]}" in
    killed) killed=$((killed + 1)) ;;
    survived) survived=$((survived + 1))
      case ${WHYS[k]} in 1) explained=$((explained + 1)) ;; 2) gaps=$((gaps + 1)) ;; *) unexplained=$((unexplained + 1)) ;; esac ;;
    stale|ambiguous) stale=$((stale + 1)) ;;
    did-not-compile) nocompile=$((nocompile + 1)) ;;
    no-tests) notests=$((notests + 1)) ;;
  esac
done
scored=$((killed + survived + stale + notests))
echo
echo "== score"
echo "mutants: $N; killed $killed, survived $survived ($explained explained as equivalent, $gaps known gaps, $unexplained unexplained), stale $stale, no tests $notests, did not compile $nocompile (not scored)"
if [[ $scored -gt 0 ]]; then
  echo "mutation score: $killed / $scored = $(awk -v k=$killed -v n=$scored 'BEGIN { printf "%.1f", 100 * k / n }') % killed (stale and no-test entries count as not killed)"
  nonequiv=$((scored - explained))
  [[ $nonequiv -gt 0 ]] && echo "without the equivalent mutants: $killed / $nonequiv = $(awk -v k=$killed -v n=$nonequiv 'BEGIN { printf "%.1f", 100 * k / n }') %"
fi
echo "wall time: $(( $(date +%s) - START )) s"

# The tree must be as it was.
if ! git diff --quiet -- src/ || [[ -n $(git status --porcelain -- src/) ]]; then
  echo "mutate.sh: src/ DIFFERS FROM THE COMMIT after the run; git diff -- src/ shows how" >&2
  git diff --stat -- src/ >&2
  exit 3
fi
echo "source tree clean (git diff -- src/ is empty)"
[[ $unexplained == 0 && $stale == 0 && $notests == 0 ]]
