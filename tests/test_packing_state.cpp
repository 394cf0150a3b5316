// The static state of a packing (probe/packing_state.hpp): coordination with and without
// rattlers, rattler removal, volume fraction, Love-Weber pressure and fabric, against the closed
// forms of the monodisperse lattice, a hand-built network, and packing.h5 of a relaxed case.
#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <numbers>
#include <string>

#include <unistd.h>

#include "granwave/core/lattice.hpp"
#include "granwave/core/progress.hpp"
#include "granwave/io/config.hpp"
#include "granwave/packing/packing_file.hpp"
#include "granwave/probe/contact_network.hpp"
#include "granwave/probe/packing_state.hpp"
#include "granwave/study/case_setup.hpp"
#include "granwave/study/relax_case.hpp"
#include "test_support.hpp"

namespace fs = std::filesystem;
using namespace granwave;

namespace {

// A network of `n` particles (the last `frozen` of them frozen) and the given pairs, unit branch
// vectors along x, unit force; the volume and mass of one mobile particle each.
ContactNetwork hand_network(std::size_t n, std::size_t frozen, const std::vector<std::pair<std::uint32_t, std::uint32_t>>& pairs) {
  ContactNetwork net;
  net.frozen.assign(n, 0);
  for (std::size_t i = n - frozen; i < n; ++i) net.frozen[i] = 1;
  for (auto [a, b] : pairs) {
    net.first.push_back(a);
    net.second.push_back(b);
    net.branch.push_back({1.0, 0.0, 0.0});
    net.weight.push_back(net.frozen[a] || net.frozen[b] ? 0.5 : 1.0);
    net.force.push_back(1.0);
    net.arm_first.push_back(0.5);
    net.arm_second.push_back(0.5);
  }
  net.volume = static_cast<double>(n - frozen);
  net.mass = static_cast<double>(n - frozen);
  return net;
}

}  // namespace

TEST(PackingState, OfTheMonodisperseLatticeIsTwelveContactsNoRattlersAnIsotropicFabricAndTheLatticePressure) {
  const Config c = test::small_case(10);
  System s = make_system(build_packing(c), c);
  const double dt = 1e-8;
  prepare_forces(s, dt);
  const Packing p = build_packing(c);
  const LayerGeometry g = layer_geometry(p);
  const PackingState st = packing_state(extract_contact_network(s, g.volume * g.layers), c.packing.density, false);
  EXPECT_EQ(st.mobile, 160u);
  EXPECT_DOUBLE_EQ(st.coordination, 12.0);
  EXPECT_DOUBLE_EQ(st.coordination, coordination_number(s));
  EXPECT_EQ(st.rattlers, 0u);
  EXPECT_DOUBLE_EQ(st.coordination_nonrattlers, 12.0);
  for (int a = 0; a < 3; ++a)
    for (int b = 0; b < 3; ++b) EXPECT_NEAR(st.fabric[3 * a + b], a == b ? 1.0 / 3.0 : 0.0, 1e-14) << a << b;
  // 12 contacts of force k delta at l = 2 a - delta, a sphere per l^2 d: sigma = 2 k delta / (l d) I
  const double a = c.packing.radius, delta = c.packing.overlap();
  const double l = lattice_branch_length(a, delta), d = lattice_layer_spacing(a, delta);
  const double pressure = 2.0 * c.contact.stiffness * delta / (l * d);
  EXPECT_NEAR(st.pressure / pressure, 1.0, 1e-12);
  for (int i = 0; i < 3; ++i) EXPECT_NEAR(st.stress[4 * i] / pressure, 1.0, 1e-12) << "axis " << i;
  // phi = (4/3) pi a^3 / (l^2 d): 0.7405 of close packing, raised by the overlap
  const double phi = 4.0 / 3.0 * std::numbers::pi * a * a * a / (l * l * d);
  EXPECT_NEAR(st.volume_fraction / phi, 1.0, 1e-12);
  EXPECT_NEAR(phi / (std::numbers::pi / (3.0 * std::numbers::sqrt2)), std::pow(2.0 * a / l, 3), 1e-12);
}

