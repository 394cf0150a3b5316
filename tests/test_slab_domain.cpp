// Slab decomposition (parallel/slab_domain.hpp) against one process, on a hot granular gas that
// makes the decomposition work: particles cross slab faces (migration), neighbour lists are
// rebuilt every few steps, ghosts come and go. The whole state after the run must equal the
// one-process state bit for bit, on any number of ranks.
//
// The frictional gas (tangential and rolling springs, spins) checks that the histories migrate.
//
// Run as ctest entries under mpirun with 2 and 3 ranks (tests/CMakeLists.txt), and by
// gtest_discover_tests as one process (where the domain is the whole packing).
#include <gtest/gtest.h>

#include <random>

#include "granwave/core/error.hpp"
#include "granwave/engine/force_pass.hpp"
#include "granwave/engine/integrator.hpp"
#include "granwave/parallel/communicator.hpp"
#include "granwave/parallel/slab_domain.hpp"

using namespace granwave;

namespace {

const Communicator* g_world = nullptr;

// 4 x 4 x 18 spheres of radius 0.5 mm on a 1.5 mm grid (gaps of 0.5 mm), periodic in x and y,
// free in z, random velocities up to 6 m/s: a gas with collisions, the same on every rank.
// skin: the neighbour list's (0.05 mm: rebuilt every few steps); along_z: the velocities along
// z only (columns of spheres that collide head on).
// frictional: denser (1.15 mm grid) and softer (2e4 N/m), tangential springs with Coulomb
// friction and rolling resistance, random spins up to 6000 rad/s, and columns streaming up and
// down at about 4 m/s: particles change rank while their springs are stretched, both ways.
// hertz_upper_sizes: Hertz springs (E* = 1e8 Pa), the spheres of the lower 12 layers all of one
// radius and those above of their own (the lower ranks' slabs are monodisperse, the packing not).
System hot_gas(double damping, double skin = 0.05e-3, bool along_z = false, bool frictional = false,
               bool hertz_upper_sizes = false) {
  System s;
  const double spacing = frictional ? 1.15e-3 : 1.5e-3, r = 0.5e-3;
  s.box.lo = {0.0, 0.0, 0.0};
  s.box.hi = {4 * spacing, 4 * spacing, 18 * spacing};
  s.box.periodic = {true, true, false};
  std::mt19937_64 rng(11);
  std::uniform_real_distribution<double> u(-1.0, 1.0), jitter(-0.1, 0.1);
  for (int l = 0; l < 18; ++l)
    for (int j = 0; j < 4; ++j)
      for (int i = 0; i < 4; ++i) {
        const double size = r * (1.0 + 0.1 * jitter(rng));
        s.particles.add({(i + 0.5 + jitter(rng)) * spacing, (j + 0.5 + jitter(rng)) * spacing, (l + 0.5) * spacing},
                        hertz_upper_sizes ? (l < 12 ? 0.47e-3 : size) : size, 2000.0, l, false);
        s.particles.velocity.back() = along_z ? Vec3{0.0, 0.0, 6.0 * u(rng)} : Vec3{6.0 * u(rng), 6.0 * u(rng), 6.0 * u(rng)};
        if (frictional) {
          // neighbouring columns stream up and down past each other: long frictional contacts
          // that cross the slab faces both ways
          s.particles.velocity.back() = {2.0 * u(rng), 2.0 * u(rng), ((i + j) % 2 ? 4.0 : -4.0) + 2.0 * u(rng)};
          s.particles.angular_velocity.back() = {6e3 * u(rng), 6e3 * u(rng), 6e3 * u(rng)};
        }
      }
  if (!frictional) s.particles.drop_rotations();
  s.law.normal = LinearSpring{frictional ? 2e4 : 1e5};
  if (hertz_upper_sizes) s.law.normal = HertzSpring{1e8};
  if (frictional) {
    s.law.tangential = LinearTangential{5e4, 0.3};
    s.law.rolling = SdsRolling{2e4, 0.0, 0.1};
  }
  if (damping > 0.0) s.law.damping = ConstantViscous{damping};
  s.neighbours = NeighbourList(skin);
  prepare_forces(s, 1e-7, nullptr, false);
  return s;
}

void expect_same_state(const SlabDomain::State& d, const System& reference) {
  const Particles& p = reference.particles;
  ASSERT_EQ(d.position.size(), p.size());
  std::size_t differing = 0;
  for (std::size_t i = 0; i < p.size(); ++i) {
    for (int a = 0; a < 3; ++a) {
      differing += d.position[i][a] != p.position[i][a];
      differing += d.velocity[i][a] != p.velocity[i][a];
      differing += d.force[i][a] != p.force[i][a];
    }
  }
  EXPECT_EQ(differing, 0u) << "components that differ from the one-process run";
  if (!p.has_rotations()) return;
  ASSERT_EQ(d.angular_velocity.size(), p.size());
  ASSERT_EQ(d.torque.size(), p.size());
  differing = 0;
  for (std::size_t i = 0; i < p.size(); ++i)
    for (int a = 0; a < 3; ++a)
      differing += (d.angular_velocity[i][a] != p.angular_velocity[i][a]) + (d.torque[i][a] != p.torque[i][a]);
  EXPECT_EQ(differing, 0u) << "spin and torque components that differ from the one-process run";
  // the springs: the non-zero histories of one process's list, pair by pair
  const NeighbourList& nl = reference.neighbours;
  std::size_t k = 0, springs = 0;
  differing = 0;
  for (std::uint32_t a = 0; a < nl.rows(); ++a)
    for (std::uint32_t slot = 0; slot < nl.count(a); ++slot) {
      const std::size_t e = slot * nl.stride() + a;
      const Vec3 t = reference.tangential_history[e], r = reference.rolling_history[e];
      if (is_positive_zero(t) && is_positive_zero(r)) continue;
      ++springs;
      if (k >= d.first.size() || d.first[k] != a || d.second[k] != nl.indices()[e]) {
        ++differing;
        continue;
      }
      for (int c = 0; c < 3; ++c) differing += (d.history[k][c] != t[c]) + (d.rolling_history[k][c] != r[c]);
      ++k;
    }
  EXPECT_EQ(k, d.first.size()) << "springs one process does not have";
  EXPECT_EQ(differing, 0u) << "springs that differ from the one-process run";
  EXPECT_GT(springs, 10u) << "the gas must hold stretched springs at the end for this check to mean anything";
}

void gas_run(double damping, double skin = 0.05e-3, bool along_z = false, bool frictional = false,
             bool hertz_upper_sizes = false) {
  const Communicator& comm = *g_world;
  constexpr double dt = 1e-7;
  constexpr int steps = 10000;
  System one = hot_gas(damping, skin, along_z, frictional, hertz_upper_sizes);
  SlabDomain domain(comm, one);
  ForceSample sample_one, sample_many;
  sample_one.geometry.layers = sample_many.geometry.layers = 18;
  sample_one.geometry.volume = sample_many.geometry.volume = 1.0;
  LayerSums sums_one, sums_many;
  double worst = 0.0;
  for (int step = 1; step <= steps; ++step) {
    const bool sampling = step % 100 == 0;
    velocity_verlet_step(one, dt, sampling ? &sample_one : nullptr);
    EXPECT_FALSE(domain.step(dt, sampling ? &sample_many : nullptr, false));
    if (sampling) {
      sums_one.fill(one, sample_one, 18);
      domain.layer_sums(sample_many, 18, sums_many);
      ASSERT_EQ(sums_one.values.size(), sums_many.values.size());
      double scale = 0.0;
      for (double v : sums_one.values) scale = std::max(scale, std::abs(v));
      for (std::size_t k = 0; k < sums_one.values.size(); ++k)
        worst = std::max(worst, std::abs(sums_one.values[k] - sums_many.values[k]) / scale);
    }
  }
  const SlabDomain::State state = domain.gather();
  if (comm.root()) expect_same_state(state, one);
  // layer sums: equal up to the order of additions within a layer split by migration
  EXPECT_LE(worst, 1e-12);
  const long migrated = comm.sum(static_cast<long>(domain.migrations()));
  if (comm.distributed()) EXPECT_GT(migrated, 15) << "the gas must cross slab faces for this test to mean anything";
  const long springs = comm.sum(static_cast<long>(domain.spring_migrations()));
  if (comm.distributed() && frictional) EXPECT_GT(springs, 5) << "stretched springs must change rank for this test to mean anything";
  EXPECT_GT(one.neighbours.builds(), skin > 0.1e-3 ? 5u : 50u);
  EXPECT_EQ(domain.system().neighbours.builds(), one.neighbours.builds()) << "rebuilds are decided together";
}

}  // namespace

