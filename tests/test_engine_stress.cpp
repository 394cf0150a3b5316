// The engine room against a hand-computable packing: three spheres of unequal radii with known
// overlaps and velocities (two mobile, in layers 0 and 1, and a frozen one in boundary layer 2),
// for every contact law. The force pass's forces, torques, layer stresses and elastic energy,
// and the contact snapshot, are compared with the pair formulas evaluated here in long double,
// pair by pair, without neighbour list or vector code.
//
// Tolerances: relative 1e-9 of the largest entry of each quantity. The AVX-512 kernel takes 1/r
// from rsqrt14 and one correction step (<= 1.5 ulp) and the overlap R - r loses about
// log2(R / overlap) ~ 10 bits to cancellation, so its forces are good to ~1e-12 relative; every
// slip this test is meant to catch (a lever arm r instead of r - overlap/2, a dropped damping or
// tangential term, a spring energy counted twice) is 1e-4 relative or more.
#include <gtest/gtest.h>

#include <array>
#include <cmath>
#include <ostream>
#include <string>
#include <vector>

#include "granwave/engine/force_pass.hpp"
#include "granwave/engine/pair_walk.hpp"
#include "granwave/engine/system.hpp"
#include "granwave/probe/contact_network.hpp"
#include "granwave/probe/layer_probes.hpp"
#include "granwave/probe/particle_stress.hpp"

using namespace granwave;

