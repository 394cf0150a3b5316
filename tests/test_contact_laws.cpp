// The contact laws beyond the linear spring (Hertz, Mindlin, restitution damping, rolling
// resistance) against their analytic solutions and an independent decimal reference.
#include <gtest/gtest.h>

#include <bit>
#include <cmath>
#include <cstdint>
#include <filesystem>
#include <fstream>
#include <numbers>
#include <sstream>
#include <string>
#include <vector>

#include "granwave/contact/restitution.hpp"
#include "granwave/core/sphere.hpp"
#include "granwave/io/config.hpp"
#include "granwave/io/results_file.hpp"
#include "granwave/probe/layer_probes.hpp"
#include "granwave/study/analyse_case.hpp"
#include "granwave/study/case_setup.hpp"
#include "granwave/study/wave_experiment.hpp"
#include "test_support.hpp"

using namespace granwave;

namespace {

constexpr double kRadius = 1e-3, kDensity = 2000.0;

// Distance between two doubles of one sign in units in the last place.
std::int64_t ulps(double a, double b) {
  if (a == b) return 0;
  if ((a < 0) != (b < 0)) return INT64_MAX;
  const auto ia = std::bit_cast<std::int64_t>(std::abs(a)), ib = std::bit_cast<std::int64_t>(std::abs(b));
  return ia > ib ? ia - ib : ib - ia;
}

// tests/reference/pair_forces.txt (written by pair_forces.py in 50-digit decimal arithmetic).
struct ReferenceRow {
  std::string law;
  double p1, p2, overlap, effective_radius, force, energy, stiffness, tangential_stiffness;
};

std::vector<ReferenceRow> reference_rows() {
  std::ifstream in(std::filesystem::path(GRANWAVE_SOURCE_DIR) / "tests" / "reference" / "pair_forces.txt");
  std::vector<ReferenceRow> rows;
  std::string line;
  while (std::getline(in, line)) {
    if (line.empty() || line[0] == '#') continue;
    std::istringstream s(line);
    ReferenceRow r;
    s >> r.law >> r.p1 >> r.p2 >> r.overlap >> r.effective_radius >> r.force >> r.energy >> r.stiffness >> r.tangential_stiffness;
    rows.push_back(r);
  }
  return rows;
}

ContactLaw law_of(const ReferenceRow& r) {
  ContactLaw law;
  if (r.law == "linear") {
    law.normal = LinearSpring{r.p1};
  } else {
    law.normal = HertzSpring{HertzSpring::effective_modulus(r.p1, r.p2)};
    law.tangential = MindlinTangential{MindlinTangential::effective_shear_modulus(r.p1, r.p2), 0.5};
  }
  return law;
}

Vec3 angular_momentum(const System& s) {
  Vec3 L{};
  for (std::size_t i = 0; i < s.particles.size(); ++i) {
    L += s.particles.mass[i] * cross(s.particles.position[i], s.particles.velocity[i]);
    if (s.particles.has_rotations()) L += s.particles.inertia(i) * s.particles.angular_velocity[i];
  }
  return L;
}

double overlap_of(const System& s) {
  return s.particles.radius[0] + s.particles.radius[1] - norm(s.particles.position[0] - s.particles.position[1]);
}

struct Collision {
  double duration = 0.0, max_overlap = 0.0;
  Vec3 va, vb, wa, wb;
};

// Runs until the two spheres have touched and separated again (contact times interpolated).
Collision collide(System& s, double dt) {
  prepare_forces(s, dt);
  Collision c;
  double t = 0.0, start = -1.0, previous = overlap_of(s);
  for (int step = 0; step < 10'000'000; ++step) {
    velocity_verlet_step(s, dt);
    t += dt;
    const double now = overlap_of(s);
    c.max_overlap = std::max(c.max_overlap, now);
    if (start < 0 && previous <= 0.0 && now > 0.0) start = t - dt + dt * (-previous) / (now - previous);
    if (start >= 0 && previous > 0.0 && now <= 0.0) {
      c.duration = t - dt + dt * previous / (previous - now) - start;
      for (int k = 0; k < 10; ++k) velocity_verlet_step(s, dt);
      break;
    }
    previous = now;
  }
  c.va = s.particles.velocity[0], c.vb = s.particles.velocity[1];
  if (s.particles.has_rotations()) c.wa = s.particles.angular_velocity[0], c.wb = s.particles.angular_velocity[1];
  return c;
}

ContactLaw hertz_law(double youngs, double nu) {
  ContactLaw law;
  law.normal = HertzSpring{HertzSpring::effective_modulus(youngs, nu)};
  return law;
}

}  // namespace

