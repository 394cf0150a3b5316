// The dynamics of the square-layer FCC lattice with spins (analysis/lattice_dynamics.hpp): its
// branches against the chain and the stiffness tensor, the spins' gap and zone-edge frequencies
// against their closed forms, and both against granwave's own stepping of a spinning lattice.
#include <gtest/gtest.h>

#include <cmath>
#include <numbers>
#include <string>
#include <vector>

#include "granwave/analysis/lattice_dynamics.hpp"
#include "granwave/core/error.hpp"
#include "granwave/core/lattice.hpp"
#include "granwave/core/sphere.hpp"
#include "granwave/io/config.hpp"
#include "granwave/study/case_setup.hpp"
#include "test_support.hpp"

using namespace granwave;
using analysis::BranchKind;

namespace {

constexpr double kTwoPi = 2.0 * std::numbers::pi;

// The reference lattice (a0 = 1 mm, delta = 1e-3 a0, k_n = 1e5 N/m) with k_t and k_r.
Config spinning_case(int layers, double kt_over_kn, double kr_over_kn) {
  Config c = test::small_case(layers);
  c.contact.tangential = "linear";
  c.contact.tangential_stiffness = kt_over_kn * c.contact.stiffness;
  c.contact.friction = 0.5;
  if (kr_over_kn > 0.0) {
    c.contact.rolling_stiffness = kr_over_kn * c.contact.stiffness;
    c.contact.rolling_friction = 0.5;
  }
  validate(c);
  return c;
}

analysis::LayeredLattice crystal_of(const Config& c) {
  return analysis::square_layer_fcc(c.packing.radius, c.packing.overlap(), c.packing.density, lattice_normal_stiffness(c),
                                    lattice_tangential_stiffness(c), lattice_rolling_stiffness(c));
}

// The frequency of `kind`'s branch at q (the lowest, where two are degenerate) [Hz].
double branch(const analysis::LayeredLattice& lattice, double q, BranchKind kind) {
  const analysis::BranchesAt at = analysis::lattice_branches(lattice, q);
  for (std::size_t b = 0; b < 6; ++b)
    if (at.kind[b] == kind) return at.frequency[b];
  ADD_FAILURE() << "no branch of kind " << branch_kind_name(kind) << " at q = " << q;
  return NAN;
}

// The mean frequency of a signal from its upward zero crossings (linear interpolation) [Hz].
double crossing_frequency(const std::vector<double>& s, double dt) {
  std::vector<double> up;
  for (std::size_t n = 1; n < s.size(); ++n)
    if (s[n - 1] < 0.0 && s[n] >= 0.0) up.push_back(dt * (static_cast<double>(n - 1) + s[n - 1] / (s[n - 1] - s[n])));
  if (up.size() < 3) return NAN;
  return static_cast<double>(up.size() - 1) / (up.back() - up.front());
}

// Steps the lattice of `config` with every mobile sphere spinning about `axis` at 1 rad/s, the
// sign alternating from layer to layer when `alternate` (the zone-edge mode q d = pi), and returns
// the frequency of the mean spin of the middle layer over `periods` periods of `expected`.
double spinning_frequency(const Config& config, int axis, bool alternate, double expected, int periods) {
  System s = make_system(build_packing(config), config);
  const int middle = config.packing.layers / 2;
  for (std::size_t p = 0; p < s.particles.size(); ++p) {
    if (s.particles.frozen[p]) continue;
    const double sign = alternate && s.particles.layer[p] % 2 != 0 ? -1.0 : 1.0;
    s.particles.angular_velocity[p][axis] = sign;
  }
  const double dt = 1.0 / (100.0 * expected);  // 100 steps a period
  prepare_forces(s, dt);
  const int steps = static_cast<int>(periods * 100);
  std::vector<double> mean_spin;
  mean_spin.reserve(static_cast<std::size_t>(steps));
  for (int n = 0; n < steps; ++n) {
    velocity_verlet_step(s, dt);
    double sum = 0.0;
    int count = 0;
    for (std::size_t p = 0; p < s.particles.size(); ++p)
      if (s.particles.layer[p] == middle) sum += s.particles.angular_velocity[p][axis], ++count;
    mean_spin.push_back(sum / count);
  }
  return crossing_frequency(mean_spin, dt);
}

}  // namespace

TEST(LatticeBranches, ThePBranchIsTheChainOfTheNormalAndTangentialSprings) {
  // u_z alone: 8 inclined contacts with n_z^2 = 1/2 give omega^2 = (8 (k_n + k_t) / m) sin^2(q d / 2)
  const Config c = spinning_case(10, 0.5, 0.2);
  const auto lattice = crystal_of(c);
  const double m = sphere_mass(c.packing.radius, c.packing.density), d = lattice.layer_spacing;
  const double kn = lattice_normal_stiffness(c), kt = lattice_tangential_stiffness(c);
  for (double qd : {0.05, 0.5, 1.0, 2.0, 3.0, std::numbers::pi}) {
    const double expected = std::sqrt(8.0 * (kn + kt) / m) * std::sin(qd / 2.0) / kTwoPi;
    EXPECT_NEAR(branch(lattice, qd / d, BranchKind::p) / expected, 1.0, 1e-12) << "q d = " << qd;
  }
  // its long-wave speed is the P speed of the contact network, l sqrt((k_n + k_t) / m)
  // (q d = 0.01: the chain's sin(q d / 2) / (q d / 2) is 1 - 4e-6 there)
  const double q = 1e-2 / d;
  EXPECT_NEAR(kTwoPi * branch(lattice, q, BranchKind::p) / q / theory_speed_monodisperse(c), 1.0, 1e-5);
}

