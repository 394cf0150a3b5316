// Physics references for what the suite otherwise checks only path against path:
//  * the Love-Weber layer stress (and the forces, torques and elastic energy) of a hand-built
//    packing of four spheres, for every law of the table, with the expected values written out
//    here from the formulas;
//  * the stiffness tensor's boundary weights on the same packing;
//  * the arrival picks' prominence rule on signals built to defeat it;
//  * a head-on collision that crosses the neighbour skin in a few steps (the list must be
//    rebuilt in time, or the contact is found late, deep, and the collision gains energy).
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <string>
#include <vector>

#include "granwave/analysis/arrival_picks.hpp"
#include "granwave/analysis/stiffness_tensor.hpp"
#include "granwave/core/error.hpp"
#include "granwave/engine/force_pass.hpp"
#include "granwave/engine/integrator.hpp"
#include "granwave/io/config.hpp"
#include "granwave/probe/contact_network.hpp"
#include "granwave/study/case_setup.hpp"
#include "reference/brute_force.hpp"
#include "reference/law_table.hpp"

using namespace granwave;
namespace ref = granwave::reference;

namespace {

// ---- The hand-built packing. -----------------------------------------------------------------
// Four spheres in an open box (no periodic axis), ordered by layer:
//   F  frozen, layer -1, radius 1.0 mm, at (0, 0, -1.9) mm
//   G  frozen, layer -1, radius 1.0 mm, at (1.9, 0, -1.9) mm       (touches F only)
//   A  mobile, layer  0, radius 1.0 mm, at the origin              (touches F and B)
//   B  mobile, layer  1, radius 0.6 mm, at 1.5 mm x e, e = (0.6, 0, 0.8)
// Every contact overlaps by 0.1 mm: F-A along z (R* = 0.5 mm), F-G along x (R* = 0.5 mm), A-B
// along e (R* = 0.375 mm). A, F and G are at rest; B moves with v_B = -u_n e + u_t t,
// t = (0.8, 0, -0.6) (approaching A at u_n, sliding along t at u_t), and spins at w ŷ (where the
// law rotates the spheres). Two recorded layers (0: A, 1: B) of volume V.
constexpr double kA = 1.0e-3, kB = 0.6e-3, kOverlap = 1.0e-4, kVolume = 8e-9, kDensity = 2000.0;
constexpr double kUn = 0.05, kUt = 0.2, kSpin = 50.0;
const Vec3 kE{0.6, 0.0, 0.8}, kT{0.8, 0.0, -0.6}, kY{0.0, 1.0, 0.0}, kZ{0.0, 0.0, 1.0}, kX{1.0, 0.0, 0.0};
enum Index { F = 0, G = 1, A = 2, B = 3 };

System hand_packing(const ContactLaw& law) {
  System s;
  auto& p = s.particles;
  p.add({0, 0, -1.9e-3}, kA, kDensity, -1, true);
  p.add({1.9e-3, 0, -1.9e-3}, kA, kDensity, -1, true);
  p.add({0, 0, 0}, kA, kDensity, 0, false);
  p.add((1.5e-3) * kE, kB, kDensity, 1, false);
  p.velocity[B] = -kUn * kE + kUt * kT;
  s.box.lo = {-5e-3, -5e-3, -5e-3};
  s.box.hi = {5e-3, 5e-3, 5e-3};
  s.box.periodic = {false, false, false};
  s.law = law;
  if (law.has_tangential() || law.has_rolling()) p.angular_velocity[B] = kSpin * kY;
  else p.drop_rotations();  // as make_system does: nothing exerts a torque
  s.neighbours = NeighbourList(0.05e-3);
  return s;
}

// The case text of a law row (the packing keys only make the config valid; the hand packing
// is built above).
std::string case_text(const ref::LawRow& row) {
  return std::string("name = \"hand\"\n[packing]\nnx = 4\nny = 4\nlayers = 4\n[wave]\ntime_step = 1e-7\n") + row.contact;
}

// A 3x3 tensor, row-major, and a dyad.
using Tensor = std::array<double, 9>;
Tensor dyad(const Vec3& a, const Vec3& b) {
  Tensor t{};
  for (int r = 0; r < 3; ++r)
    for (int c = 0; c < 3; ++c) t[3 * r + c] = a[r] * b[c];
  return t;
}
Tensor operator*(double s, Tensor t) {
  for (double& v : t) v *= s;
  return t;
}
Tensor operator+(Tensor a, const Tensor& b) {
  for (int k = 0; k < 9; ++k) a[k] += b[k];
  return a;
}

// What the formulas give for the hand packing, written out contact by contact.
struct Hand {
  Tensor stress0{}, stress1{};  // layers 0 (A) and 1 (B) [Pa]
  Vec3 force[4], torque[4];
  double elastic[4] = {0, 0, 0, 0};  // layers -1, 0, 1, 2 [J]
  bool sticks = true;                // the A-B tangential spring
};

Hand hand_values(const ref::Law& law, double dt, double mass_a, double mass_b) {
  const double d = kOverlap;
  const double rs_fa = kA * kA / (kA + kA), rs_ab = kA * kB / (kA + kB);  // R*: 0.5 mm, 0.375 mm
  const double ms_ab = mass_a * mass_b / (mass_a + mass_b);
  const double E = static_cast<double>(law.youngs_modulus), nu = static_cast<double>(law.poisson_ratio);
  const double es = E / (2.0 * (1.0 - nu * nu)), gs = E / (4.0 * (2.0 - nu) * (1.0 + nu));
  const bool hertz = law.normal == ref::Law::Normal::Hertz;
  const double k = static_cast<double>(law.stiffness);
  // normal spring: force, dF/d(overlap), energy, at overlap d and R*
  auto fn = [&](double rs) { return hertz ? 4.0 / 3.0 * es * std::sqrt(rs) * std::pow(d, 1.5) : k * d; };
  auto slope = [&](double rs) { return hertz ? 2.0 * es * std::sqrt(rs * d) : k; };
  auto en = [&](double rs) { return hertz ? 8.0 / 15.0 * es * std::sqrt(rs) * std::pow(d, 2.5) : 0.5 * k * d * d; };
  const double arm_a = kA - d / 2, arm_b = kB - d / 2, arm_f = kA - d / 2;

  // F-A and F-G: at rest, the normal spring only. On A from F: +z; on F from G: -x.
  const double f_fa = fn(rs_fa), f_fg = fn(rs_fa);
  // A-B: n on A is -e; v_A - v_B = u_n e - u_t t, so v_n = -u_n (approach) and the dashpot
  // pushes A away by eta u_n.
  double eta = 0.0;
  if (law.damping == ref::Law::Damping::Constant) eta = static_cast<double>(law.damping_coefficient);
  if (law.damping == ref::Law::Damping::Restitution) {
    // alpha(e): for the linear spring 2 (-ln e) / sqrt(pi^2 + ln^2 e); for Hertz the root of
    // the dimensionless collision, which the reference integrates (tests/reference)
    const double l = std::log(static_cast<double>(law.restitution));
    const double alpha = hertz ? static_cast<double>(law.alpha) : 2.0 * (-l) / std::sqrt(M_PI * M_PI + l * l);
    eta = alpha * std::sqrt(ms_ab * slope(rs_ab));
  }
  const double normal_ab = fn(rs_ab) + eta * kUn;
  // Tangential: the contact point of A slides against B's at -(u_t - arm_b w) t (B's spin
  // w ŷ carries its contact point, at -arm_b e from its centre, by w ŷ x (-arm_b e) = -arm_b w t).
  // From an empty history: xi = -dt s t, F_t on A = k_t dt s t, up to mu F_n.
  double ft = 0.0, spring_energy = 0.0;
  Hand h;
  if (law.tangential != ref::Law::Tangential::None) {
    const double slip = kUt - arm_b * kSpin;
    const double kt = law.tangential == ref::Law::Tangential::Linear ? static_cast<double>(law.tangential_stiffness)
                                                                     : 8.0 * gs * std::sqrt(rs_ab * d);
    ft = kt * dt * slip;
    const double limit = static_cast<double>(law.friction) * normal_ab;
    h.sticks = ft <= limit;
    ft = std::min(ft, limit);
    spring_energy += 0.5 * ft * ft / kt;  // k_t |xi|^2 / 2, |xi| = F_t / k_t
  }
  // Rolling: v_roll = R* (w_A - w_B) x n_A = R* (-w ŷ) x (-e) = R* w t; zeta = dt v_roll;
  // F_r = -(k_r dt + gamma_r) R* w t, up to mu_r F_n; torque R* n_A x F_r = R* F_r ŷ on A.
  double fr = 0.0;
  if (law.rolling) {
    const double v_roll = rs_ab * kSpin, kr = static_cast<double>(law.rolling_stiffness), gr = static_cast<double>(law.rolling_damping);
    fr = std::min((kr * dt + gr) * v_roll, static_cast<double>(law.rolling_friction) * normal_ab);
    const double zeta = (fr - gr * v_roll) / kr;
    spring_energy += 0.5 * kr * zeta * zeta;
  }
  // forces: on A from B, -F_n e + F_t t; on B the opposite
  const Vec3 on_a_from_b = -normal_ab * kE + ft * kT;
  h.force[A] = f_fa * kZ + on_a_from_b;
  h.force[B] = -1.0 * on_a_from_b;
  h.force[F] = -f_fa * kZ - f_fg * kX;
  h.force[G] = f_fg * kX;
  // torques: arm x force, about each centre, from the contact point (e x t = ŷ), and rolling
  h.torque[A] = (arm_a * ft + rs_ab * fr) * kY;
  h.torque[B] = (arm_b * ft - rs_ab * fr) * kY;
  h.torque[F] = h.torque[G] = Vec3{};
  // Love-Weber: arm_p f (x) n, n from the neighbour to p. A: (F, +z) and (B, -e); B: (A, +e).
  h.stress0 = (arm_a / kVolume) * (dyad(f_fa * kZ, kZ) + dyad(on_a_from_b, -1.0 * kE));
  h.stress1 = (arm_b / kVolume) * dyad(-1.0 * on_a_from_b, kE);
  // elastic energy, each pair half to each sphere's layer: F-G both in layer -1
  const double e_fa = en(rs_fa), e_fg = en(rs_fa), e_ab = en(rs_ab) + spring_energy;
  h.elastic[0] = 0.5 * e_fa + e_fg;
  h.elastic[1] = 0.5 * e_fa + 0.5 * e_ab;
  h.elastic[2] = 0.5 * e_ab;
  h.elastic[3] = 0.0;
  (void)arm_f;
  return h;
}

struct HandCase {
  ref::LawRow law;
  bool long_step;  // a step long enough for the tangential spring to slide
};

// Tolerance: relative 1e-12 of each quantity's scale. A handful of double operations on
// values known to 1e-16; the overlaps (1e-4 m) are differences of ~1.5e-3 m distances (15 ulp
// of the overlap at most), and the AVX-512 kernel's 1/r (1.5 ulp) enters the force as
// r/overlap = 15 times that: ~1e-14 in all. A wrong lever arm (r instead of r - overlap/2)
// changes the stress by 5 %.
constexpr double kHandToleranceAll = 1e-12;
// plus, for a Hertz restitution law, the precision of its alpha(e) (ref::Law::alpha_precision)
double kHandTolerance = kHandToleranceAll;

double max_abs(const Tensor& t) {
  double m = 0.0;
  for (double v : t) m = std::max(m, std::abs(v));
  return m;
}

void expect_tensor(const char* what, const double* got, const Tensor& want) {
  const double scale = max_abs(want);
  for (int k = 0; k < 9; ++k)
    EXPECT_NEAR(got[k], want[k], kHandTolerance * scale) << what << " component " << "xyz"[k / 3] << "xyz"[k % 3];
}

void expect_vec(const char* what, int particle, const Vec3& got, const Vec3& want, double scale) {
  for (int a = 0; a < 3; ++a)
    EXPECT_NEAR(got[a], want[a], kHandTolerance * scale) << what << " of sphere " << "FGAB"[particle] << ", " << "xyz"[a];
}

class LoveWeberStressOfAHandBuiltPacking : public testing::TestWithParam<HandCase> {};

}  // namespace