// ------------------------------------------------------------------ the pair formulas

TEST(ContactLaws, PairForcesEnergiesAndStiffnessesMatchTheDecimalReferenceWithin8Ulp) {
  const auto rows = reference_rows();
  ASSERT_GE(rows.size(), 50u) << "tests/reference/pair_forces.txt is missing or short";
  for (const auto& r : rows) {
    const ContactLaw law = law_of(r);
    const ContactPair pair{r.overlap, r.effective_radius, 1e-6};
    SCOPED_TRACE(r.law + " p1 " + std::to_string(r.p1) + " overlap " + std::to_string(r.overlap));
    // a handful of roundings each (4/3, E*, sqrt, products): at most a few ulp from the exact value
    EXPECT_LE(ulps(law.normal_force(pair), r.force), 8);
    EXPECT_LE(ulps(law.normal_energy(pair), r.energy), 8);
    EXPECT_LE(ulps(law.normal_stiffness(pair), r.stiffness), 8);
    if (r.law == "hertz") EXPECT_LE(ulps(law.tangential_stiffness(pair), r.tangential_stiffness), 8);
  }
}

TEST(ContactLaws, TheForcePassReproducesTheReferencePairForcesWithin8Ulp) {
  // The dyadic rows: r_i = r_j = 2^-10 m along z at distance 2^-9 - overlap, so that the
  // kernel's geometry (difference, square, root, overlap) is exact and only the law rounds.
  int checked = 0;
  for (const auto& r : reference_rows()) {
    if (r.effective_radius != std::ldexp(1.0, -11)) continue;
    const double radius = std::ldexp(1.0, -10);
    for (const bool generic : {false, true}) {
      ContactLaw law = law_of(r);
      law.tangential = NoTangential{};
      if (generic) law.damping = ConstantViscous{0.0};  // the generic kernel, the dashpot adds +0
      System s = test::two_spheres(law, radius, kDensity, {0, 0, 0}, {0, 0, 2 * radius - r.overlap}, {}, {}, 0.1 * radius);
      prepare_forces(s, 1e-9, nullptr, false);
      const double f = -s.particles.force[0].z;  // pushed down, away from the upper sphere
      // The normal spring's vectorised kernel (linear and Hertz, undamped) takes 1/r from
      // rsqrt14 and a correction (1.5 ulp) and the overlap as R - r^2 / r: an error of 1.5 ulp
      // of R / r ~ 1 is amplified by 2 r / overlap in the overlap, and for Hertz by another
      // half of it through sqrt(R* overlap); only the generic kernel (exact sqrt and
      // subtraction) is held to 8 ulp, the vectorised one to 8 ulp x (2 r / overlap) (x 1.5).
      const bool vectorised = !generic && (r.law == "linear" || r.law == "hertz");
      const double amplified = (r.law == "hertz" ? 1.5 : 1.0) * 2.0 * radius / r.overlap;
      const double allowed = vectorised ? 8.0 * amplified : 8.0;
      EXPECT_LE(static_cast<double>(ulps(f, r.force)), allowed) << r.law << " generic " << generic << " overlap " << r.overlap;
      EXPECT_EQ(s.particles.force[1].z, -s.particles.force[0].z) << "Newton's third law, bit for bit";
      ++checked;
    }
  }
  EXPECT_GE(checked, 30);
}