namespace {

using LD = long double;
using V3 = std::array<LD, 3>;

struct Law {
  std::string name;
  double damping = 0.0, tangential = 0.0, friction = 0.0;
};

constexpr double kStiffness = 1e5;  // N/m
constexpr double kDensity = 2500.0;
constexpr double kDt = 1e-7;
constexpr double kLayerVolume = 3.0e-8;  // m^3, any positive value

// The three spheres: A (layer 0) and B (layer 1) touch along (1, 2, 2)/3 with overlap 2 um, B and
// the frozen C (layer 2) along z with overlap 3 um; A and C are apart.
System three_spheres(const Law& law) {
  System s;
  const double ra = 1.0e-3, rb = 1.2e-3, rc = 0.9e-3;
  const Vec3 u1{1.0 / 3.0, 2.0 / 3.0, 2.0 / 3.0}, u2{0.0, 0.0, 1.0};
  const Vec3 a{0.0, 0.0, 0.0};
  const Vec3 b = a + (ra + rb - 2e-6) * u1;
  const Vec3 c = b + (rb + rc - 3e-6) * u2;
  s.particles.add(a, ra, kDensity, 0, false);
  s.particles.add(b, rb, kDensity, 1, false);
  s.particles.add(c, rc, kDensity, 2, true);
  s.particles.velocity[0] = {0.01, -0.02, 0.03};
  s.particles.velocity[1] = {-0.02, 0.01, 0.0};
  s.particles.angular_velocity[0] = {3.0, -1.0, 2.0};
  s.particles.angular_velocity[1] = {-2.0, 4.0, 1.0};
  s.box.lo = {-0.01, -0.01, -0.01};
  s.box.hi = {0.01, 0.01, 0.01};
  s.box.periodic = {false, false, false};
  s.law.normal = LinearSpring{kStiffness};
  if (law.damping > 0.0) s.law.damping = ConstantViscous{law.damping};
  if (law.tangential > 0.0) s.law.tangential = LinearTangential{law.tangential, law.friction};
  s.neighbours = NeighbourList(0.2e-3);
  return s;
}

V3 ld(const Vec3& v) { return {v.x, v.y, v.z}; }
LD dotl(const V3& a, const V3& b) { return a[0] * b[0] + a[1] * b[1] + a[2] * b[2]; }
V3 crossl(const V3& a, const V3& b) { return {a[1] * b[2] - a[2] * b[1], a[2] * b[0] - a[0] * b[2], a[0] * b[1] - a[1] * b[0]}; }

// What the pair formulas give for the first force pass (zero spring histories before it).
struct Reference {
  std::vector<V3> force, torque;
  std::vector<std::array<LD, 9>> stress;  // per particle: sum arm f_a n_b [N m] (not divided by a volume)
  std::vector<V3> history;                // per ordered pair (p, q) with overlap, p < q first
  LD elastic = 0.0;
  // the pair (0, 1) and (1, 2) as the snapshot holds them: force on the first, |f . n|
  std::vector<V3> pair_force;
  std::vector<LD> pair_normal_force;
};

Reference reference(const System& s, const Law& law) {
  const auto& p = s.particles;
  const std::size_t n = p.size();
  Reference r;
  r.force.assign(n, V3{});
  r.torque.assign(n, V3{});
  r.stress.assign(n, std::array<LD, 9>{});
  const LD k = kStiffness, gamma = law.damping, kt = law.tangential;
  const LD mu = law.friction;
  for (std::size_t a = 0; a < n; ++a) {
    for (std::size_t b = 0; b < n; ++b) {
      if (a == b) continue;
      const V3 xa = ld(p.position[a]), xb = ld(p.position[b]);
      const V3 d{xa[0] - xb[0], xa[1] - xb[1], xa[2] - xb[2]};
      const LD dist = std::sqrt(dotl(d, d));
      const LD overlap = static_cast<LD>(p.radius[a]) + p.radius[b] - dist;
      if (overlap <= 0) continue;
      const V3 nrm{d[0] / dist, d[1] / dist, d[2] / dist};  // points to a
      const V3 va = ld(p.velocity[a]), vb = ld(p.velocity[b]);
      const V3 vrel{va[0] - vb[0], va[1] - vb[1], va[2] - vb[2]};
      LD fn = k * overlap;
      if (gamma > 0) fn -= gamma * dotl(vrel, nrm);
      const LD arm_a = p.radius[a] - overlap / 2, arm_b = p.radius[b] - overlap / 2;
      V3 ft{};
      if (kt > 0) {
        const V3 wa = ld(p.angular_velocity[a]), wb = ld(p.angular_velocity[b]);
        const V3 w{arm_a * wa[0] + arm_b * wb[0], arm_a * wa[1] + arm_b * wb[1], arm_a * wa[2] + arm_b * wb[2]};
        const V3 spin = crossl(w, nrm);
        const V3 vc{vrel[0] - spin[0], vrel[1] - spin[1], vrel[2] - spin[2]};
        const LD vn = dotl(vc, nrm);
        const V3 h{kDt * (vc[0] - vn * nrm[0]), kDt * (vc[1] - vn * nrm[1]), kDt * (vc[2] - vn * nrm[2])};
        ft = {-kt * h[0], -kt * h[1], -kt * h[2]};
        EXPECT_LT(std::sqrt(dotl(ft, ft)), mu * fn) << "the test means the springs to stick";
        r.history.push_back(h);
        r.elastic += 0.25L * kt * dotl(h, h);  // from each side: both histories have this length
      }
      const V3 f{fn * nrm[0] + ft[0], fn * nrm[1] + ft[1], fn * nrm[2] + ft[2]};
      for (int c = 0; c < 3; ++c) r.force[a][c] += f[c];
      const V3 t = crossl(nrm, ft);  // torque on a: (-arm n) x ft
      for (int c = 0; c < 3; ++c) r.torque[a][c] -= arm_a * t[c];
      for (int i = 0; i < 3; ++i)
        for (int j = 0; j < 3; ++j) r.stress[a][3 * i + j] += arm_a * f[i] * nrm[j];
      r.elastic += 0.25L * k * overlap * overlap;  // half of k overlap^2 / 2 from each side
      if (a < b) {
        r.pair_force.push_back(f);
        r.pair_normal_force.push_back(std::abs(dotl(f, nrm)));
      }
    }
  }
  return r;
}

LD max_abs(const std::vector<V3>& v) {
  LD m = 0;
  for (const auto& x : v)
    for (LD c : x) m = std::max(m, std::abs(c));
  return m;
}

// (names, not bytes, in the test list)
void PrintTo(const Law& law, std::ostream* os) { *os << law.name; }

class EngineStress : public ::testing::TestWithParam<Law> {};

}  // namespace