TEST_P(LoveWeberStressOfAHandBuiltPacking, IsTheFormulaWrittenOutContactByContact) {
  const HandCase& c = GetParam();
  Config config;
  try {
    config = parse_config(case_text(c.law), c.law.name);
  } catch (const Error& e) {
    if (c.law.now) FAIL() << "the config refuses a law it supports today: " << e.what();
    GTEST_SKIP() << "pending: the config does not accept this law's keys yet (" << e.what() << ")";
  }
  const ref::Law law = ref::law_from_contact_section(c.law.contact);
  kHandTolerance = kHandToleranceAll + static_cast<double>(law.alpha_precision);
  if (c.long_step && !law.has_springs()) GTEST_SKIP() << "no spring in this law: the long step is the short step's case";
  const double dt = c.long_step ? 1e-3 : 1e-7;  // the step by which the spring histories advance

  System s = hand_packing(contact_law(config));
  s.rebuild_neighbours();
  ForceSample sample;
  sample.geometry.layers = 2;
  sample.geometry.volume = kVolume;
  compute_forces(s, dt, 0.0, &sample);

  const Hand h = hand_values(law, dt, s.particles.mass[A], s.particles.mass[B]);
  if (law.tangential != ref::Law::Tangential::None) ASSERT_EQ(h.sticks, !c.long_step) << "the case's Coulomb regime";
  // compression positive: the layer of A, pressed by F from below, is compressed along z
  ASSERT_GT(h.stress0[8], 0.0);

  ASSERT_EQ(sample.layer_stress.size(), 18u);
  expect_tensor("layer 0 stress", sample.layer_stress.data(), h.stress0);
  expect_tensor("layer 1 stress", sample.layer_stress.data() + 9, h.stress1);
  double force_scale = 0.0, torque_scale = 0.0, energy_scale = 0.0;
  for (int p = 0; p < 4; ++p) force_scale = std::max(force_scale, norm(h.force[p]));
  for (int p = 0; p < 4; ++p) torque_scale = std::max(torque_scale, norm(h.torque[p]));
  for (double e : h.elastic) energy_scale = std::max(energy_scale, e);
  for (int p = 0; p < 4; ++p) expect_vec("force", p, s.particles.force[p], h.force[p], force_scale);
  if (s.particles.has_rotations())
    for (int p = 0; p < 4; ++p) expect_vec("torque", p, s.particles.torque[p], h.torque[p], torque_scale + 1e-300);
  ASSERT_EQ(sample.layer_elastic.size(), 4u);
  for (int l = 0; l < 4; ++l) EXPECT_NEAR(sample.layer_elastic[l], h.elastic[l], kHandTolerance * energy_scale) << "elastic energy of layer " << l - 1;

  // The brute-force reference of test_reference must give the same (this is its hand check:
  // signs of the torques, which arm, which layer).
  ref::State state;
  for (std::size_t p = 0; p < 4; ++p) {
    const auto& q = s.particles;
    state.position.push_back({q.position[p].x, q.position[p].y, q.position[p].z});
    state.velocity.push_back({q.velocity[p].x, q.velocity[p].y, q.velocity[p].z});
    const Vec3 w = q.has_rotations() ? q.angular_velocity[p] : Vec3{};
    state.angular_velocity.push_back({w.x, w.y, w.z});
    state.radius.push_back(q.radius[p]);
    state.mass.push_back(q.mass[p]);
    state.frozen.push_back(q.frozen[p] != 0);
    state.layer.push_back(q.layer[p]);
  }
  state.box.lo = {-5e-3L, -5e-3L, -5e-3L};
  state.box.hi = {5e-3L, 5e-3L, 5e-3L};
  state.box.periodic[0] = state.box.periodic[1] = state.box.periodic[2] = false;
  const ref::Result r = ref::evaluate(state, law, 2, kVolume, dt);
  EXPECT_EQ(r.contacts, 3u);
  std::vector<double> rs(r.layer_stress.begin(), r.layer_stress.end());
  expect_tensor("reference: layer 0 stress", rs.data(), h.stress0);
  expect_tensor("reference: layer 1 stress", rs.data() + 9, h.stress1);
  for (int p = 0; p < 4; ++p) {
    expect_vec("reference: force", p, {double(r.force[p].x), double(r.force[p].y), double(r.force[p].z)}, h.force[p], force_scale);
    expect_vec("reference: torque", p, {double(r.torque[p].x), double(r.torque[p].y), double(r.torque[p].z)}, h.torque[p],
               torque_scale + 1e-300);
  }
  for (int l = 0; l < 4; ++l)
    EXPECT_NEAR(static_cast<double>(r.layer_elastic[l]), h.elastic[l], kHandTolerance * energy_scale) << "reference: elastic energy of layer " << l - 1;
}