TEST(SlabDomain, HotGasIsBitIdenticalToOneProcess) { gas_run(0.0); }

TEST(SlabDomain, HotDampedGasIsBitIdenticalToOneProcess) { gas_run(0.05); }

// Friction and rolling resistance: every pair's tangential and rolling springs, as one process
// carries them across rebuilds, must follow a particle that changes rank while in contact.
TEST(SlabDomain, HotFrictionalGasWithRollingResistanceIsBitIdenticalToOneProcessSpringsIncluded) {
  gas_run(0.0, 0.05e-3, false, true);
}

// A kernel's shortcut for equal radii (the effective radius r / 2, which may round otherwise than
// r r / (r + r)) is taken only where the whole packing has equal radii, not where one rank's
// slab and ghosts happen to (the lower slabs here).
TEST(SlabDomain, AHertzianGasMonodisperseOnlyInItsLowerSlabsIsBitIdenticalToOneProcess) {
  gas_run(0.0, 0.05e-3, false, false, true);
}

// The gas moving along z only, with a skin as wide as the gaps (0.5 mm): the spheres of a
// column collide head on, also across the slab bounds, and the list is rebuilt rarely, so a pair
// that closes between two rebuilds must have been listed across the bound before: the rank of
// the lower sphere needs as ghosts the spheres up to 2 r + skin above its bound, not only 2 r.
TEST(SlabDomain, HeadOnCollisionsAcrossTheSlabBoundsBetweenRebuildsAreBitIdenticalToOneProcess) {
  gas_run(0.0, 0.5e-3, true);
}

TEST(SlabDomain, TooManyRanksForTheLayersAreRefused) {
  const Communicator& comm = *g_world;
  if (!comm.distributed()) GTEST_SKIP() << "needs several ranks";
  System s = hot_gas(0.0);
  // keep two layers only: fewer than 2 per rank
  Particles small;
  for (std::size_t i = 0; i < s.particles.size(); ++i)
    if (s.particles.layer[i] < 2) small.add(s.particles.position[i], s.particles.radius[i], 2000.0, s.particles.layer[i], false);
  small.drop_rotations();
  s.particles = small;
  s.cache.block_start.clear();
  prepare_forces(s, 1e-7, nullptr, false);
  try {
    SlabDomain d(comm, s);
    FAIL() << "expected an error";
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("use at most"), std::string::npos) << e.what();
  }
}

int main(int argc, char** argv) {
  MpiSession mpi(argc, argv);
  g_world = &mpi.world();
  ::testing::InitGoogleTest(&argc, argv);
  if (!mpi.world().root()) {  // one report, from the root
    auto& listeners = ::testing::UnitTest::GetInstance()->listeners();
    delete listeners.Release(listeners.default_result_printer());
  }
  return RUN_ALL_TESTS();
}