TEST(ContactLaws, ForceIsMinusTheEnergyDerivativeAndTheStiffnessTheForceDerivative) {
  for (const auto& r : reference_rows()) {
    const ContactLaw law = law_of(r);
    const double d = r.overlap, h = 1e-4 * d;
    auto at = [&](double overlap) { return ContactPair{overlap, r.effective_radius, 1e-6}; };
    // central differences: truncation (h/delta)^2 ~ 1e-8 of the value, rounding ~ 1e-12
    const double dU = (law.normal_energy(at(d + h)) - law.normal_energy(at(d - h))) / (2 * h);
    const double dF = (law.normal_force(at(d + h)) - law.normal_force(at(d - h))) / (2 * h);
    EXPECT_NEAR(dU / law.normal_force(at(d)), 1.0, 1e-7) << r.law << " " << d;
    EXPECT_NEAR(dF / law.normal_stiffness(at(d)), 1.0, 1e-7) << r.law << " " << d;
  }
  // the energy at a force inverts the law (relaxation's energy scale)
  const HertzSpring hertz{HertzSpring::effective_modulus(7e10, 0.25)};
  const ContactPair pair{1e-6, 5e-4, 0.0};
  EXPECT_NEAR(hertz.energy_at_force(hertz.force(pair), 5e-4) / hertz.energy(pair), 1.0, 1e-12);
}

// ------------------------------------------------------------------ Hertz collisions

TEST(HertzContact, HeadOnCollisionLastsAndCompressesAsHertzPredicts) {
  // t_c = 2.9432 delta_max / v and delta_max = (5 m* v^2 / (4 K))^(2/5), K = (4/3) E* sqrt(R*)
  for (const double speed : {0.01, 0.1, 1.0}) {
    const ContactLaw law = hertz_law(1e8, 0.3);
    const double m = sphere_mass(kRadius, kDensity), m_red = 0.5 * m, R = 0.5 * kRadius;
    const double K = 4.0 / 3.0 * HertzSpring::effective_modulus(1e8, 0.3) * std::sqrt(R);
    const double delta_max = std::pow(5.0 * m_red * speed * speed / (4.0 * K), 0.4);
    const double tc = 2.9432 * delta_max / speed;
    System s = test::two_spheres(law, kRadius, kDensity, {0, 0, 0}, {0, 0, 2 * kRadius + 0.5 * delta_max},
                                 {0, 0, 0.5 * speed}, {0, 0, -0.5 * speed}, 0.5 * kRadius);
    s.particles.drop_rotations();
    const Collision c = collide(s, tc / 20000.0);
    EXPECT_NEAR(c.duration / tc, 1.0, 1e-3) << "v " << speed;
    EXPECT_NEAR(c.max_overlap / delta_max, 1.0, 1e-3) << "v " << speed;
    // undamped: an elastic rebound
    EXPECT_NEAR((c.vb.z - c.va.z) / speed, 1.0, 1e-6) << "v " << speed;
  }
}

TEST(HertzContact, RestitutionDampingReboundsWithTheCoefficientAtEverySpeed) {
  for (const double e : {0.9, 0.5, 0.2}) {
    for (const double speed : {0.01, 1.0}) {
      ContactLaw law = hertz_law(1e8, 0.3);
      law.damping = RestitutionViscous{restitution_alpha_hertz(e)};
      const double R = 0.5 * kRadius, m_red = 0.5 * sphere_mass(kRadius, kDensity);
      const double K = 4.0 / 3.0 * HertzSpring::effective_modulus(1e8, 0.3) * std::sqrt(R);
      const double delta_max = std::pow(5.0 * m_red * speed * speed / (4.0 * K), 0.4);
      System s = test::two_spheres(law, kRadius, kDensity, {0, 0, 0}, {0, 0, 2 * kRadius + 0.5 * delta_max},
                                   {0, 0, 0.5 * speed}, {0, 0, -0.5 * speed}, 0.5 * kRadius);
      s.particles.drop_rotations();
      const Collision c = collide(s, 2.9432 * delta_max / speed / 20000.0);
      EXPECT_NEAR((c.vb.z - c.va.z) / speed / e, 1.0, 2e-3) << "e " << e << " v " << speed;
    }
  }
  // the linear law's damping ratio is exact: alpha = 2 zeta with e = exp(-pi zeta / sqrt(1 - zeta^2))
  const double zeta = 0.5 * restitution_alpha_linear(0.3);
  EXPECT_NEAR(std::exp(-std::numbers::pi * zeta / std::sqrt(1 - zeta * zeta)), 0.3, 1e-14);
}