namespace {
std::vector<HandCase> hand_cases() {
  std::vector<HandCase> cases;
  for (const ref::LawRow& law : ref::kLaws)
    for (bool long_step : {false, true}) cases.push_back({law, long_step});
  return cases;
}
void PrintTo(const HandCase& c, std::ostream* os) { *os << c.law.name; }
}  // namespace

INSTANTIATE_TEST_SUITE_P(EveryLaw, LoveWeberStressOfAHandBuiltPacking, testing::ValuesIn(hand_cases()),
                         [](const testing::TestParamInfo<HandCase>& info) {
                           return std::string(info.param.law.name) +
                                  (info.param.long_step ? "_long_step_springs_slide" : "_short_step_springs_stick");
                         });

// ---- The stiffness tensor's boundary weights. -------------------------------------------------
// On the hand-built packing (linear law): the contacts that touch a mobile sphere are F-A
// (one mobile side: weight 1/2) and A-B (two: weight 1); F-G (no mobile side) is left out. So
//   C_abgf = (k / V) (1/2 l_FA^2 z z z z + l_AB^2 e e e e),  l_FA = 1.9 mm, l_AB = 1.5 mm,
// and the coordination number is (1 + 2) contact ends on mobile spheres / 2 mobile spheres.
TEST(StiffnessTensor, BoundaryContactsCountHalfAndFrozenPairsNotAtAll) {
  ContactLaw law;
  law.normal = LinearSpring{1e5};
  System s = hand_packing(law);
  s.rebuild_neighbours();
  const ContactNetwork network = extract_contact_network(s, kVolume);
  ASSERT_EQ(network.branch.size(), 2u);
  EXPECT_DOUBLE_EQ(network.mass, s.particles.mass[A] + s.particles.mass[B]);
  std::vector<double> weights = network.weight;
  std::sort(weights.begin(), weights.end());
  EXPECT_EQ(weights, (std::vector<double>{0.5, 1.0}));
  EXPECT_DOUBLE_EQ(coordination_number(s), 1.5);

  const analysis::StiffnessTensor t = analysis::stiffness_tensor(network);
  const double l_fa = 1.9e-3, l_ab = 1.5e-3, k = 1e5;
  double scale = 0.0;
  for (int a = 0; a < 3; ++a)
    for (int b = 0; b < 3; ++b)
      for (int g = 0; g < 3; ++g)
        for (int f = 0; f < 3; ++f) {
          const double want = k / kVolume * (0.5 * l_fa * l_fa * kZ[a] * kZ[b] * kZ[g] * kZ[f] + l_ab * l_ab * kE[a] * kE[b] * kE[g] * kE[f]);
          scale = std::max(scale, std::abs(want));
          EXPECT_NEAR(t(a, b, g, f), want, 1e-12 * (k / kVolume) * l_fa * l_fa) << "C_" << "xyz"[a] << "xyz"[b] << "xyz"[g] << "xyz"[f];
        }
  // the two numbers a boundary weight of 1 (or 0) would change most
  EXPECT_NEAR(t(2, 2, 2, 2), k / kVolume * (0.5 * l_fa * l_fa + l_ab * l_ab * std::pow(0.8, 4)), 1e-12 * scale);
  EXPECT_NEAR(t(0, 0, 2, 2), k / kVolume * l_ab * l_ab * 0.36 * 0.64, 1e-12 * scale);
  EXPECT_DOUBLE_EQ(t.density, network.mass / kVolume);
}

