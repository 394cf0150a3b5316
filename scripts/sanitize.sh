#!/usr/bin/env bash
# Builds granwave with AddressSanitizer + UndefinedBehaviorSanitizer (GCC) in build-asan and runs
# the unit tests there through ctest, bounded in time. Any sanitizer report fails the test that
# triggered it (UBSan halts on the first error, ASan/LeakSanitizer always do), so a green run
# means no memory error, leak or undefined behaviour was seen by the suite.
#
#   scripts/sanitize.sh                   # install deps, configure, build, test
#   scripts/sanitize.sh -R Config         # extra arguments go to ctest (here: only Config.*)
#
# What it runs: the whole ctest suite except the LAMMPS comparison (needs the reference code and
# is slow; scripts/test.sh runs it) and the interrupted-and-resumed study (two whole reference
# studies, over 4 minutes under ASan; the study's code runs sanitized in Mpi.PaperOnTwoRanks...). Build type RelWithDebInfo (-O2 -g, line numbers in reports):
# Debug + ASan would make the physics tests much slower for no extra checks.
# Environment knobs:
#   GRANWAVE_SANITIZE        sanitizer list (default address,undefined)
#   GRANWAVE_SANITIZE_BUILD  build folder (default build-asan)
#   SANITIZE_TEST_TIMEOUT    seconds per test without its own TIMEOUT (default 600; the gtest
#                            cases set 600 themselves)
#   SANITIZE_TOTAL_TIMEOUT   seconds for the whole ctest run (default 2400; it took 616 s in CI
#                            with 321 tests, before the reference tests of issue 17)
#   JOBS                     parallel build/test jobs (default nproc)
set -euo pipefail
cd "$(dirname "$0")/.."

sanitizers="${GRANWAVE_SANITIZE:-address,undefined}"
build="${GRANWAVE_SANITIZE_BUILD:-build-asan}"
jobs="${JOBS:-$(nproc)}"

scripts/install-deps.sh

start=$SECONDS
# No Python module: a sanitized extension cannot load into Debian's unsanitized python3 (the
# ASan runtime must come first); the module's C++ is the study code tested here through the CLI.
cmake -S . -B "$build" -DCMAKE_BUILD_TYPE=RelWithDebInfo -DGRANWAVE_SANITIZE="$sanitizers" \
  -DGRANWAVE_TESTS=ON -DGRANWAVE_BENCH=OFF -DGRANWAVE_PYTHON=OFF
cmake --build "$build" -j "$jobs"
echo "sanitize: build took $((SECONDS - start)) s"

# detect_leaks: LeakSanitizer (checked as root here and in CI; it needs ptrace, which some
# container seccomp profiles forbid: there, set ASAN_OPTIONS=detect_leaks=0 by hand).
# abort_on_error / halt_on_error: the first report ends the process with a non-zero status.
export ASAN_OPTIONS="${ASAN_OPTIONS:-detect_leaks=1:abort_on_error=1:strict_string_checks=1:detect_stack_use_after_return=1:check_initialization_order=1}"
export UBSAN_OPTIONS="${UBSAN_OPTIONS:-print_stacktrace=1:halt_on_error=1}"
# The MPI tests run granwave under mpirun with leak detection off: OpenMPI keeps memory until
# exit in plugins it has unloaded by then (reports without a module to suppress by). The same
# granwave code is leak-checked by the single-process tests.
export LSAN_OPTIONS="${LSAN_OPTIONS:-}"

start=$SECONDS
limit="${SANITIZE_TOTAL_TIMEOUT:-2400}"
status=0
timeout --signal=TERM --kill-after=30 "$limit" \
  ctest --test-dir "$build" --output-on-failure -j "$jobs" --timeout "${SANITIZE_TEST_TIMEOUT:-600}" \
    -E '^Lammps\.|^OutputFolder\.AnInterruptedPaper' "$@" || status=$?
echo "sanitize: tests took $((SECONDS - start)) s"
if [[ $status -eq 124 || $status -eq 137 ]]; then
  echo "sanitize: FAILED: the sanitized test run took over $limit s (SANITIZE_TOTAL_TIMEOUT)" >&2
fi
exit "$status"