// ------------------------------------------------------------------ Mindlin

namespace {

struct Oblique {
  Collision c;
  double m = 0.0, vt = 0.0, normal_impulse = 0.0, tangential_impulse = 0.0;
  double energy_before = 0.0, energy_after = 0.0;
  Vec3 l_before, l_after;
};

double kinetic(const System& s) { return kinetic_energy(s.particles); }

Oblique mindlin_oblique_impact(double friction, double vt, double vn) {
  ContactLaw law = hertz_law(1e8, 0.3);
  law.tangential = MindlinTangential{MindlinTangential::effective_shear_modulus(1e8, 0.3), friction};
  const double R = 0.5 * kRadius, m = sphere_mass(kRadius, kDensity);
  const double K = 4.0 / 3.0 * HertzSpring::effective_modulus(1e8, 0.3) * std::sqrt(R);
  const double delta_max = std::pow(5.0 * 0.5 * m * vn * vn / (4.0 * K), 0.4);
  const double tc = 2.9432 * delta_max / vn, gap = 0.5 * delta_max;
  // A behind in x so that the spheres line up along z at mid-contact (impulses along z and x)
  const double x0 = -vt * (gap / vn + 0.5 * tc);
  System s = test::two_spheres(law, kRadius, kDensity, {x0, 0, 0}, {0, 0, 2 * kRadius + gap}, {vt, 0, vn}, {0, 0, 0},
                               0.5 * kRadius);
  Oblique o;
  o.m = m;
  o.vt = vt;
  o.energy_before = kinetic(s);
  o.l_before = angular_momentum(s);
  o.c = collide(s, tc / 20000.0);
  o.energy_after = kinetic(s);
  o.l_after = angular_momentum(s);
  o.normal_impulse = m * o.c.vb.z;
  o.tangential_impulse = m * (vt - o.c.va.x);
  return o;
}

}  // namespace

TEST(MindlinContact, ObliqueImpactSlidesAtTheCoulombLimit) {
  const double mu = 0.1;
  const Oblique o = mindlin_oblique_impact(mu, 0.1, 0.1);
  EXPECT_NEAR(o.normal_impulse / (o.m * 0.1), 1.0, 1e-3);
  EXPECT_NEAR(o.tangential_impulse / (mu * o.normal_impulse), 1.0, 1e-2);
  EXPECT_LT(o.energy_after, o.energy_before * (1.0 - 1e-3));  // sliding dissipates
  EXPECT_LT(norm(o.l_after - o.l_before), 1e-10 * o.m * 0.1 * kRadius);
}

TEST(MindlinContact, ObliqueImpactSticksBelowTheCoulombLimit) {
  const double mu = 10.0;
  const Oblique o = mindlin_oblique_impact(mu, 0.001, 0.1);
  EXPECT_GT(std::abs(o.tangential_impulse), 1e-3 * o.m * 0.001);           // the spring acted
  EXPECT_LT(std::abs(o.tangential_impulse), 0.1 * mu * o.normal_impulse);  // far below Coulomb
  EXPECT_LT(1.0 - o.energy_after / o.energy_before, 1e-3);                 // stored and given back
  EXPECT_LT(norm(o.l_after - o.l_before), 1e-10 * o.m * 0.001 * kRadius);
}