// ---- The arrival picks' prominence rule. ------------------------------------------------------
// Piecewise-linear signals sampled at t = 0, 1, 2, .. s (the defaults: peak_fraction 0.5,
// prominence_fraction 0.1 of the largest compression, here 1.0).
namespace {

struct Signal {
  std::vector<double> t, s;
  // appends a straight ramp from the last value to `value` over `samples` samples
  Signal& to(double value, int samples) {
    const double from = s.empty() ? 0.0 : s.back();
    for (int k = 1; k <= samples; ++k) {
      t.push_back(static_cast<double>(t.size()));
      s.push_back(from + (value - from) * k / samples);
    }
    return *this;
  }
};

Signal start() {
  Signal g;
  g.t.push_back(0.0);
  g.s.push_back(0.0);
  return g;
}

// The naive rule the signals are built to defeat: the first local maximum at or above half the
// largest value.
std::ptrdiff_t naive_first_peak(const Signal& g) {
  const double level = 0.5 * *std::max_element(g.s.begin(), g.s.end());
  for (std::size_t i = 1; i + 1 < g.s.size(); ++i)
    if (g.s[i] > g.s[i - 1] && g.s[i] >= g.s[i + 1] && g.s[i] >= level) return static_cast<std::ptrdiff_t>(i);
  return -1;
}

}  // namespace