TEST(LatticeBranches, TheLongWaveSBranchTravelsAtTheStiffnessTensorsSSpeed) {
  // with the spins free, the S wave's long-wave speed is still sqrt(C_xzxz / rho) of the contact
  // network (the spins follow the medium's rotation), with or without rolling resistance
  for (double kr : {0.0, 0.3}) {
    Config c = spinning_case(10, 0.5, kr);
    c.wave.mode = "s";
    const auto lattice = crystal_of(c);
    const double q = 1e-2 / lattice.layer_spacing;
    const double v = kTwoPi * branch(lattice, q, BranchKind::s) / q;
    EXPECT_NEAR(v / mode_speed_monodisperse(c), 1.0, 1e-4) << "k_r / k_n = " << kr << ": " << v << " m/s";
  }
}

TEST(LatticeBranches, TheSpinsGapAndZoneEdgeFrequenciesHaveTheirClosedForms) {
  const Config c = spinning_case(10, 0.5, 0.3);
  const auto lattice = crystal_of(c);
  const double arm = c.packing.radius - 0.5 * c.packing.overlap(), rstar = 0.5 * c.packing.radius;
  const double kt = lattice_tangential_stiffness(c), kr = lattice_rolling_stiffness(c), inertia = lattice.inertia;
  auto f = [&](double i_omega2) { return std::sqrt(i_omega2 / inertia) / kTwoPi; };
  // q = 0: equal spins roll nothing; every rotational branch at 16 k_t r^2
  const double gap = f(16.0 * kt * arm * arm);
  EXPECT_NEAR(analysis::rotational_gap_frequency(lattice) / gap, 1.0, 1e-12);
  EXPECT_NEAR(branch(lattice, 0.0, BranchKind::torsion) / gap, 1.0, 1e-12);
  EXPECT_NEAR(branch(lattice, 0.0, BranchKind::rotation) / gap, 1.0, 1e-12);
  // q d = pi: the inclined contacts roll
  const double edge = std::numbers::pi / lattice.layer_spacing;
  EXPECT_NEAR(branch(lattice, edge, BranchKind::torsion) / f(8.0 * kt * arm * arm + 8.0 * kr * rstar * rstar), 1.0, 1e-12);
  EXPECT_NEAR(branch(lattice, edge, BranchKind::rotation) / f(4.0 * kt * arm * arm + 12.0 * kr * rstar * rstar), 1.0, 1e-12);
  // frictionless: no torque, no gap
  EXPECT_EQ(analysis::rotational_gap_frequency(crystal_of(test::small_case(10))), 0.0);
}

TEST(LatticeBranches, AContactSetWithoutItsCentroSymmetricPartnersIsRefused) {
  auto lattice = crystal_of(spinning_case(10, 0.5, 0.0));
  lattice.contacts.pop_back();  // one inclined contact below goes: D(q) is no longer Hermitian
  try {
    analysis::lattice_branches(lattice, 0.3 / lattice.layer_spacing);
    FAIL() << "accepted";
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("not Hermitian"), std::string::npos) << e.what();
  }
}

// Both within 1e-3 (the issue asks 1 %): measured 1.6e-4 to 1.8e-4 above the branches, the velocity
// Verlet step's own (omega dt)^2 / 24 = 1.6e-4 at 100 steps a period.
TEST(SpinningLattice, EqualSpinsOscillateAtTheRotationalGapWithinOnePercent) {
  // every mobile sphere spun alike (q = 0), about z and about y: the middle layer of 60 oscillates
  // at the gap until the frozen ends' disturbance arrives, with rolling resistance on
  const Config c = spinning_case(60, 0.5, 0.3);
  const double gap = analysis::rotational_gap_frequency(crystal_of(c));
  for (int axis : {2, 1}) {
    const double measured = spinning_frequency(c, axis, false, gap, 8);
    EXPECT_NEAR(measured / gap, 1.0, 1e-3) << "axis " << axis << ": " << measured << " Hz against " << gap << " Hz";
  }
}

TEST(SpinningLattice, AlternatingLayerSpinsOscillateAtTheZoneEdgeBranchThatRollingStiffens) {
  // spins alternating from layer to layer (q d = pi): the inclined contacts roll, so the frequency
  // rises with k_r; measured about z (torsion) and y (rotation) against the branches
  for (double kr : {0.0, 0.3}) {
    const Config c = spinning_case(60, 0.5, kr);
    const auto lattice = crystal_of(c);
    const double edge = std::numbers::pi / lattice.layer_spacing;
    for (auto [axis, kind] : {std::pair{2, BranchKind::torsion}, std::pair{1, BranchKind::rotation}}) {
      const double expected = branch(lattice, edge, kind);
      const double measured = spinning_frequency(c, axis, true, expected, 8);
      EXPECT_NEAR(measured / expected, 1.0, 1e-3)
          << "k_r / k_n = " << kr << ", axis " << axis << ": " << measured << " Hz against " << expected << " Hz";
    }
  }
  // and rolling matters there: k_r = 0.3 k_n lifts the rotation branch's edge by more than 10 %
  const auto without_rolling = crystal_of(spinning_case(10, 0.5, 0.0)), with_rolling = crystal_of(spinning_case(10, 0.5, 0.3));
  const double edge = std::numbers::pi / with_rolling.layer_spacing;
  const double without = branch(without_rolling, edge, BranchKind::rotation), with = branch(with_rolling, edge, BranchKind::rotation);
  EXPECT_GT(with / without, 1.1);
}
