// The analysis room's continuum theory against hand computations: the stiffness tensor of a
// three-sphere network with a frozen boundary contact (weights 1 and 1/2), and the Christoffel
// speeds of an orthotropic tensor with distinct shear speeds.
#include <gtest/gtest.h>

#include <cmath>

#include "granwave/analysis/stiffness_tensor.hpp"
#include "granwave/engine/system.hpp"
#include "granwave/probe/contact_network.hpp"

using namespace granwave;
using namespace granwave::analysis;

namespace {

// A (layer 0) and B (layer 1) mobile, touching along (1, 2, 2)/3; C frozen, touching B along z.
System three_spheres() {
  System s;
  const double ra = 1.0e-3, rb = 1.2e-3, rc = 0.9e-3;
  const Vec3 u1{1.0 / 3.0, 2.0 / 3.0, 2.0 / 3.0}, u2{0.0, 0.0, 1.0};
  const Vec3 b = (ra + rb - 2e-6) * u1;
  s.particles.add({0, 0, 0}, ra, 2500.0, 0, false);
  s.particles.add(b, rb, 2500.0, 1, false);
  s.particles.add(b + (rb + rc - 3e-6) * u2, rc, 2500.0, 2, true);
  s.box.lo = {-0.01, -0.01, -0.01};
  s.box.hi = {0.01, 0.01, 0.01};
  s.box.periodic = {false, false, false};
  s.law.normal = LinearSpring{1e5};
  s.neighbours = NeighbourList(0.2e-3);
  return s;
}

}  // namespace

TEST(AnalysisStiffness, AContactWithAFrozenSphereWeighsHalfInTheStiffnessTensor) {
  System s = three_spheres();
  prepare_forces(s, 1e-7);
  const double volume = 2e-8;
  const ContactNetwork net = extract_contact_network(s, volume);
  ASSERT_EQ(net.branch.size(), 2u);
  EXPECT_DOUBLE_EQ(net.weight[0], 1.0);  // A - B, both mobile
  EXPECT_DOUBLE_EQ(net.weight[1], 0.5);  // B - C, C frozen
  EXPECT_DOUBLE_EQ(net.mass, s.particles.mass[0] + s.particles.mass[1]);
  const double l1 = 2.2e-3 - 2e-6, l2 = 2.1e-3 - 3e-6;
  EXPECT_NEAR(norm(net.branch[0]), l1, 1e-15);
  EXPECT_NEAR(net.branch[1].z, l2, 1e-15);

  // C_abgf = (k / V) sum_c w_c l_c^2 n_a n_b n_g n_f, by hand for a few entries:
  const StiffnessTensor c = stiffness_tensor(net);
  const double k = 1e5;
  const double n1[3] = {1.0 / 3.0, 2.0 / 3.0, 2.0 / 3.0};
  auto hand = [&](int a, int b, int g, int f) {
    const double first = 1.0 * l1 * l1 * n1[a] * n1[b] * n1[g] * n1[f];
    const double second = (a == 2 && b == 2 && g == 2 && f == 2) ? 0.5 * l2 * l2 : 0.0;
    return k / volume * (first + second);
  };
  const double scale = hand(2, 2, 2, 2);
  for (int a = 0; a < 3; ++a)
    for (int b = 0; b < 3; ++b)
      for (int g = 0; g < 3; ++g)
        for (int f = 0; f < 3; ++f) EXPECT_NEAR(c(a, b, g, f), hand(a, b, g, f), 1e-12 * scale) << a << b << g << f;
  EXPECT_NEAR(c.density, net.mass / volume, 1e-12 * c.density);
}

TEST(AnalysisStiffness, ChristoffelSpeedsOfAnOrthotropicTensorAreOrderedAndPolarised) {
  // Along z: Gamma = diag(C_xzxz, C_yzyz, C_zzzz) = diag(3, 1, 10) Pa, rho = 1 kg/m^3.
  StiffnessTensor t;
  auto set = [&](int a, int b, int g, int f, double v) {
    for (auto [i, j] : {std::pair{a, b}, std::pair{b, a}})
      for (auto [m, n] : {std::pair{g, f}, std::pair{f, g}}) t.c[index4(i, j, m, n)] = t.c[index4(m, n, i, j)] = v;
  };
  set(2, 2, 2, 2, 10.0);
  set(0, 2, 0, 2, 3.0);
  set(1, 2, 1, 2, 1.0);
  set(0, 0, 0, 0, 8.0);
  set(1, 1, 1, 1, 6.0);
  set(0, 1, 0, 1, 0.5);
  t.density = 1.0;
  ASSERT_EQ(major_asymmetry(t.c), 0.0);
  ASSERT_EQ(minor_asymmetry(t.c), 0.0);
  const WaveSpeeds z = christoffel_speeds(t, {0, 0, 1});
  EXPECT_NEAR(z.p, std::sqrt(10.0), 1e-12);
  EXPECT_NEAR(z.s_fast, std::sqrt(3.0), 1e-12);
  EXPECT_NEAR(z.s_slow, 1.0, 1e-12);
  EXPECT_NEAR(std::abs(z.p_polarisation[2]), 1.0, 1e-12);
  EXPECT_NEAR(z.eigenvalues[0], 10.0, 1e-12);
  EXPECT_NEAR(z.eigenvalues[1], 3.0, 1e-12);
  EXPECT_NEAR(z.eigenvalues[2], 1.0, 1e-12);
  EXPECT_NEAR(p_wave_speed_z(t), std::sqrt(10.0), 1e-12);
  // Along x: Gamma = diag(C_xxxx, C_yxyx, C_zxzx) = diag(8, 0.5, 3): P = sqrt(8), S = sqrt(3), sqrt(0.5).
  const WaveSpeeds x = christoffel_speeds(t, {2, 0, 0});
  EXPECT_NEAR(x.p, std::sqrt(8.0), 1e-12);
  EXPECT_NEAR(x.s_fast, std::sqrt(3.0), 1e-12);
  EXPECT_NEAR(x.s_slow, std::sqrt(0.5), 1e-12);
}
