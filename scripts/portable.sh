#!/usr/bin/env bash
# The portable path: granwave built without -march=native (-DGRANWAVE_NATIVE=OFF: x86-64
# baseline code, none of the AVX-512 kernels of the force pass) in build-portable, and the tests
# of the force kernels and the physics run on it: the contact laws (two spheres, tangential
# spring, and the law evaluators of tests/test_contact_laws.cpp where it exists), the force pass,
# lattice, neighbour list and polydispersity, time stepping and relaxation, the wave run and its
# blow-up check, the slab decomposition (one process and under mpirun), and the independent
# references of tests/test_reference.cpp, test_physics_reference.cpp, test_neighbour_safety.cpp,
# test_engine_stress.cpp and test_engine_drift.cpp (every kernel path against a brute-force
# long-double evaluation: on this build, the portable paths). The LAMMPS comparison is left to
# scripts/test.sh (90 s here, and the reference tests check the same kernels more closely). Not the whole suite: scripts/test.sh runs that on the native build,
# and this step must stay within a few minutes of CI on 2 cores.
#
#   scripts/portable.sh                # install deps, configure, build the tests below, run them
#   scripts/portable.sh -R Stepping    # extra arguments go to ctest (a -R of them replaces the selection)
#
# A new test file of contact laws or physics: add its executable to `targets`; its suite is
# selected when its name holds Contact, Law, Hertz, Mindlin, Rolling, Reference or Physics.
# Environment knobs:
#   GRANWAVE_PORTABLE_BUILD  build folder (default build-portable)
#   JOBS                     parallel build/test jobs (default nproc)
set -euo pipefail
cd "$(dirname "$0")/.."

build="${GRANWAVE_PORTABLE_BUILD:-build-portable}"
jobs="${JOBS:-$(nproc)}"
built=()
targets=(granwave test_contact test_contact_laws test_lattice test_wave test_slab_domain test_reference
         test_physics_reference test_neighbour_safety test_engine_stress test_engine_drift)
suites='TwoSpheres|TangentialSpring|ForcePass|InterleavedXyz|NeighbourList|FccLattice|Polydispersity'
suites+='|Stepping|Relaxation|WaveRun|WaveBlowUp|SlabDomain|EngineStress|EngineDrift|EngineNeighbours|HotGranularGas|FusedKicks|LoveWeberStressOfAHandBuiltPacking'
suites+='|[A-Za-z]*(Contact|Law|Hertz|Mindlin|Rolling|Reference|Physics)[A-Za-z]*'

scripts/install-deps.sh

start=$SECONDS
cmake -S . -B "$build" -DCMAKE_BUILD_TYPE=Release -DGRANWAVE_NATIVE=OFF -DGRANWAVE_TESTS=ON -DGRANWAVE_BENCH=OFF
for target in "${targets[@]}"; do
  if [[ $target == granwave || -f tests/$target.cpp ]]; then built+=("$target"); fi
done
cmake --build "$build" -j "$jobs" --target "${built[@]}"
echo "portable: build took $((SECONDS - start)) s"

# The suites above (with or without a parametrisation prefix, e.g. EveryLawAndPacking/ForcePass),
# one process (mpi.SlabDomain.*: under mpirun); tests of executables not built here
# (test_<file>_NOT_BUILT) do not match.
start=$SECONDS
ctest --test-dir "$build" --output-on-failure -j "$jobs" -R "^(mpi\.)?([A-Za-z]+/)?(${suites})\." "$@"
echo "portable: tests took $((SECONDS - start)) s"