// A history far shorter than anything a slip could leave (1e-100 m, partly along the normal:
// it is turned into the tangent plane) must give a finite force, torque and history, on every
// kernel path: the vector kernel's length factor |h| / |h_t| is computed as
// |h|^2 / sqrt(|h|^2 |h_t|^2), whose product underflows there.
TEST(MindlinContact, AVanishinglyShortHistoryGivesFiniteForcesOnEveryKernel) {
  for (const bool damped : {false, true}) {  // the Mindlin kernel (AVX-512 builds), the generic one
    ContactLaw law = hertz_law(1e8, 0.3);
    law.tangential = MindlinTangential{MindlinTangential::effective_shear_modulus(1e8, 0.3), 0.5};
    if (damped) law.damping = ConstantViscous{0.0};
    const double delta = 1e-3 * kRadius;
    System s = test::two_spheres(law, kRadius, kDensity, {0, 0, 0}, {0, 0, 2 * kRadius - delta}, {}, {}, 0.1 * kRadius);
    prepare_forces(s, 1e-9, nullptr, false);
    ASSERT_EQ(s.tangential_history.size(), s.neighbours.entries());
    for (auto& h : s.tangential_history) h = Vec3{1e-100, 0.0, 1e-100};
    prepare_forces(s, 1e-9, nullptr, false);
    for (int p = 0; p < 2; ++p) {
      for (int c = 0; c < 3; ++c) {
        EXPECT_TRUE(std::isfinite(s.particles.force[p][c])) << "damped " << damped;
        EXPECT_TRUE(std::isfinite(s.particles.torque[p][c])) << "damped " << damped;
      }
    }
    for (const auto& h : s.tangential_history)
      for (int c = 0; c < 3; ++c) EXPECT_TRUE(std::isfinite(h[c])) << "damped " << damped;
    EXPECT_LT(std::abs(s.particles.force[0].x), 1e-80) << "the spring of a 1e-100 m history pushes nothing";
  }
}

// ------------------------------------------------------------------ rolling resistance

TEST(RollingResistance, ASphereRollingOnFixedSpheresDeceleratesAtTheSliderTorque) {
  // A sphere held between two fixed spheres (above and below along z, overlap delta each: no
  // net force) spins about y: it rolls on both. Once the rolling sliders slip, each contact
  // resists with the torque R* mu_r F_n, so I dw/dt = -2 R* mu_r F_n until the spin stops.
  const double delta = 1e-6, mu_r = 0.2, k_r = 1e5, w0 = 1000.0;
  ContactLaw law;
  law.normal = LinearSpring{1e5};
  law.rolling = SdsRolling{k_r, 0.0, mu_r};
  System s;
  s.particles.add({0, 0, -(2 * kRadius - delta)}, kRadius, kDensity, 0, true);
  s.particles.add({0, 0, 0}, kRadius, kDensity, 0, false);
  s.particles.add({0, 0, 2 * kRadius - delta}, kRadius, kDensity, 0, true);
  s.particles.angular_velocity[1] = {0, w0, 0};
  s.box.lo = {-1, -1, -1};
  s.box.hi = {1, 1, 1};
  s.box.periodic = {false, false, false};
  s.law = law;
  s.neighbours = NeighbourList(0.1 * kRadius);
  const double fn = 1e5 * delta, R = 0.5 * kRadius, inertia = s.particles.inertia(1);
  const double rate = 2.0 * R * mu_r * fn / inertia;  // [1/s^2]
  const double dt = 1e-8;
  prepare_forces(s, dt);
  // slip sets in after |k_r zeta| = mu_r F_n, zeta = R w t: t_slip = mu_r F_n / (k_r R w0)
  const double t_slip = mu_r * fn / (k_r * R * w0);
  const double t_end = 0.5 * w0 / rate;  // half way to rest
  const long steps = std::lround(t_end / dt);
  for (long n = 0; n < steps; ++n) velocity_verlet_step(s, dt);
  const double expected = w0 - rate * t_end;
  // the sticking start loses less than the slider: at most rate * t_slip
  EXPECT_NEAR(s.particles.angular_velocity[1].y, expected, rate * t_slip + 1e-6 * w0);
  EXPECT_LT(t_slip, 1e-2 * t_end);
  EXPECT_NEAR(s.particles.angular_velocity[1].x, 0.0, 1e-12);
  EXPECT_NEAR(norm(s.particles.velocity[1]), 0.0, 1e-12) << "no force from the rolling part";
}

// ------------------------------------------------------------------ Hertz waves

