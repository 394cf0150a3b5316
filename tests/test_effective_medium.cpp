// The affine effective-medium theory (analysis/effective_medium.hpp): on the monodisperse
// Hertz-Mindlin lattice, its moduli from the lattice's pressure, volume fraction and coordination
// are the direction averages of the lattice's own affine tensor; Hertz speeds grow as p^(1/6) at a
// fixed contact network, linear-spring speeds not at all; Walton's smooth ratio G / K = 3/5.
#include <gtest/gtest.h>

#include <cmath>
#include <numbers>

#include "granwave/analysis/effective_medium.hpp"
#include "granwave/analysis/stiffness_tensor.hpp"
#include "granwave/core/error.hpp"
#include "granwave/engine/force_pass.hpp"
#include "granwave/io/config.hpp"
#include "granwave/probe/contact_network.hpp"
#include "granwave/probe/packing_state.hpp"
#include "granwave/study/case_setup.hpp"
#include "test_support.hpp"

using namespace granwave;
using namespace granwave::analysis;

namespace {

Config hertz_mindlin_lattice() {
  Config c = test::small_case(12);
  c.contact.model = "hertz";
  c.contact.youngs_modulus = 7e10;
  c.contact.poisson_ratio = 0.22;
  c.contact.tangential = "mindlin";
  c.contact.friction = 0.5;
  validate(c);
  return c;
}

EffectiveMediumInput glass(double pressure) {
  EffectiveMediumInput in;
  in.pressure = pressure;
  in.volume_fraction = 0.64;
  in.coordination = 6.0;
  in.radius = 0.5e-3;
  in.grain_volume = 4.0 / 3.0 * std::numbers::pi * std::pow(in.radius, 3);
  in.particle_density = 2500.0;
  return in;
}

}  // namespace

TEST(EffectiveMedium, OfTheHertzMindlinLatticeGivesTheDirectionAveragesOfItsAffineTensor) {
  const Config c = hertz_mindlin_lattice();
  const Packing packing = build_packing(c);
  System system = make_system(packing, c);
  prepare_forces(system, 1e-9);
  const LayerGeometry g = layer_geometry(packing);
  const ContactNetwork net = extract_contact_network(system, g.volume * g.layers);
  const PackingState state = packing_state(net, c.packing.density, true);
  const StiffnessTensor affine = stiffness_tensor(net);
  const IsotropicModuli average = voigt_average(affine.c);

  EffectiveMediumInput in;
  in.pressure = state.pressure;
  in.volume_fraction = state.volume_fraction;
  in.coordination = state.coordination;
  in.radius = c.packing.radius;
  in.grain_volume = 4.0 / 3.0 * std::numbers::pi * std::pow(c.packing.radius, 3);
  in.particle_density = c.packing.density;
  const EffectiveMedium m = effective_medium(contact_law(c), in);
  // every lattice contact carries the lattice's force at its overlap delta
  EXPECT_NEAR(m.overlap / c.packing.overlap(), 1.0, 1e-12);
  EXPECT_NEAR(m.k_n / lattice_normal_stiffness(c), 1.0, 1e-12);
  EXPECT_NEAR(m.k_t / lattice_tangential_stiffness(c), 1.0, 1e-12);
  EXPECT_NEAR(m.bulk / average.bulk, 1.0, 1e-12);
  EXPECT_NEAR(m.shear / average.shear, 1.0, 1e-12);
  // rho = phi rho_p is the lattice's mass density
  EXPECT_NEAR(m.p_speed, std::sqrt((average.bulk + 4.0 * average.shear / 3.0) / affine.density), 1e-9 * m.p_speed);
  // the cubic lattice is not isotropic: its C_zzzz is not the average's K + 4G/3 (1.3 % off here)
  EXPECT_GT(std::abs(affine(2, 2, 2, 2) / (average.bulk + 4.0 * average.shear / 3.0) - 1.0), 5e-3);
}

TEST(EffectiveMedium, HertzSpeedsGrowAsTheSixthRootOfThePressureAtAFixedNetwork) {
  Config c = hertz_mindlin_lattice();
  const ContactLaw law = contact_law(c);
  const EffectiveMedium low = effective_medium(law, glass(1e4)), high = effective_medium(law, glass(64e4));
  // 64^(1/6) = 2, up to the branch's 2R - delta (delta / R ~ 1e-4 here)
  EXPECT_NEAR(high.p_speed / low.p_speed, 2.0, 2e-3);
  EXPECT_NEAR(high.s_speed / low.s_speed, 2.0, 2e-3);
  EXPECT_NEAR(high.contact_force / low.contact_force, 64.0, 64.0 * 1e-3);
  // Mindlin's k_t / k_n = 2 (1 - nu) / (2 - nu); G / K = (3/5)(1 + 3 k_t / 2 k_n)
  const double nu = c.contact.poisson_ratio;
  EXPECT_NEAR(low.k_t / low.k_n, 2.0 * (1.0 - nu) / (2.0 - nu), 1e-12);
  EXPECT_NEAR(low.shear / low.bulk, 0.6 * (1.0 + 1.5 * low.k_t / low.k_n), 1e-12);
  // the P force balance: p = n_c F l / 3
  const EffectiveMediumInput in = glass(1e4);
  const double n_c = in.coordination * in.volume_fraction / (2.0 * in.grain_volume);
  EXPECT_NEAR(n_c * low.contact_force * (2.0 * in.radius - low.overlap) / 3.0, 1e4, 1e-9);
}

TEST(EffectiveMedium, LinearSpringSpeedsDoNotDependOnThePressureAndSmoothGrainsHaveGOverKThreeFifths) {
  Config c = test::small_case(12);  // linear normal spring, no tangential part
  const ContactLaw law = contact_law(c);
  const EffectiveMedium low = effective_medium(law, glass(1e3)), high = effective_medium(law, glass(1e5));
  EXPECT_EQ(low.k_t, 0.0);
  EXPECT_NEAR(low.shear / low.bulk, 0.6, 1e-12);
  // only the branch 2R - delta changes: by delta / R ~ 1e-4 at 100 kPa
  EXPECT_NEAR(high.p_speed / low.p_speed, 1.0, 1e-3);
  EXPECT_NE(high.p_speed, low.p_speed);
}

TEST(EffectiveMedium, ANonPositiveInputIsRefusedByName) {
  const ContactLaw law = contact_law(test::small_case(12));
  EffectiveMediumInput in = glass(1e4);
  in.coordination = 0.0;
  try {
    effective_medium(law, in);
    FAIL() << "a packing without contacts was accepted";
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("coordination"), std::string::npos) << e.what();
  }
  in = glass(-1.0);
  EXPECT_THROW(effective_medium(law, in), Error);
}