TEST(ArrivalPicks, ABumpAboveHalfTheHeightThatDipsLessThanTheProminenceIsNotThePeak) {
  // noise bump 0.04 at t = 5; a shoulder at 0.6 (t = 20) that dips by 0.09 < 0.1 before the
  // real top, 1.0 at t = 40, reached and left at the same slope; then down to -0.8.
  Signal g = start();
  g.to(0.04, 5).to(0.0, 5).to(0.6, 10).to(0.51, 3).to(1.0, 17).to(0.51, 17).to(-0.8, 20).to(0.0, 20);
  ASSERT_EQ(naive_first_peak(g), 20) << "the signal must fool the naive rule";
  const analysis::ArrivalPick p = analysis::pick_arrival(g.t, g.s, 1e9);
  ASSERT_TRUE(p.peak_found);
  EXPECT_EQ(p.peak_index, 40);
  EXPECT_NEAR(p.peak_time, 40.0, 1e-9);  // symmetric about the top: the parabola's vertex is there
  EXPECT_NEAR(p.peak_height, 1.0, 1e-3);
  // the onset (10 % of the peak) lies on the ramp from 0 to 0.6: 0.1 = 0.6 (t - 10) / 10
  ASSERT_TRUE(p.threshold_found);
  EXPECT_NEAR(p.threshold_time, 10.0 + 10.0 / 6.0, 1e-9);
  // the precursor: the first lobe above the noise floor (1e-3 of max |s|) that drops by it, the bump
  ASSERT_TRUE(p.precursor_found);
  EXPECT_EQ(p.precursor_index, 5);
}

