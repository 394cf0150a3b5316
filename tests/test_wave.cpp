// The wave run: energy, the lattice dispersion relation, momentum, determinism.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdlib>
#include <string>
#include <numbers>
#include <random>

#include "granwave/core/error.hpp"
#include "granwave/core/lattice.hpp"
#include "granwave/core/progress.hpp"
#include "granwave/core/sphere.hpp"
#include "granwave/engine/force_pass.hpp"
#include "granwave/engine/integrator.hpp"
#include "granwave/engine/relaxation.hpp"
#include "granwave/probe/layer_probes.hpp"
#include "granwave/probe/recorder.hpp"
#include "granwave/study/case_setup.hpp"
#include "granwave/study/relax_case.hpp"
#include "granwave/study/wave_experiment.hpp"
#include "test_support.hpp"

#ifdef GRANWAVE_HAVE_OPENMP
#include <omp.h>
#endif

using namespace granwave;

TEST(WaveRun, UndampedWaveEnergyEqualsTheInjectedEnergy) {
  // The reference packing, monodisperse, the whole default run.
  Config config = test::small_case(200);
  config.wave.duration = 1.5e-3;
  Progress quiet(true);
  const Packing packing = build_packing(config);
  const WaveResult r = run_wave(packing, config, quiet);
  const double m = packing.particles.mass[0];
  const double injected = 16 * m * config.wave.velocity * config.wave.velocity / 2;
  EXPECT_NEAR(r.injected_energy / injected, 1.0, 1e-12);
  double worst = 0.0;
  for (std::size_t t = 0; t < r.recording.samples(); ++t) {
    const double wave = r.recording.kinetic[t] + r.recording.elastic[t] - r.elastic_energy0;
    worst = std::max(worst, std::abs(wave / injected - 1.0));
  }
  EXPECT_LT(worst, 1e-3);
  // and the wave did travel: the far half of the packing moved
  double far_speed = 0.0;
  const auto& v = r.recording.layer_velocity;
  for (std::size_t t = 0; t < r.recording.samples(); ++t)
    far_speed = std::max(far_speed, std::abs(v[(t * 200 + 150) * 3 + 2]));
  EXPECT_GT(far_speed, 1e-2 * config.wave.velocity);
}

namespace {

// Frequency of a standing wave cos(q z) in a z-periodic monodisperse lattice, from the zero
// crossings of its modal amplitude.
double standing_wave_frequency(int layers, int mode, double dt) {
  Config config = test::small_case(layers);
  config.packing.boundary_z = "periodic";
  const Packing packing = build_packing(config);
  System s = make_system(packing, config);
  const double d = packing.layer_spacing;
  const double q = 2.0 * std::numbers::pi * mode / (layers * d);
  const double amplitude = 1e-3 * config.packing.overlap();
  std::vector<double> z0(s.particles.size()), shape(s.particles.size());
  for (std::size_t p = 0; p < s.particles.size(); ++p) {
    z0[p] = s.particles.position[p].z;
    shape[p] = std::cos(q * s.particles.layer[p] * d);  // +-1 on layers at the zone boundary
    s.particles.position[p].z += amplitude * shape[p];
  }
  prepare_forces(s, dt);
  auto modal = [&] {
    double sum = 0.0;
    for (std::size_t p = 0; p < s.particles.size(); ++p) sum += (s.particles.position[p].z - z0[p]) * shape[p];
    return sum;
  };
  const double m = packing.particles.mass[0], k = config.contact.stiffness;
  const double omega = 2.0 * std::sqrt(2.0 * k / m) * std::abs(std::sin(q * d / 2.0));
  const int periods = 6;
  const int steps = static_cast<int>(periods * 2.0 * std::numbers::pi / omega / dt) + 10;
  std::vector<double> crossings;
  double previous = modal();
  for (int step = 1; step <= steps; ++step) {
    velocity_verlet_step(s, dt);
    const double now = modal();
    if ((previous > 0) != (now > 0)) crossings.push_back((step - 1 + previous / (previous - now)) * dt);
    previous = now;
  }
  if (crossings.size() < 3) return 0.0;
  const double half_period = (crossings.back() - crossings.front()) / (crossings.size() - 1);
  return std::numbers::pi / half_period;
}

}  // namespace