TEST(HertzWave, UndampedWaveEnergyEqualsTheInjectedEnergy) {
  Config config = test::small_case(60);
  config.contact.model = "hertz";
  config.contact.youngs_modulus = 2.2e9;  // k_n at delta of about 1e5 N/m
  config.wave.duration = 4e-4;
  validate(config);
  Progress quiet(true);
  const Packing packing = build_packing(config);
  const WaveResult r = run_wave(packing, config, quiet);
  const double m = packing.particles.mass[0];
  const double injected = 16 * m * config.wave.velocity * config.wave.velocity / 2;
  EXPECT_NEAR(r.injected_energy / injected, 1.0, 1e-12);
  double worst = 0.0;
  for (std::size_t t = 0; t < r.recording.samples(); ++t)
    worst = std::max(worst, std::abs((r.recording.kinetic[t] + r.recording.elastic[t] - r.elastic_energy0) / injected - 1.0));
  EXPECT_LT(worst, 1e-3);
}

TEST(HertzWave, TheoryAndFrontSpeedsScaleAsTheQuarterPowerOfTheOverlap) {
  // Hertzian square-layer FCC: k_n = 2 E* sqrt(R* delta), so v / l = sqrt(k_n / m) ~ delta^(1/4)
  // (p^(1/6)). The measured first-peak speed lags the long-wave speed of the lattice by the
  // chain's dispersion (a short packing: a fifth), the same fraction at every pressure; it
  // follows the quarter power within 1 %. The kick is weak against each overlap (strain
  // amplitude 1e-4 of delta / l), so the contacts stay in their linear range.
  Progress quiet(true);
  std::vector<double> theory, measured;
  const std::filesystem::path dir = std::filesystem::temp_directory_path() / ("granwave-hertz-" + std::to_string(::getpid()));
  std::filesystem::create_directories(dir);
  for (const double overlap_ratio : {1e-4, 1e-3, 1e-2}) {
    Config config = test::small_case(50);
    config.name = "hertz";
    config.contact.model = "hertz";
    config.contact.youngs_modulus = 2.2e9;
    config.packing.overlap_ratio = overlap_ratio;
    config.wave.sample_interval = 5e-7;
    const double l = 2 * config.packing.radius - config.packing.overlap();
    config.wave.velocity = 1e-4 * theory_speed_monodisperse(config) * config.packing.overlap() / l;
    validate(config, Purpose::Analysis);
    theory.push_back(theory_speed_monodisperse(config) / l / std::pow(overlap_ratio, 0.25));
    const WaveResult r = run_wave(build_packing(config), config, quiet);
    const std::filesystem::path file = dir / ("results-" + std::to_string(theory.size()) + ".h5");
    write_results(file, config, r, "");
    const AnalysisResult a = analyse_results(file);
    ASSERT_TRUE(a.peak_fit.ok) << overlap_ratio;
    EXPECT_NEAR(a.theory.p_speed_z / theory_speed_monodisperse(config), 1.0, 1e-9) << overlap_ratio;
    measured.push_back(a.peak_fit.speed / l / std::pow(overlap_ratio, 0.25));
    EXPECT_GT(a.peak_fit.speed / theory_speed_monodisperse(config), 0.7) << overlap_ratio;
    EXPECT_LT(a.peak_fit.speed / theory_speed_monodisperse(config), 1.0) << overlap_ratio;
  }
  std::filesystem::remove_all(dir);
  EXPECT_NEAR(theory[1] / theory[0], 1.0, 1e-9);
  EXPECT_NEAR(theory[2] / theory[0], 1.0, 1e-9);
  EXPECT_NEAR(measured[1] / measured[0], 1.0, 1e-2);
  EXPECT_NEAR(measured[2] / measured[0], 1.0, 1e-2);
}

// ------------------------------------------------------------------ configuration