TEST(ArrivalPicks, ABumpAboveHalfTheHeightThatDipsByMoreThanTheProminenceIsThePeak) {
  // the same shoulder, dipping by 0.11 > 0.1: a lobe top of its own, and the first one above half
  Signal g = start();
  g.to(0.04, 5).to(0.0, 5).to(0.6, 10).to(0.49, 3).to(1.0, 17).to(-0.8, 20).to(0.0, 20);
  const analysis::ArrivalPick p = analysis::pick_arrival(g.t, g.s, 1e9);
  ASSERT_TRUE(p.peak_found);
  EXPECT_EQ(p.peak_index, 20);
}

TEST(ArrivalPicks, AShoulderThatRisesPastItselfHandsThePickToTheHigherTop) {
  // 0.7 at t = 10, a dip of 0.05, 0.72 at t = 14 (just higher), a dip of 0.05 again, then 1.0
  // at t = 30: neither shoulder drops by the prominence before the signal passes it.
  Signal g = start();
  g.to(0.7, 10).to(0.65, 2).to(0.72, 2).to(0.67, 2).to(1.0, 14).to(0.0, 10).to(0.0, 5);
  ASSERT_EQ(naive_first_peak(g), 10);
  const analysis::ArrivalPick p = analysis::pick_arrival(g.t, g.s, 1e9);
  ASSERT_TRUE(p.peak_found);
  EXPECT_EQ(p.peak_index, 30);
}