TEST(WaveRun, StandingWavesFollowTheChainDispersionRelation) {
  const int layers = 40;
  Config config = test::small_case(layers);
  const double m = sphere_mass(config.packing.radius, config.packing.density);
  const double k = config.contact.stiffness;
  const double d = lattice_layer_spacing(config.packing.radius, config.packing.overlap());
  for (int mode : {1, 3, 7, 12, 20}) {
    const double q = 2.0 * std::numbers::pi * mode / (layers * d);
    const double expected = 2.0 * std::sqrt(2.0 * k / m) * std::abs(std::sin(q * d / 2.0));
    const double measured = standing_wave_frequency(layers, mode, 1e-7);
    EXPECT_NEAR(measured / expected, 1.0, 5e-3) << "mode " << mode << " (q d = " << q * d << ")";
  }
}

TEST(WaveRun, LinearMomentumIsConservedInAFullyPeriodicPackingWithFriction) {
  Config config = test::small_case(12, 2.0);
  config.packing.boundary_z = "periodic";
  config.contact.tangential = "linear";
  config.contact.tangential_stiffness = 5e4;
  config.contact.friction = 0.3;
  config.contact.damping = 0.01;
  const Packing packing = build_packing(config);
  System s = make_system(packing, config);
  std::mt19937_64 rng(3);
  std::uniform_real_distribution<double> u(-1e-3, 1e-3);
  for (auto& v : s.particles.velocity) v = {u(rng), u(rng), u(rng)};
  for (auto& w : s.particles.angular_velocity) w = {u(rng) * 1e3, u(rng) * 1e3, u(rng) * 1e3};
  auto momentum = [&] {
    Vec3 P{};
    for (std::size_t p = 0; p < s.particles.size(); ++p) P += s.particles.mass[p] * s.particles.velocity[p];
    return P;
  };
  const Vec3 before = momentum();
  prepare_forces(s, 1e-7);
  // Gross momentum the contacts exchange: sum over steps of sum over pairs |f| dt.
  double exchanged = 0.0;
  const int steps = 3000;
  for (int step = 0; step < steps; ++step) {
    velocity_verlet_step(s, 1e-7);
    if (step % 100 == 0) {
      collect_contacts(s);
      double per_step = 0.0;
      for (const auto& f : s.contacts.force) per_step += norm(f) * 1e-7;
      exchanged += 100 * per_step;
    }
  }
  const Vec3 after = momentum();
  // Pair forces are exactly antisymmetric; what remains is the rounding of the sums.
  EXPECT_GT(exchanged, 0.0);
  EXPECT_LT(norm(after - before), 1e-12 * exchanged);
  // and the contacts did work: velocities changed
  double changed = 0;
  for (const auto& v : s.particles.velocity) changed = std::max(changed, norm(v));
  EXPECT_GT(changed, 0.0);
}

TEST(WaveRun, RecordingIsIdenticalWithOneAndTwoThreads) {
#ifndef GRANWAVE_HAVE_OPENMP
  GTEST_SKIP() << "built without OpenMP";
#else
  Config config = test::small_case(60, 1.0);
  config.wave.duration = 2e-4;
  Progress quiet(true);
  const RelaxedCase relaxed = relax_case(config, quiet);
  const int saved = omp_get_max_threads();
  omp_set_num_threads(1);
  const WaveResult one = run_wave(relaxed.packing, config, quiet);
  omp_set_num_threads(2);
  const WaveResult two = run_wave(relaxed.packing, config, quiet);
  omp_set_num_threads(saved);
  EXPECT_EQ(one.recording.stress, two.recording.stress);
  EXPECT_EQ(one.recording.kinetic, two.recording.kinetic);
  EXPECT_EQ(one.recording.layer_velocity, two.recording.layer_velocity);
#endif
}

TEST(Relaxation, PolydispersePackingEndsBelowItsStopCriterionAndIsSeeded) {
  Config config = test::small_case(40, 2.0);
  Progress quiet(true);
  const RelaxedCase a = relax_case(config, quiet);
  EXPECT_TRUE(a.report.converged);
  EXPECT_LE(a.report.residual_ratio, config.relaxation.force_tolerance);
  EXPECT_LE(a.report.kinetic_ratio, config.relaxation.kinetic_tolerance);
  EXPECT_GT(a.report.steps, 0);
  // It did have to move: the lattice positions were not in equilibrium.
  const Packing start = build_packing(config);
  double moved = 0.0;
  for (std::size_t p = 0; p < start.particles.size(); ++p)
    moved = std::max(moved, norm(a.packing.particles.position[p] - start.particles.position[p]));
  EXPECT_GT(moved, 0.1 * config.packing.overlap());
  // Recomputing the forces of the saved packing confirms the criterion independently.
  System check = make_system(a.packing, config);
  prepare_forces(check, 1e-7);
  EXPECT_LE(max_residual_force(check.particles) / mean_contact_force(check.particles, check.contacts),
            config.relaxation.force_tolerance * 1.0001);
  // Contacts opened, the lattice survived: coordination below 12, well above isostatic 6.
  EXPECT_LT(a.info.coordination_number, 12.0);
  EXPECT_GT(a.info.coordination_number, 8.0);
  // Same seed, same packing, bit for bit; another seed, another packing.
  const RelaxedCase b = relax_case(config, quiet);
  for (std::size_t p = 0; p < a.packing.particles.size(); ++p) {
    ASSERT_EQ(a.packing.particles.position[p].x, b.packing.particles.position[p].x);
    ASSERT_EQ(a.packing.particles.position[p].y, b.packing.particles.position[p].y);
    ASSERT_EQ(a.packing.particles.position[p].z, b.packing.particles.position[p].z);
  }
  config.packing.seed = 2;
  const RelaxedCase c = relax_case(config, quiet);
  EXPECT_NE(a.packing.particles.radius, c.packing.particles.radius);
}

