// Google Benchmark micro-benchmarks of the hot loop: force pass, neighbour-list build, and one
// whole velocity-Verlet step, on the monodisperse FCC packing (4 x 4 x 200 and 40 x 40 x 200).
// Reported per particle (items/s = particle-steps/s). Run: build/granwave_bench
#include <benchmark/benchmark.h>

#include "granwave/engine/force_pass.hpp"
#include "granwave/engine/integrator.hpp"
#include "granwave/probe/recorder.hpp"
#include "granwave/study/case_setup.hpp"

#ifdef GRANWAVE_HAVE_OPENMP
#include <omp.h>
#endif

using namespace granwave;

namespace {

// law 0: the linear reference spring; 1: Hertz; 2: Hertz + Mindlin + friction 0.5, with the
// moduli of bench/cases/hertz_mindlin_large.toml (k_n = 1e5 N/m at the lattice overlap)
System make(int n_side, int layers, int law = 0) {
  Config c;
  c.packing.nx = c.packing.ny = n_side;
  c.packing.layers = layers;
  if (law > 0) {
    c.contact.model = "hertz";
    c.contact.youngs_modulus = 4.1926274578121e9;
    c.contact.poisson_ratio = 0.25;
  }
  if (law > 1) {
    c.contact.tangential = "mindlin";
    c.contact.friction = 0.5;
  }
  System s = make_system(build_packing(c), c);
  prepare_forces(s, c.wave.time_step);
  // a small kick so that the force pass sees a moving packing
  for (std::size_t p = 0; p < s.particles.size(); ++p)
    if (s.particles.layer[p] == 0) s.particles.velocity[p].z = 1e-3;
  return s;
}

void threads(const benchmark::State& state) {
#ifdef GRANWAVE_HAVE_OPENMP
  omp_set_num_threads(static_cast<int>(state.range(1)));
#else
  (void)state;
#endif
}

void BM_ForcePass(benchmark::State& state) {
  threads(state);
  System s = make(static_cast<int>(state.range(0)), 200, static_cast<int>(state.range(2)));
  for (auto _ : state) {
    compute_forces(s, 1e-7);
    benchmark::DoNotOptimize(s.particles.force.data());
  }
  state.SetItemsProcessed(state.iterations() * static_cast<long>(s.particles.size()));
}

void BM_NeighbourBuild(benchmark::State& state) {
  threads(state);
  System s = make(static_cast<int>(state.range(0)), 200);
  for (auto _ : state) {
    s.neighbours.build(s.particles, s.box);
    benchmark::DoNotOptimize(s.neighbours.indices().data());
  }
  state.SetItemsProcessed(state.iterations() * static_cast<long>(s.particles.size()));
}

void BM_Step(benchmark::State& state) {
  threads(state);
  System s = make(static_cast<int>(state.range(0)), 200);
  for (auto _ : state) velocity_verlet_step(s, 1e-7);
  state.SetItemsProcessed(state.iterations() * static_cast<long>(s.particles.size()));
}

// Steps as a wave run takes them between samples: each does the next one's opening kick.
void BM_StepFused(benchmark::State& state) {
  threads(state);
  System s = make(static_cast<int>(state.range(0)), 200);
  for (auto _ : state) velocity_verlet_step(s, 1e-7, nullptr, true);
  velocity_verlet_step(s, 1e-7);
  state.SetItemsProcessed(state.iterations() * static_cast<long>(s.particles.size()));
}

// Sampled steps as a wave run takes them: the force pass also sums the layer stress, elastic
// energy, layer velocities and kinetic energy, and does the next step's opening kick.
void BM_StepSampled(benchmark::State& state) {
  threads(state);
  System s = make(static_cast<int>(state.range(0)), 200);
  ForceSample sample;
  sample.geometry.layers = 200;
  sample.geometry.volume = 1.0;
  for (auto _ : state) velocity_verlet_step(s, 1e-7, &sample, true);
  velocity_verlet_step(s, 1e-7);
  state.SetItemsProcessed(state.iterations() * static_cast<long>(s.particles.size()));
}

// The recorder's share of a sample that the force pass did not close (the sample at t = 0, and
// laws with damping or tangential forces): a pass over the velocities for the layer sums, and
// the append.
void BM_RecorderSample(benchmark::State& state) {
  threads(state);
  System s = make(static_cast<int>(state.range(0)), 200);
  ForceSample sample;
  sample.geometry.layers = 200;
  sample.geometry.volume = 1.0;
  compute_forces(s, 1e-7, 0.0, &sample);
  Recorder recorder(sample.geometry, 1);
  for (auto _ : state) {
    recorder.recording() = Recording{};
    recorder.recording().layers = 200;
    recorder.sample(s, sample, 0.0);
    benchmark::DoNotOptimize(recorder.recording().kinetic.data());
  }
  state.SetItemsProcessed(state.iterations() * static_cast<long>(s.particles.size()));
}

}  // namespace

// args: spheres per layer side, threads (BM_ForcePass: and the law, as make's)
BENCHMARK(BM_ForcePass)
    ->Args({4, 1, 0})
    ->Args({40, 1, 0})
    ->Args({40, 2, 0})
    ->Args({4, 1, 1})
    ->Args({40, 1, 1})
    ->Args({4, 1, 2})
    ->Args({40, 1, 2})
    ->Unit(benchmark::kMicrosecond);
BENCHMARK(BM_NeighbourBuild)->Args({4, 1})->Args({40, 1})->Unit(benchmark::kMillisecond);
BENCHMARK(BM_Step)->Args({4, 1})->Args({40, 1})->Args({40, 2})->Unit(benchmark::kMicrosecond);
BENCHMARK(BM_StepFused)->Args({4, 1})->Args({40, 1})->Args({40, 2})->Unit(benchmark::kMicrosecond);
BENCHMARK(BM_StepSampled)->Args({4, 1})->Args({40, 1})->Unit(benchmark::kMicrosecond);
BENCHMARK(BM_RecorderSample)->Args({4, 1})->Args({40, 1})->Unit(benchmark::kMicrosecond);
BENCHMARK_MAIN();
