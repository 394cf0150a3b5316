// The probe room's sums on small hand-made states: kinetic energy with rotations, layer
// velocities (frozen particles of a recorded layer excluded), the recorder's means and energy
// totals, contact counts and coordination numbers, and the mean of the layer stresses.
#include <gtest/gtest.h>

#include <cmath>
#include <vector>

#include "granwave/engine/force_pass.hpp"
#include "granwave/engine/system.hpp"
#include "granwave/probe/contact_network.hpp"
#include "granwave/probe/layer_probes.hpp"
#include "granwave/probe/recorder.hpp"
#include "granwave/study/case_setup.hpp"
#include "test_support.hpp"

using namespace granwave;

namespace {

constexpr double kDensity = 2500.0;

// Six spheres far apart (no contacts), ordered by layer: a frozen one of boundary layer -1,
// two mobile ones and a frozen (moving wall) one in layer 0, a mobile one in layer 1, a frozen
// one of boundary layer 2. Every one moves and spins.
System moving_spheres() {
  System s;
  const double r = 1e-3;
  auto add = [&](double x, int layer, bool frozen, Vec3 v, Vec3 w) {
    s.particles.add({x, 0.0, 0.0}, r, kDensity, layer, frozen);
    s.particles.velocity.back() = v;
    s.particles.angular_velocity.back() = w;
  };
  add(0.00, -1, true, {0.5, 0.0, 0.0}, {1.0, 0.0, 0.0});
  add(0.01, 0, false, {0.1, -0.2, 0.3}, {10.0, 0.0, -5.0});
  add(0.02, 0, false, {0.3, 0.4, -0.1}, {0.0, 20.0, 0.0});
  add(0.03, 0, true, {9.0, 9.0, 9.0}, {0.0, 0.0, 0.0});
  add(0.04, 1, false, {-0.2, 0.1, 0.0}, {3.0, 4.0, 0.0});
  add(0.05, 2, true, {0.0, 0.0, 0.7}, {0.0, 0.0, 1.0});
  s.box.lo = {-0.1, -0.1, -0.1};
  s.box.hi = {0.1, 0.1, 0.1};
  s.box.periodic = {false, false, false};
  s.law.normal = LinearSpring{1e5};
  s.neighbours = NeighbourList(1e-4);
  return s;
}

double expected_kinetic(const Particles& p) {
  double e = 0.0;
  for (std::size_t i = 0; i < p.size(); ++i) {
    if (p.frozen[i]) continue;
    const double inertia = 0.4 * p.mass[i] * p.radius[i] * p.radius[i];
    e += 0.5 * p.mass[i] * norm2(p.velocity[i]) + 0.5 * inertia * norm2(p.angular_velocity[i]);
  }
  return e;
}

}  // namespace

TEST(ProbeSums, KineticEnergyIsHalfMvSquaredPlusHalfIOmegaSquaredOfTheMobileSpheres) {
  const System s = moving_spheres();
  const double e = expected_kinetic(s.particles);
  ASSERT_GT(e, 0.0);
  EXPECT_NEAR(kinetic_energy(s.particles), e, 1e-12 * e);
}

TEST(ProbeSums, LayerVelocityIsTheMeanOverTheMobileSpheresOfEachLayer) {
  const System s = moving_spheres();
  std::vector<double> out(6, -1.0);
  layer_velocity(s.particles, LayerGeometry{2, 1.0}, out);
  const std::vector<double> expected{0.2, 0.1, 0.1, -0.2, 0.1, 0.0};  // the moving frozen sphere of layer 0 left out
  for (std::size_t c = 0; c < out.size(); ++c) EXPECT_NEAR(out[c], expected[c], 1e-15) << "entry " << c;
}

TEST(ProbeSums, TheRecorderKeepsLayerMeansAndTheTotalEnergiesOfAllLayers) {
  System s = moving_spheres();
  s.law.tangential = NoTangential{};
  ForceSample sample;
  sample.geometry = LayerGeometry{2, 1e-6};
  prepare_forces(s, 1e-7, &sample);
  // energies by hand in the boundary entries too, as a distributed run's sums can hold them
  ASSERT_EQ(sample.layer_elastic.size(), 4u);
  sample.layer_elastic = {1.0, 2.0, 4.0, 8.0};
  Recorder recorder(sample.geometry, 4);
  recorder.sample(s, sample, 0.5);
  const Recording& r = recorder.recording();
  ASSERT_EQ(r.samples(), 1u);
  const std::vector<double> mean{0.2, 0.1, 0.1, -0.2, 0.1, 0.0};
  ASSERT_EQ(r.layer_velocity.size(), 6u);
  for (std::size_t c = 0; c < 6; ++c) EXPECT_NEAR(r.layer_velocity[c], mean[c], 1e-15) << "entry " << c;
  EXPECT_DOUBLE_EQ(r.elastic[0], 15.0) << "layers -1 .. L all count";
  const double e = expected_kinetic(s.particles);
  EXPECT_NEAR(r.kinetic[0], e, 1e-12 * e) << "the mobile sphere of the last layer counts";
}

TEST(ProbeSums, MeanLayerStressIsTheAverageOverTheRecordedLayers) {
  ForceSample sample;
  sample.geometry = LayerGeometry{3, 1.0};
  sample.layer_stress.assign(27, 0.0);
  for (int l = 0; l < 3; ++l)
    for (int c = 0; c < 9; ++c) sample.layer_stress[9 * l + c] = (l + 1) * (c + 1);
  const Tensor3 mean = mean_layer_stress(sample);
  for (int c = 0; c < 9; ++c) EXPECT_DOUBLE_EQ(mean[c], 2.0 * (c + 1)) << "component " << c;
}

TEST(ProbeSums, ContactsAreCountedForBothSpheresAndCoordinationOverMobileOnes) {
  Particles p;
  for (int k = 0; k < 4; ++k) p.add({0.01 * k, 0, 0}, 1e-3, kDensity, k == 0 ? -1 : 0, k == 0);
  ContactList c;
  auto pair = [&](std::uint32_t i, std::uint32_t j, double overlap) {
    c.i.push_back(i), c.j.push_back(j), c.overlap.push_back(overlap);
    c.image.push_back({}), c.distance.push_back(2e-3 - overlap), c.normal.push_back({1, 0, 0});
    c.force.push_back({1e5 * std::max(overlap, 0.0), 0, 0});
  };
  pair(0, 1, 1e-6);   // frozen - mobile
  pair(1, 2, 2e-6);
  pair(2, 3, -1e-6);  // listed, not touching
  pair(1, 3, 1e-6);
  const std::vector<int> count = contacts_per_particle(p, c);
  EXPECT_EQ(count, (std::vector<int>{1, 3, 1, 1}));
  // mobile particles 1, 2, 3 with 3 + 1 + 1 contacts
  EXPECT_DOUBLE_EQ(coordination_number(p, c), 5.0 / 3.0);
}

TEST(ProbeSums, EveryMobileSphereOfTheMonodisperseLatticeHasTwelveContacts) {
  const Config config = test::small_case(6);
  System s = make_system(build_packing(config), config);
  prepare_forces(s, 1e-7);
  EXPECT_DOUBLE_EQ(coordination_number(s), 12.0) << "from the neighbour list";
  EXPECT_DOUBLE_EQ(coordination_number(s.particles, s.contacts), 12.0) << "from the snapshot";
}