// Steps that also do the next step's opening kick (next_step_follows) must give the numbers of
// plain velocity-Verlet steps, bit for bit, rebuilds of the neighbour list included, in one
// thread or two. A hot,
// polydisperse gas in a 12 x 12 box: pairs inside the box and through its faces, particles that
// cross the periodic faces, and a list that is rebuilt many times.
namespace {

// A gas of the 12 x 12 lattice: a list rebuild every few steps, and a drift along x that takes
// the spheres of the last column (their centres a radius from the face) through it.
System hot_gas(const Packing& packing, const Config& config) {
  System s = make_system(packing, config);
  std::mt19937_64 rng(11);
  std::uniform_real_distribution<double> u(-20.0, 20.0);  // [m/s]
  for (std::size_t p = 0; p < s.particles.size(); ++p)
    if (!s.particles.frozen[p]) s.particles.velocity[p] = {30.0 + u(rng), u(rng), u(rng)};
  prepare_forces(s, 1e-7, nullptr, false);
  return s;
}

Config hot_gas_case(int nx = 12, int ny = 12) {
  Config config = test::small_case(12, 2.0);
  config.packing.nx = nx;
  config.packing.ny = ny;
  return config;
}

}  // namespace

// 12 x 12 x 14 = 2,016 spheres, in blocks of 256 (the last of 224); 5 x 3 x 14 = 210, one
// block whose last group of eight holds two spheres (the vector kicks' short stores).
class FusedKicks : public ::testing::TestWithParam<std::pair<int, int>> {};
INSTANTIATE_TEST_SUITE_P(Stepping, FusedKicks, ::testing::Values(std::pair{12, 12}, std::pair{5, 3}));

TEST_P(FusedKicks, GiveTheSameNumbersAsPlainSteps) {
  const Config config = hot_gas_case(GetParam().first, GetParam().second);
  const Packing packing = build_packing(config);
  ASSERT_EQ(packing.particles.size(), 14u * GetParam().first * GetParam().second);
  auto hot = [&] { return hot_gas(packing, config); };
  const double dt = 1e-7;
  const int steps = 600;
  System plain = hot(), fused = hot();
#ifdef GRANWAVE_HAVE_OPENMP
  const int saved = omp_get_max_threads();
  omp_set_num_threads(1);  // plain steps in one thread, fused ones in two
#endif
  for (int step = 1; step <= steps; ++step) velocity_verlet_step(plain, dt);
#ifdef GRANWAVE_HAVE_OPENMP
  omp_set_num_threads(2);
#endif
  for (int step = 1; step <= steps; ++step) {
    velocity_verlet_step(fused, dt, nullptr, step % 7 != 0 && step < steps);  // synchronised every 7th step
    if (step % 7 == 0) EXPECT_FALSE(fused.stepping.opening_kick_done);
  }
#ifdef GRANWAVE_HAVE_OPENMP
  omp_set_num_threads(saved);
#endif
  EXPECT_FALSE(fused.stepping.opening_kick_done);
  EXPECT_GT(plain.neighbours.builds(), 5u);
  EXPECT_EQ(plain.neighbours.builds(), fused.neighbours.builds());
  ASSERT_EQ(plain.particles.size(), fused.particles.size());
  auto same = [](const Vec3& a, const Vec3& b) { return a.x == b.x && a.y == b.y && a.z == b.z; };
  std::size_t differ = 0;
  for (std::size_t p = 0; p < plain.particles.size(); ++p) {
    differ += !same(plain.particles.position[p], fused.particles.position[p]);
    differ += !same(plain.particles.velocity[p], fused.particles.velocity[p]);
    differ += !same(plain.particles.force[p], fused.particles.force[p]);
  }
  EXPECT_EQ(differ, 0u);
  // and particles crossed the periodic faces (wrapped back: moved by about a box length)
  const System start = hot();
  std::size_t wrapped = 0;
  for (std::size_t p = 0; p < start.particles.size(); ++p) {
    const Vec3 d = plain.particles.position[p] - start.particles.position[p];
    wrapped += std::abs(d.x) > 0.5 * plain.box.length(0) || std::abs(d.y) > 0.5 * plain.box.length(1);
  }
  EXPECT_GT(wrapped, 0u);
}