TEST(ArrivalPicks, ALobeWhoseDropFallsAfterTheReflectionTimeIsNotConfirmed) {
  // the top at t = 20, then a fall that passes the prominence (a drop of 0.1) at t = 22 (0.85);
  // with t_reflect at 21.5 the lobe is cut off and no peak is taken; at 22.5 it is.
  Signal g = start();
  g.to(1.0, 20).to(0.85, 2).to(0.0, 18);
  EXPECT_FALSE(analysis::pick_arrival(g.t, g.s, 21.5).peak_found);
  const analysis::ArrivalPick p = analysis::pick_arrival(g.t, g.s, 22.5);
  ASSERT_TRUE(p.peak_found);
  EXPECT_EQ(p.peak_index, 20);
}

TEST(ArrivalPicks, ALobeBelowHalfTheLargestIsSkippedEvenWithAFullDrop) {
  // a first lobe at 0.49 (below peak_fraction) falling back to zero, then the real one at 1.0
  Signal g = start();
  g.to(0.49, 10).to(0.0, 10).to(1.0, 10).to(0.0, 10);
  const analysis::ArrivalPick p = analysis::pick_arrival(g.t, g.s, 1e9);
  ASSERT_TRUE(p.peak_found);
  EXPECT_EQ(p.peak_index, 30);
  ASSERT_TRUE(p.precursor_found);
  EXPECT_EQ(p.precursor_index, 10);  // it is the precursor
}

// ---- A collision faster than the neighbour skin allows for a few steps. ------------------------
// Two 1 mm spheres (k = 1e5 N/m) approach head-on at 1 m/s from a gap of 1.5 skins (skin 1e-6 m,
// so they are not listed at first). The step (1/200 of the contact duration) closes the gap by
// a tenth of a skin: the list must be rebuilt (after half a skin of displacement bound per
// sphere, i.e. a skin of approach) before they touch. An elastic collision then gives back the
// relative speed and lasts pi sqrt(m*/k). A contact found only once it is deep (a list kept for
// twice the skin: found 2.5 skins = 40 % of the peak overlap deep) is a spring switched on
// compressed: the spheres leave faster than they came.
TEST(NeighbourList, AHeadOnCollisionThatCrossesTheSkinInAFewStepsStaysElastic) {
  const double radius = 1e-3, density = 2000.0, k = 1e5, speed = 1.0, skin = 1e-6;
  System s;
  s.particles.add({0, 0, 0}, radius, density, 0, false);
  s.particles.add({0, 0, 2 * radius + 1.5 * skin}, radius, density, 0, false);
  s.particles.velocity[0] = {0, 0, 0.5 * speed};
  s.particles.velocity[1] = {0, 0, -0.5 * speed};
  s.particles.drop_rotations();
  s.box.lo = {-1, -1, -1};
  s.box.hi = {1, 1, 1};
  s.box.periodic = {false, false, false};
  s.law.normal = LinearSpring{k};
  s.neighbours = NeighbourList(skin);
  const double m_red = 0.5 * s.particles.mass[0];
  const double tc = M_PI * std::sqrt(m_red / k);
  const double dt = tc / 200.0;
  prepare_forces(s, dt, nullptr, false);
  auto gap = [&] { return norm(s.particles.position[1] - s.particles.position[0]) - 2 * radius; };
  double t = 0.0, start = -1.0, end = -1.0, previous = gap();
  for (int step = 0; step < 2000 && end < 0; ++step) {
    velocity_verlet_step(s, dt);
    t += dt;
    const double now = gap();
    if (start < 0 && previous >= 0 && now < 0) start = t - dt * now / (now - previous);
    if (start >= 0 && previous < 0 && now >= 0) end = t - dt * now / (now - previous);
    previous = now;
  }
  ASSERT_GE(end, 0.0) << "the spheres did not separate again";
  const double after = s.particles.velocity[1].z - s.particles.velocity[0].z;
  EXPECT_NEAR(after / speed, 1.0, 1e-3) << "restitution of an undamped linear contact";
  EXPECT_NEAR((end - start) / tc, 1.0, 1e-2) << "contact duration pi sqrt(m*/k)";
  EXPECT_NEAR(s.particles.velocity[0].z + s.particles.velocity[1].z, 0.0, 1e-12) << "momentum";
  EXPECT_GE(s.neighbours.builds(), 3u) << "the list must have been rebuilt on the way in";
}