TEST_P(EngineStress, ThreeUnequalSpheresGiveThePairFormulasForcesTorquesLayerStressAndEnergy) {
  System s = three_spheres(GetParam());
  const Reference ref = reference(s, GetParam());
  ForceSample sample;
  sample.geometry = LayerGeometry{2, kLayerVolume};
  prepare_forces(s, kDt, &sample);

  const LD fscale = max_abs(ref.force);
  ASSERT_GT(fscale, 0);
  for (std::size_t a = 0; a < 2; ++a)  // the frozen particle's force is not integrated
    for (int c = 0; c < 3; ++c) EXPECT_NEAR(s.particles.force[a][c], ref.force[a][c], 1e-9 * fscale) << "particle " << a << " axis " << c;
  if (s.law.has_tangential()) {
    const LD tscale = max_abs(ref.torque);
    ASSERT_GT(tscale, 0);
    for (std::size_t a = 0; a < 2; ++a)
      for (int c = 0; c < 3; ++c) EXPECT_NEAR(s.particles.torque[a][c], ref.torque[a][c], 1e-9 * tscale) << "particle " << a << " axis " << c;
  }

  // Love-Weber: layer l holds one mobile particle, so its stress is that particle's sum / V.
  ASSERT_EQ(sample.layer_stress.size(), 18u);
  LD sscale = 0;
  for (std::size_t a = 0; a < 2; ++a)
    for (LD v : ref.stress[a]) sscale = std::max(sscale, std::abs(v) / kLayerVolume);
  for (int l = 0; l < 2; ++l)
    for (int c = 0; c < 9; ++c)
      EXPECT_NEAR(sample.layer_stress[9 * l + c], ref.stress[l][c] / kLayerVolume, 1e-9 * sscale) << "layer " << l << " component " << c;
  // the stress arm is r - overlap/2: with the arm r the zz entries would be off by ~1e-3
  EXPECT_GT(sample.layer_stress[8], 0.0) << "compression is positive";

  EXPECT_NEAR(sample.elastic_energy, ref.elastic, 1e-9 * ref.elastic);
}

TEST_P(EngineStress, TheContactSnapshotAndItsProbesAgreeWithThePairFormulas) {
  System s = three_spheres(GetParam());
  const Reference ref = reference(s, GetParam());
  ForceSample sample;
  sample.geometry = LayerGeometry{2, kLayerVolume};
  prepare_forces(s, kDt, &sample);
  const ContactList& c = s.contacts;
  std::vector<std::size_t> touching;
  for (std::size_t k = 0; k < c.size(); ++k)
    if (c.overlap[k] > 0.0) touching.push_back(k);
  ASSERT_EQ(touching.size(), 2u);  // (0, 1) and (1, 2)
  const LD fscale = max_abs(ref.pair_force);
  for (std::size_t q = 0; q < 2; ++q) {
    const std::size_t k = touching[q];
    EXPECT_EQ(c.i[k], q);
    EXPECT_EQ(c.j[k], q + 1);
    for (int a = 0; a < 3; ++a) EXPECT_NEAR(c.force[k][a], ref.pair_force[q][a], 1e-9 * fscale) << "pair " << q << " axis " << a;
  }

  // Elastic energy of the snapshot: the same springs as the force pass's.
  const Energies e = energies(s.particles, c, s.law);
  EXPECT_NEAR(e.elastic, ref.elastic, 1e-9 * ref.elastic);

  // Per-particle stress with V_p = the layer volume: the mobile ones are the layer stresses.
  const auto stress = particle_stress(s.particles, c, kLayerVolume);
  LD sscale = 0;
  for (const auto& t : ref.stress)
    for (LD v : t) sscale = std::max(sscale, std::abs(v) / kLayerVolume);
  for (std::size_t p = 0; p < 3; ++p)
    for (int k = 0; k < 9; ++k)
      EXPECT_NEAR(stress[p][k], ref.stress[p][k] / kLayerVolume, 1e-9 * sscale) << "particle " << p << " component " << k;

  // Normal-force sums and means: A has one contact, B two, C one (frozen, but touched by B).
  const auto sums = contact_force_sum(s.particles, c);
  const LD f01 = ref.pair_normal_force[0], f12 = ref.pair_normal_force[1];
  EXPECT_NEAR(sums[0], f01, 1e-9 * f01);
  EXPECT_NEAR(sums[1], f01 + f12, 1e-9 * f01);
  EXPECT_NEAR(sums[2], f12, 1e-9 * f12);
  const double mean = static_cast<double>((f01 + f12) / 2);
  EXPECT_NEAR(mean_contact_force(s.particles, c), mean, 1e-9 * mean);
  EXPECT_NEAR(mean_contact_force(s), mean, 1e-9 * mean) << "from the neighbour list, the same number";
}

INSTANTIATE_TEST_SUITE_P(Laws, EngineStress,
                         ::testing::Values(Law{"linear"}, Law{"damped", 1.0}, Law{"tangential", 0.0, 0.8e5, 0.5},
                                           Law{"damped_tangential", 1.0, 0.8e5, 0.5}),
                         [](const ::testing::TestParamInfo<Law>& info) { return info.param.name; });