// Laws that read velocities (dashpots, friction) cannot fuse their kicks into the force pass:
// a step with next_step_follows and no sample leaves its closing kick to the next step's
// opening pass instead. Again the numbers of plain steps, bit for bit: positions, velocities,
// spins, forces, torques and tangential histories, rebuilds included, in one thread or two.
TEST(Stepping, DeferredClosingKicksOfVelocityDependentLawsGiveTheSameNumbersAsPlainSteps) {
  for (const std::string law : {"linear_damped", "hertz_mindlin_friction"}) {
    SCOPED_TRACE(law);
    Config config = hot_gas_case();
    if (law == "linear_damped") {
      config.contact.damping = 0.3;
    } else {
      config.contact.model = "hertz";
      config.contact.youngs_modulus = 1e9;
      config.contact.tangential = "mindlin";
      config.contact.friction = 0.4;
    }
    const Packing packing = build_packing(config);
    System plain = hot_gas(packing, config), deferred = hot_gas(packing, config);
    ASSERT_TRUE(plain.law.reads_velocities());
    const double dt = 1e-7;
    const int steps = 400;
#ifdef GRANWAVE_HAVE_OPENMP
    const int saved = omp_get_max_threads();
    omp_set_num_threads(1);
#endif
    for (int step = 1; step <= steps; ++step) velocity_verlet_step(plain, dt);
#ifdef GRANWAVE_HAVE_OPENMP
    omp_set_num_threads(2);
#endif
    int deferred_steps = 0;
    for (int step = 1; step <= steps; ++step) {
      velocity_verlet_step(deferred, dt, nullptr, step % 7 != 0 && step < steps);  // synchronised every 7th step
      deferred_steps += deferred.stepping.closing_kick_pending;
      EXPECT_FALSE(deferred.stepping.opening_kick_done) << "a law that reads velocities fuses no kick into its pass";
      if (step % 7 == 0) EXPECT_FALSE(deferred.stepping.closing_kick_pending);
    }
#ifdef GRANWAVE_HAVE_OPENMP
    omp_set_num_threads(saved);
#endif
    EXPECT_GT(deferred_steps, steps / 2);
    EXPECT_FALSE(deferred.stepping.closing_kick_pending);
    EXPECT_GT(plain.neighbours.builds(), 5u);
    EXPECT_EQ(plain.neighbours.builds(), deferred.neighbours.builds());
    const Particles &a = plain.particles, &b = deferred.particles;
    ASSERT_EQ(a.size(), b.size());
    auto same = [](const Vec3& u, const Vec3& v) { return u.x == v.x && u.y == v.y && u.z == v.z; };
    std::size_t differ = 0;
    for (std::size_t p = 0; p < a.size(); ++p) {
      differ += !same(a.position[p], b.position[p]) + !same(a.velocity[p], b.velocity[p]) + !same(a.force[p], b.force[p]);
      if (a.has_rotations()) differ += !same(a.angular_velocity[p], b.angular_velocity[p]) + !same(a.torque[p], b.torque[p]);
    }
    EXPECT_EQ(differ, 0u);
    ASSERT_EQ(plain.tangential_history.size(), deferred.tangential_history.size());
    for (std::size_t e = 0; e < plain.tangential_history.size(); ++e)
      differ += !same(plain.tangential_history[e], deferred.tangential_history[e]);
    EXPECT_EQ(differ, 0u);
    if (law == "hertz_mindlin_friction") {
      double spin = 0.0;
      for (const Vec3& w : a.angular_velocity) spin = std::max(spin, norm(w));
      EXPECT_GT(spin, 0.0) << "the gas spins: the torques and the rotation kicks are compared";
    }
  }
}