TEST(ContactConfig, HertzKeysBuildTheirLawAndMeaninglessCombinationsAreRefused) {
  const Config c = parse_config(
      "[contact]\nmodel = \"hertz\"\nyoungs_modulus = 7e10\npoisson_ratio = 0.25\ntangential = \"mindlin\"\nfriction = "
      "0.5\nrestitution = 0.8\nrolling_stiffness = 1e3\nrolling_friction = 0.1\n[wave]\ntime_step = 1e-9\nsample_interval = 1e-7\nduration = 1e-5\n[relaxation]\ntime_step = 1e-10\n",
      "hertz.toml");
  const ContactLaw law = contact_law(c);
  EXPECT_TRUE(std::holds_alternative<HertzSpring>(law.normal));
  EXPECT_TRUE(std::holds_alternative<MindlinTangential>(law.tangential));
  EXPECT_TRUE(std::holds_alternative<RestitutionViscous>(law.damping));
  EXPECT_TRUE(std::holds_alternative<SdsRolling>(law.rolling));
  EXPECT_EQ(std::get<HertzSpring>(law.normal).modulus, 7e10 / (2 * (1 - 0.0625)));
  // the resolved configuration reads back as the same law
  const Config again = parse_config(to_toml(c), "resolved.toml");
  EXPECT_EQ(to_toml(again), to_toml(c));
  // earlier keys keep their meaning: a tangential stiffness alone is a linear tangential spring
  const Config old = parse_config("[contact]\ntangential_stiffness = 5e4\nfriction = 0.3\n", "old.toml");
  EXPECT_EQ(old.contact.tangential, "linear");
  EXPECT_TRUE(std::holds_alternative<LinearTangential>(contact_law(old).tangential));
  struct Bad {
    std::string text, expect;
  };
  for (const Bad& b : std::vector<Bad>{
           {"[contact]\nmodel = \"hertz\"\n", "contact.youngs_modulus"},
           {"[contact]\ntangential = \"mindlin\"\n", "contact.model = \"hertz\""},
           {"[contact]\ntangential = \"none\"\ntangential_stiffness = 1e4\n", "contact.tangential = \"linear\""},
           {"[contact]\ntangential = \"linear\"\n", "contact.tangential_stiffness > 0"},
           // a tangential spring without friction: its Coulomb limit mu F_n is 0, it never pushes
           {"[contact]\ntangential_stiffness = 5e4\n", "contact.friction > 0"},
           {"[contact]\nmodel = \"hertz\"\nyoungs_modulus = 7e10\ntangential = \"mindlin\"\nfriction = 0\n", "contact.friction > 0"},
           {"[contact]\ndamping = 0.01\nrestitution = 0.5\n", "keep one"},
           {"[contact]\nrolling_stiffness = 1e3\n", "contact.rolling_friction"},
           {"[contact]\nmodel = \"hertz\"\nyoungs_modulus = 7e10\npoisson_ratio = 0.7\n", "contact.poisson_ratio"},
           {"[contact]\nmodel = \"herz\"\n", "contact.model"},
       }) {
    try {
      parse_config(b.text, "bad.toml");
      ADD_FAILURE() << "accepted: " << b.text;
    } catch (const Error& e) {
      EXPECT_NE(std::string(e.what()).find(b.expect), std::string::npos) << e.what();
    }
  }
}

TEST(ContactConfig, TheStabilityLimitFollowsTheHertzStiffness) {
  // A Hertz law with the same tangent stiffness at the lattice overlap as a linear spring has
  // the same stability limit (monodisperse: the stiffest contact is the lattice contact).
  Config hertz;
  hertz.contact.model = "hertz";
  hertz.contact.poisson_ratio = 0.0;
  const double R = 0.5 * hertz.packing.radius, delta = hertz.packing.overlap();
  hertz.contact.youngs_modulus = 2.0 * 1e5 / (2.0 * std::sqrt(R * delta));  // E* = E / 2 at nu = 0
  Config linear;
  EXPECT_NEAR(lattice_normal_stiffness(hertz) / 1e5, 1.0, 1e-12);
  EXPECT_NEAR(stability_limit(hertz) / stability_limit(linear), 1.0, 1e-12);
  EXPECT_NEAR(theory_speed_monodisperse(hertz) / theory_speed_monodisperse(linear), 1.0, 1e-12);
  // ten times E: ten times stiffer (k_n ~ E), the limit 1/sqrt(10) of it
  hertz.contact.youngs_modulus *= 10.0;
  EXPECT_NEAR(stability_limit(hertz) / stability_limit(linear), 1.0 / std::sqrt(10.0), 1e-12);
}