TEST(PackingState, RattlersAreRemovedRoundByRoundWithTheThresholdOfTheLaw) {
  // mobile 0, 1, 2; frozen 3, 4, 5, 6. Particle 0 has 3 contacts (0-1, 0-3, 0-4): a rattler
  // frictionless (fewer than 4); without it, 1 (1-0, 1-3, 1-4, 1-5) keeps 3 and goes in the second
  // round; 2 (2-3 .. 2-6) stays.
  const ContactNetwork net = hand_network(7, 4, {{0, 1}, {0, 3}, {0, 4}, {1, 3}, {1, 4}, {1, 5}, {2, 3}, {2, 4}, {2, 5}, {2, 6}});
  const PackingState frictionless = packing_state(net, 1.0, false);
  EXPECT_EQ(frictionless.rattler_threshold, 4);
  EXPECT_EQ(frictionless.rattlers, 2u);
  EXPECT_NEAR(frictionless.rattler_fraction, 2.0 / 3.0, 1e-15);
  EXPECT_NEAR(frictionless.coordination, 11.0 / 3.0, 1e-15);
  EXPECT_DOUBLE_EQ(frictionless.coordination_nonrattlers, 4.0);
  // with friction two contacts hold a particle: none is a rattler
  const PackingState frictional = packing_state(net, 1.0, true);
  EXPECT_EQ(frictional.rattler_threshold, 2);
  EXPECT_EQ(frictional.rattlers, 0u);
  EXPECT_NEAR(frictional.coordination_nonrattlers, 11.0 / 3.0, 1e-15);
  // a particle with no contact at all is a rattler under either threshold
  const ContactNetwork lone = hand_network(3, 1, {{0, 2}, {0, 2}});
  EXPECT_EQ(packing_state(lone, 1.0, true).rattlers, 1u);
  // the fabric of contacts all along x is n n = e_x e_x; the pressure sums F l / 3V
  EXPECT_DOUBLE_EQ(frictional.fabric[0], 1.0);
  EXPECT_DOUBLE_EQ(frictional.fabric[4] + frictional.fabric[8], 0.0);
}

TEST(PackingState, OfARelaxedPolydisperseCaseIsWrittenToPackingH5AndMatchesItsLayerStress) {
  // da = 2 delta, relaxed: contacts open, so Z < 12 and some spheres may rattle; the Love-Weber
  // pressure of the network is the mean layer stress's (their arms differ only at the boundary,
  // by O(da / a0))
  const Config c = test::small_case(12, 2.0);
  Progress quiet(true);
  const RelaxedCase relaxed = relax_case(c, quiet);
  ASSERT_TRUE(relaxed.info.has_state);
  EXPECT_LT(relaxed.info.coordination_number, 12.0);
  EXPECT_GT(relaxed.info.coordination_nonrattlers, 6.0);
  EXPECT_GE(relaxed.info.coordination_nonrattlers, relaxed.info.coordination_number - 1e-12);
  const double layer_pressure = (relaxed.stress[0] + relaxed.stress[4] + relaxed.stress[8]) / 3.0;
  EXPECT_NEAR(relaxed.info.pressure / layer_pressure, 1.0, 1e-3);
  EXPECT_NEAR(relaxed.info.fabric[0] + relaxed.info.fabric[4] + relaxed.info.fabric[8], 1.0, 1e-12);
  EXPECT_GT(relaxed.info.volume_fraction, 0.70);
  EXPECT_LT(relaxed.info.volume_fraction, 0.76);

  const fs::path file = fs::temp_directory_path() / ("granwave_state_" + std::to_string(::getpid()) + ".h5");
  save_packing(file, relaxed.packing, relaxed.info);
  PackingInfo back;
  load_packing(file, &back);
  fs::remove(file);
  ASSERT_TRUE(back.has_state);
  EXPECT_EQ(back.pressure, relaxed.info.pressure);
  EXPECT_EQ(back.volume_fraction, relaxed.info.volume_fraction);
  EXPECT_EQ(back.coordination_nonrattlers, relaxed.info.coordination_nonrattlers);
  EXPECT_EQ(back.rattler_fraction, relaxed.info.rattler_fraction);
  EXPECT_EQ(back.rattler_threshold, 4);
  EXPECT_EQ(back.fabric, relaxed.info.fabric);
}