// At a sample, the pass that closes the step sums the layer velocities and the kinetic energy
// (before it does the next step's opening kick, when fused): the same numbers, bit for bit, as
// a plain step's sample and as summing the particles' velocities afterwards; and they are the
// closed step's mean layer velocities and kinetic energy.
TEST(Stepping, FusedStepsRecordTheVelocitiesOfTheClosedStep) {
  const Config config = hot_gas_case();
  const Packing packing = build_packing(config);
  const LayerGeometry geometry = layer_geometry(packing);
  const int layers = geometry.layers;
  System plain = hot_gas(packing, config), fused = hot_gas(packing, config);
  ForceSample sample_plain, sample_fused;
  sample_plain.geometry = sample_fused.geometry = geometry;
  Recorder record_plain(geometry, 100), record_fused(geometry, 100);
  const double dt = 1e-7;
  const int steps = 300;
  int fused_samples = 0;
  for (int step = 1; step <= steps; ++step) {
    const bool sampling = step % 5 == 0;
    velocity_verlet_step(plain, dt, sampling ? &sample_plain : nullptr);
    velocity_verlet_step(fused, dt, sampling ? &sample_fused : nullptr, step % 7 != 0 && step < steps);
    if (!sampling) continue;
    ASSERT_TRUE(sample_plain.has_motion);
    ASSERT_TRUE(sample_fused.has_motion);
    fused_samples += fused.stepping.opening_kick_done;
    EXPECT_EQ(sample_plain.layer_motion, sample_fused.layer_motion) << "step " << step;
    std::vector<double> after(motion_values(layers));
    motion_sums(plain, layers, after);
    EXPECT_EQ(after, sample_plain.layer_motion) << "step " << step;
    record_plain.sample(plain, sample_plain, step * dt);
    record_fused.sample(fused, sample_fused, step * dt);  // velocities half a step on: from the pass
    // the physics: the closed step's kinetic energy and mean layer velocities
    const Recording& r = record_plain.recording();
    EXPECT_NEAR(r.kinetic.back(), kinetic_energy(plain.particles), 1e-12 * kinetic_energy(plain.particles));
    std::vector<double> mean(3 * static_cast<std::size_t>(layers));
    layer_velocity(plain.particles, geometry, mean);
    for (std::size_t k = 0; k < mean.size(); ++k)
      EXPECT_NEAR(r.layer_velocity[r.layer_velocity.size() - mean.size() + k], mean[k], 1e-12 * 50.0);
  }
  EXPECT_GT(fused_samples, 30) << "samples of fused steps";
  EXPECT_GT(plain.neighbours.builds(), 5u);
  EXPECT_EQ(record_plain.recording().kinetic, record_fused.recording().kinetic);
  EXPECT_EQ(record_plain.recording().layer_velocity, record_fused.recording().layer_velocity);
  EXPECT_EQ(record_plain.recording().stress, record_fused.recording().stress);
  EXPECT_EQ(record_plain.recording().elastic, record_fused.recording().elastic);
}

// ---- the blow-up check: no false alarm without a kick, still quick on a real blow-up

TEST(WaveBlowUp, ARunWithoutAKickOrWithATinyOneIsNotABlowUp) {
  for (const double v : {0.0, 1e-12}) {
    Config config = test::small_case(30);
    config.wave.velocity = v;
    Progress quiet(true);
    WaveResult r;
    ASSERT_NO_THROW(r = run_wave(build_packing(config), config, quiet)) << "velocity " << v;
    EXPECT_EQ(r.steps, wave_steps(config));
    EXPECT_EQ(r.recording.samples(), static_cast<std::size_t>(wave_samples(config)));
  }
}

TEST(WaveBlowUp, AnUnstableStepStopsTheRunWithinAFewSamplesAndAdvisesASmallerStep) {
  for (const double v : {0.0, 1e-3}) {
    Config config = test::small_case(20);
    config.wave.duration = 2e-3;
    config.wave.time_step = 1e-5;  // 2.7x the stability limit (validation refuses it; called directly here)
    config.wave.sample_interval = 1e-5;
    config.wave.velocity = v;
    Progress quiet(true);
    try {
      run_wave(build_packing(config), config, quiet);
      FAIL() << "the unstable run did not stop (velocity " << v << ")";
    } catch (const InstabilityError& e) {
      const std::string m = e.what();
      const auto at = m.find("(step ");
      ASSERT_NE(at, std::string::npos) << m;
      EXPECT_LT(std::atol(m.c_str() + at + 6), 100) << m;
      const auto tried = m.find("try wave.time_step = ");
      ASSERT_NE(tried, std::string::npos) << m;
      const double suggested = std::strtod(m.c_str() + tried + 21, nullptr);
      EXPECT_GT(suggested, 0.0) << m;
      EXPECT_LE(suggested, 0.5 * config.wave.time_step) << m;  // never a larger step than the one that failed
    }
  }
}
