// Every path of the force pass against an independent brute-force reference
// (tests/reference/brute_force.hpp: all pairs, minimum image, long double, the law's formulas):
// forces, torques, kicked velocities and spins, tangential histories, layer stress, layer
// elastic energy, layer motion, contact count.
//
// A case is a law (a row of Config snippets below) x mono- or polydisperse x a small packing
// (<= 8192 spheres: the lane/window path of the AVX-512 kernel) or a large one (> 8192: the
// packed path) x a jiggled or a hot state. Each case runs every path, under 1 and 2 OpenMP
// threads: compute_forces without and with a ForceSample (unsampled, sampled), with the closing
// half kick (plain), and compute_forces_kicking_twice (fused), with and without a sample.
//
// The systems are built as the code builds them: Config text -> parse_config -> build_packing ->
// make_system (-> contact_law), then perturbed. The reference's law comes from the same Config
// text, read by the reference itself (not from the engine's ContactLaw). A law whose keys the
// config does not accept yet (parse_config throws) is pending: its cases are skipped with the
// reason, and turn on by themselves when the keys land.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <limits>
#include <random>
#include <sstream>
#include <string>
#include <vector>

#ifdef GRANWAVE_HAVE_OPENMP
#include <omp.h>
#endif

#include "granwave/core/error.hpp"
#include "granwave/engine/force_pass.hpp"
#include "granwave/io/config.hpp"
#include "granwave/study/case_setup.hpp"
#include "reference/brute_force.hpp"
#include "reference/law_table.hpp"

using namespace granwave;
namespace ref = granwave::reference;

namespace {

enum class Dispersity { Monodisperse, Polydisperse };
enum class Size { SmallWindowPath, LargePackedPath };
enum class State { Jiggled, Hot };

using reference::LawRow;
using reference::kLaws;

struct Case {
  LawRow law;
  Dispersity dispersity;
  Size size;
  State state;
};

void PrintTo(const Case& c, std::ostream* os) { *os << c.law.name; }

std::string case_name(const testing::TestParamInfo<Case>& info) {
  const Case& c = info.param;
  return std::string(c.law.name) + (c.dispersity == Dispersity::Monodisperse ? "_monodisperse" : "_polydisperse") +
         (c.size == Size::SmallWindowPath ? "_small_window_path" : "_large_packed_path") +
         (c.state == State::Jiggled ? "_jiggled" : "_hot");
}

std::vector<Case> all_cases() {
  std::vector<Case> cases;
  for (const LawRow& law : kLaws)
    for (Dispersity d : {Dispersity::Monodisperse, Dispersity::Polydisperse})
      for (Size size : {Size::SmallWindowPath, Size::LargePackedPath})
        for (State state : {State::Jiggled, State::Hot}) cases.push_back({law, d, size, state});
  return cases;
}

// Small: 8 x 8 x (16 + 2 frozen) = 1152 spheres (above the 1024 from which the pass runs in
// threads, below the 8192 of the lane copy). Large: 24 x 24 x (14 + 2) = 9216 (packed list).
// Polydispersity 1: radii a0 +- delta, so that some lattice pairs open (listed, not touching:
// their histories must be reset) and the overlaps spread over 0 .. 3 delta.
std::string case_text(const Case& c) {
  const bool small = c.size == Size::SmallWindowPath;
  std::ostringstream t;
  t << "name = \"reference\"\n[packing]\nnx = " << (small ? 8 : 24) << "\nny = " << (small ? 8 : 24)
    << "\nlayers = " << (small ? 16 : 14) << "\npolydispersity = " << (c.dispersity == Dispersity::Polydisperse ? 1.0 : 0.0)
    << "\nseed = 11\n[wave]\ntime_step = 1e-7\n"
    << c.law.contact;
  return t.str();
}

double uniform(std::mt19937_64& rng) { return static_cast<double>(rng() >> 11) * 0x1p-53; }  // [0, 1)
double symmetric(std::mt19937_64& rng) { return 2.0 * uniform(rng) - 1.0; }                  // [-1, 1)

// Jiggled: every sphere displaced by up to 0.1 delta along each axis. Hot: jiggled, and every
// mobile sphere given a random velocity of up to 0.1 m/s per component and (if it rotates) a
// spin of up to 0.1 m/s / a0. Then the list is built (it wraps the positions) and, for a
// tangential law, every listed pair gets a random history (up to twice the length at which
// the spring reaches the Coulomb limit, in any direction, not in the tangent plane) stored as
// the engine stores it: +xi for i against j, -xi for j against i.
// history_scale: the spring length at which a typical contact (overlap delta, R* = a0 / 2)
// reaches the Coulomb limit, mu F_n / k_t.
// rolling_scale: the same for the rolling spring, mu_r F_n / k_r.
void perturb(System& s, const Config& config, State state, double history_scale, double rolling_scale, std::mt19937_64& rng) {
  const double delta = config.packing.overlap();
  auto& p = s.particles;
  for (auto& x : p.position) x += 0.1 * delta * Vec3{symmetric(rng), symmetric(rng), symmetric(rng)};
  if (state == State::Hot) {
    for (std::size_t i = 0; i < p.size(); ++i) {
      if (p.frozen[i]) continue;
      p.velocity[i] = 0.1 * Vec3{symmetric(rng), symmetric(rng), symmetric(rng)};
      if (p.has_rotations()) p.angular_velocity[i] = (0.1 / config.packing.radius) * Vec3{symmetric(rng), symmetric(rng), symmetric(rng)};
    }
  }
  s.rebuild_neighbours();
  // back: the history of j against i from that of i against j. The tangential spring's is
  // the opposite (the slip of j against i is minus that of i against j); the rolling spring's is
  // the same (v_r = R* (w_i - w_j) x n_ij is symmetric in i, j: both sides roll alike).
  auto fill = [&](std::vector<Vec3>& history, double scale, double back_sign) {
    history.assign(s.neighbours.entries(), Vec3{});
    const auto& nbr = s.neighbours.indices();
    const std::size_t stride = s.neighbours.stride();
    for (std::uint32_t a = 0; a < s.neighbours.rows(); ++a)
      for (std::uint32_t slot = 0; slot < s.neighbours.count(a); ++slot) {
        const std::uint32_t b = nbr[slot * stride + a];
        if (b < a) continue;
        const Vec3 xi = (scale * uniform(rng) / std::sqrt(3.0)) * Vec3{symmetric(rng), symmetric(rng), symmetric(rng)};
        history[slot * stride + a] = xi;
        for (std::uint32_t back = 0; back < s.neighbours.count(b); ++back)
          if (nbr[back * stride + b] == a) history[back * stride + b] = back_sign * xi;
      }
  };
  if (s.law.has_tangential()) fill(s.tangential_history, 2.0 * history_scale, -1.0);
  if (s.law.has_rolling()) fill(s.rolling_history, 2.0 * rolling_scale, +1.0);
}

// mu F_n / k_t of a typical contact of the lattice: overlap delta, R* = a0 / 2.
double coulomb_length(const ref::Law& law, const Config& config) {
  const ref::real delta = config.packing.overlap(), r_eff = 0.5L * config.packing.radius;
  const ref::real fn = law.normal == ref::Law::Normal::Linear
                           ? law.stiffness * delta
                           : 4.0L / 3 * law.effective_modulus() * std::sqrt(r_eff) * std::pow(delta, 1.5L);
  const ref::real kt = law.tangential == ref::Law::Tangential::Mindlin
                           ? 8 * law.effective_shear_modulus() * std::sqrt(r_eff * delta)
                           : law.tangential_stiffness;
  return kt > 0 ? static_cast<double>(law.friction * fn / kt) : 0.0;
}

double rolling_length(const ref::Law& law, const Config& config) {
  if (!law.rolling) return 0.0;
  const ref::real delta = config.packing.overlap(), r_eff = 0.5L * config.packing.radius;
  const ref::real fn = law.normal == ref::Law::Normal::Linear
                           ? law.stiffness * delta
                           : 4.0L / 3 * law.effective_modulus() * std::sqrt(r_eff) * std::pow(delta, 1.5L);
  return static_cast<double>(law.rolling_friction * fn / law.rolling_stiffness);
}

ref::V3 to_ref(const Vec3& v) { return {v.x, v.y, v.z}; }

ref::State reference_state(const System& s) {
  const auto& p = s.particles;
  ref::State r;
  r.box.lo = to_ref(s.box.lo);
  r.box.hi = to_ref(s.box.hi);
  for (int a = 0; a < 3; ++a) r.box.periodic[a] = s.box.periodic[a];
  for (std::size_t i = 0; i < p.size(); ++i) {
    r.position.push_back(to_ref(p.position[i]));
    r.velocity.push_back(to_ref(p.velocity[i]));
    r.angular_velocity.push_back(p.has_rotations() ? to_ref(p.angular_velocity[i]) : ref::V3{});
    r.radius.push_back(p.radius[i]);
    r.mass.push_back(p.mass[i]);
    r.frozen.push_back(p.frozen[i] != 0);
    r.layer.push_back(p.layer[i]);
  }
  return r;
}

ref::Histories pair_histories(const System& s, const std::vector<Vec3>& history) {
  ref::Histories h;
  if (history.size() != s.neighbours.entries()) return h;
  for (std::uint32_t a = 0; a < s.neighbours.rows(); ++a)
    for (std::uint32_t slot = 0; slot < s.neighbours.count(a); ++slot) {
      const std::size_t e = slot * s.neighbours.stride() + a;
      const std::uint32_t b = s.neighbours.indices()[e];
      if (a < b) h[{a, b}] = to_ref(history[e]);
    }
  return h;
}

// ---- Tolerances. ------------------------------------------------------------------------------
// kRelative, of the sum of the magnitudes of the terms (per particle: its contacts' |pair
// force|; per layer: sum arm |f| / V for the stress, the pair energies for the elastic energy).
// The overlap (1e-6 m) is the difference of a centre distance of 2e-3 m and the radii, from
// coordinates up to 0.05 m: the engine's double coordinates and minimum image (d -= L round(d/L)
// across the box) carry a few ulps of 0.05 m, 1e-17 m, i.e. ~1e-11 of the overlap and so of each
// contact force (and ~2e-11 of each energy, which goes as overlap^2); the AVX-512 kernel's 1/r
// from rsqrt14 + one correction is at most 1.5 ulp off (~3e-13 of a force at overlap/r = 1e-3),
// and the sums of up to 14 terms in another order add a few ulps. 1e-10 leaves a margin of 5 or
// more over these, and is 1e6 times below what a wrong arm (r instead of r - overlap/2: 5e-4 of
// the stress) or any wrong factor of the law changes.
constexpr double kRelativeAll = 1e-10;
// For a Hertz restitution law the dashpot's alpha(e) is known to ref::Law::alpha_precision
// only (two numerical integrations of the collision): that much is added.
double kRelative = kRelativeAll;
constexpr double kEps = std::numeric_limits<double>::epsilon();

// The largest |engine - reference| / bound over a set of values, and where it was.
struct Worst {
  const char* what;
  // how an index reads: "particle 12 y", "layer 3 yz", ...
  std::string (*describe)(std::size_t) = [](std::size_t i) { return "index " + std::to_string(i); };
  double ratio = 0.0;
  std::size_t at = 0;
  double engine = 0.0, reference = 0.0, bound = 0.0;
  void add(std::size_t index, double e, ref::real r, double b) {
    const double diff = std::abs(static_cast<double>(static_cast<ref::real>(e) - r));
    const double q = b > 0.0 ? diff / b : (diff > 0.0 ? HUGE_VAL : 0.0);
    if (!(q <= ratio)) ratio = q, at = index, engine = e, reference = static_cast<double>(r), bound = b;
  }
};

// GRANWAVE_REFERENCE_MARGINS=1 prints every worst ratio (to see how close each path comes).
void expect_within(const Worst& w) {
  static const bool print = std::getenv("GRANWAVE_REFERENCE_MARGINS") != nullptr;
  if (print) std::printf("  %-24s worst %.3g of its bound\n", w.what, w.ratio);
  EXPECT_LE(w.ratio, 1.0) << w.what << ": worst at " << w.describe(w.at) << ": engine " << w.engine << ", reference "
                          << w.reference << ", allowed |difference| " << w.bound << " (" << w.ratio << " x)";
}

std::string particle_axis(std::size_t i) { return "particle " + std::to_string(i / 3) + " " + "xyz"[i % 3]; }
std::string layer_component(std::size_t i) {
  return "layer " + std::to_string(i / 9) + " " + "xyz"[(i % 9) / 3] + "xyz"[i % 3];
}
std::string layer_slot(std::size_t i) { return "layer " + std::to_string(static_cast<long>(i) - 1); }
std::string entry_axis(std::size_t i) { return "list entry " + std::to_string(i / 3) + " " + "xyz"[i % 3]; }

enum class Path { Unsampled, Sampled, ClosingKick, ClosingKickSampled, Fused, FusedSampled };
const char* path_name(Path p) {
  switch (p) {
    case Path::Unsampled: return "compute_forces, unsampled";
    case Path::Sampled: return "compute_forces, sampled";
    case Path::ClosingKick: return "compute_forces with the closing half kick, unsampled";
    case Path::ClosingKickSampled: return "compute_forces with the closing half kick, sampled";
    case Path::Fused: return "compute_forces_kicking_twice (fused), unsampled";
    default: return "compute_forces_kicking_twice (fused), sampled";
  }
}

std::vector<double> motion_of(const System& s, int layers) {
  std::vector<double> out(motion_values(layers));
  motion_sums(s, layers, out);
  return out;
}

// Layer motion (velocity sums, counts, kinetic energy per layer) against the reference's, for
// velocities `kicks` kicks away from where the bounds dv, dw (one kick) were taken. Bounds: the
// sums of the per-sphere velocity bounds; for the kinetic energy m |v| |dv| + I |w| |dw| per
// sphere; and a few ulps of each sum.
void expect_motion(const std::vector<double>& got, const std::vector<ref::real>& want, const ref::State& at,
                   const Particles& p0, int layers, double kicks, const std::vector<double>& dv, const std::vector<double>& dw) {
  ASSERT_EQ(got.size(), want.size());
  const std::size_t L = static_cast<std::size_t>(layers);
  std::vector<double> velocity_bound(L, 0.0), kinetic_bound(L + 2, 0.0);
  for (std::size_t i = 0; i < at.size(); ++i) {
    if (p0.frozen[i]) continue;
    const double speed = static_cast<double>(ref::length(at.velocity[i]));
    const double spin = static_cast<double>(ref::length(at.angular_velocity[i]));
    const double inertia = 0.4 * p0.mass[i] * p0.radius[i] * p0.radius[i];
    const double kinetic = 0.5 * p0.mass[i] * speed * speed + 0.5 * inertia * spin * spin;
    kinetic_bound[ref::layer_slot(p0.layer[i], layers)] +=
        std::sqrt(3.0) * kicks * (p0.mass[i] * speed * dv[i] + inertia * spin * dw[i]) + 16 * kEps * kinetic;
    if (p0.layer[i] >= 0 && p0.layer[i] < layers)
      velocity_bound[static_cast<std::size_t>(p0.layer[i])] += kicks * dv[i] + 8 * kEps * speed;
  }
  Worst mv{"layer velocity sum"}, count{"layer count"}, kin{"layer kinetic energy", layer_slot};
  for (std::size_t l = 0; l < L; ++l) {
    for (std::size_t c = 0; c < 3; ++c) mv.add(3 * l + c, got[3 * l + c], want[3 * l + c], velocity_bound[l] + 1e-300);
    count.add(l, got[3 * L + l], want[3 * L + l], 0.0);
  }
  for (std::size_t l = 0; l < L + 2; ++l) kin.add(l, got[4 * L + l], want[4 * L + l], kinetic_bound[l] + 1e-300);
  expect_within(mv);
  expect_within(count);
  expect_within(kin);
}

class ForcePass : public testing::TestWithParam<Case> {};

}  // namespace

TEST_P(ForcePass, MatchesTheBruteForceReferenceOnEveryPath) {
  const Case& c = GetParam();
  Config config;
  try {
    config = parse_config(case_text(c), c.law.name);
  } catch (const Error& e) {
    if (c.law.now) FAIL() << "the config refuses a law it supports today: " << e.what();
    GTEST_SKIP() << "pending: the config does not accept this law's keys yet (" << e.what() << ")";
  }
  Packing packing = build_packing(config);
  const LayerGeometry geometry = layer_geometry(packing);
  System base = make_system(std::move(packing), config);
  const ref::Law law = ref::law_from_contact_section(c.law.contact);
  kRelative = kRelativeAll + static_cast<double>(law.alpha_precision);
  std::mt19937_64 rng(20261216);
  perturb(base, config, c.state, coulomb_length(law, config), rolling_length(law, config), rng);
  ASSERT_EQ(base.particles.size() > 8192, c.size == Size::LargePackedPath);

  // the reference read the same numbers as parse_config (the keys both know today)
  EXPECT_EQ(static_cast<double>(law.damping_coefficient), config.contact.damping);
  if (law.normal == ref::Law::Normal::Linear) EXPECT_EQ(static_cast<double>(law.stiffness), config.contact.stiffness);
  if (law.tangential == ref::Law::Tangential::Linear) {
    EXPECT_EQ(static_cast<double>(law.tangential_stiffness), config.contact.tangential_stiffness);
    EXPECT_EQ(static_cast<double>(law.friction), config.contact.friction);
  }
  if (law.normal == ref::Law::Normal::Hertz) {
    EXPECT_EQ(static_cast<double>(law.youngs_modulus), config.contact.youngs_modulus);
    EXPECT_EQ(static_cast<double>(law.poisson_ratio), config.contact.poisson_ratio);
  }
  EXPECT_EQ(static_cast<double>(law.restitution), config.contact.restitution);
  EXPECT_EQ(static_cast<double>(law.rolling_stiffness), config.contact.rolling_stiffness);
  ASSERT_EQ(base.law.has_tangential(), law.tangential != ref::Law::Tangential::None)
      << "the engine and the reference read the law differently";
  ASSERT_EQ(base.law.has_rolling(), law.rolling) << "the engine and the reference read the law differently";
  const bool velocity_dependent = law.damping != ref::Law::Damping::None || law.has_springs();
  const bool linear_spring_only = !velocity_dependent && law.normal == ref::Law::Normal::Linear;
  const bool rotating = base.particles.has_rotations();
  const double dt = config.wave.time_step, h = 0.5 * dt;
  const ref::State state = reference_state(base);
  const ref::Result expected = ref::evaluate(state, law, geometry.layers, geometry.volume, dt,
                                             pair_histories(base, base.tangential_history), pair_histories(base, base.rolling_history));
  ASSERT_GT(expected.contacts, 0u);
  if (law.tangential != ref::Law::Tangential::None) {
    // the case must exercise both branches of the Coulomb rule
    ASSERT_GT(expected.sticking, 0u);
    ASSERT_GT(expected.sliding, 0u);
  }
  if (law.rolling) {
    ASSERT_GT(expected.rolling_sliding, 0u);
    ASSERT_LT(expected.rolling_sliding, expected.contacts);
  }

  // the contact count: collect_contacts' pairs with overlap > 0
  {
    System s = base;
    collect_contacts(s);
    std::size_t touching = 0;
    for (double o : s.contacts.overlap) touching += o > 0.0 ? 1 : 0;
    EXPECT_EQ(touching, expected.contacts);
  }

  const auto& p0 = base.particles;
  const std::size_t n = p0.size();
  std::vector<Vec3> forces_one_thread;
  std::vector<double> stress_one_thread;
  for (int threads : {1, 2}) {
#ifdef GRANWAVE_HAVE_OPENMP
    omp_set_num_threads(threads);
#else
    if (threads > 1) continue;
#endif
    for (Path path : {Path::Unsampled, Path::Sampled, Path::ClosingKick, Path::ClosingKickSampled, Path::Fused,
                      Path::FusedSampled}) {
      SCOPED_TRACE(testing::Message() << path_name(path) << ", " << threads << " thread(s)");
      const bool sampled = path == Path::Sampled || path == Path::ClosingKickSampled || path == Path::FusedSampled;
      const bool fused = path == Path::Fused || path == Path::FusedSampled;
      const int kicks = fused ? 2 : (path == Path::ClosingKick || path == Path::ClosingKickSampled) ? 1 : 0;
      System s = base;
      ForceSample sample;
      sample.geometry = geometry;
      ForceSample* sp = sampled ? &sample : nullptr;
      if (fused) {
        const bool done = compute_forces_kicking_twice(s, h, sp);
        // only where forces do not read velocities; granwave fuses the linear spring alone (its
        // vectorised kernel), other velocity-free laws (Hertz) fall back to the plain pass
        if (velocity_dependent) EXPECT_FALSE(done) << "fused although the forces read velocities";
        if (linear_spring_only) EXPECT_TRUE(done) << "the linear spring's pass refused to fuse";
        if (!done) {
          // refused: nothing may have changed
          EXPECT_EQ(std::memcmp(s.particles.velocity.data(), p0.velocity.data(), n * sizeof(Vec3)), 0);
          continue;
        }
      } else {
        compute_forces(s, dt, kicks ? h : 0.0, sp);
      }
      const auto& p = s.particles;

      // forces and torques (the fused pass leaves the forces stale)
      if (!fused) {
        Worst f{"force", particle_axis};
        for (std::size_t i = 0; i < n; ++i)
          for (int a = 0; a < 3; ++a)
            f.add(3 * i + a, p.force[i][a], expected.force[i][a], kRelative * static_cast<double>(expected.force_scale[i]) + 1e-300);
        expect_within(f);
        if (rotating) {
          Worst t{"torque", particle_axis};
          for (std::size_t i = 0; i < n; ++i)
            for (int a = 0; a < 3; ++a)
              t.add(3 * i + a, p.torque[i][a], expected.torque[i][a], kRelative * static_cast<double>(expected.torque_scale[i]) + 1e-300);
          expect_within(t);
        }
        if (path == Path::Unsampled) {
          if (threads == 1) forces_one_thread = p.force;
          else EXPECT_EQ(std::memcmp(p.force.data(), forces_one_thread.data(), n * sizeof(Vec3)), 0)
              << "the forces depend on the number of threads";
        }
      }

      // velocities after the kicks: v0 + kicks h F / m (frozen spheres keep theirs); the spin
      // likewise with T / I. Bound: the force bound through h / m, and 4 ulps of the velocity.
      std::vector<ref::V3> v_closed(n), w_closed(n);  // after the closing kick
      std::vector<ref::V3> v_final(n), w_final(n);    // after the pass
      std::vector<double> dv(n, 0.0), dw(n, 0.0);     // bounds of one kick
      {
        Worst v{"velocity", particle_axis}, w{"angular velocity", particle_axis};
        for (std::size_t i = 0; i < n; ++i) {
          const ref::real m = p0.mass[i], inertia = ref::real(2) / 5 * m * p0.radius[i] * p0.radius[i];
          const bool mobile = !p0.frozen[i];
          const ref::V3 v0 = to_ref(p0.velocity[i]);
          v_closed[i] = mobile && kicks ? v0 + (h / m) * expected.force[i] : v0;
          const ref::V3 v_end = mobile ? v0 + (kicks * h / m) * expected.force[i] : v0;
          v_final[i] = v_end;
          dv[i] = mobile ? static_cast<double>(h / m) * kRelative * static_cast<double>(expected.force_scale[i]) : 0.0;
          for (int a = 0; a < 3; ++a)
            v.add(3 * i + a, p.velocity[i][a], v_end[a],
                  kicks * dv[i] + 4 * kEps * std::abs(static_cast<double>(v_end[a])) + 1e-300);
          if (!rotating) continue;
          const ref::V3 w0 = to_ref(p0.angular_velocity[i]);
          const ref::V3 w_end = mobile && kicks ? w0 + (h / inertia) * expected.torque[i] : w0;
          w_closed[i] = w_final[i] = w_end;
          dw[i] = mobile ? static_cast<double>(h / inertia) * kRelative * static_cast<double>(expected.torque_scale[i]) : 0.0;
          for (int a = 0; a < 3; ++a)
            w.add(3 * i + a, p.angular_velocity[i][a], w_end[a], kicks * dw[i] + 4 * kEps * std::abs(static_cast<double>(w_end[a])) + 1e-300);
        }
        expect_within(v);
        if (rotating) expect_within(w);
      }

      // tangential histories: touching pairs as the reference left them (i against j: +xi,
      // j against i: -xi), pairs listed but not touching reset to zero. Bound: kRelative of the
      // longest history (sliding springs are cut back to mu F_n / k_t: the force's precision).
      auto check_history = [&](const char* what, const std::vector<Vec3>& history, const ref::Histories& want_pairs, ref::real longest,
                               ref::real back_sign) {
        Worst xi{what, entry_axis};
        const double bound = kRelative * static_cast<double>(longest);
        for (std::uint32_t a = 0; a < s.neighbours.rows(); ++a)
          for (std::uint32_t slot = 0; slot < s.neighbours.count(a); ++slot) {
            const std::size_t e = slot * s.neighbours.stride() + a;
            const std::uint32_t b = s.neighbours.indices()[e];
            const auto it = want_pairs.find({std::min(a, b), std::max(a, b)});
            const ref::V3 want = it == want_pairs.end() ? ref::V3{} : (a < b ? it->second : back_sign * it->second);
            for (int c3 = 0; c3 < 3; ++c3) xi.add(3 * e + c3, history[e][c3], want[c3], bound);
          }
        expect_within(xi);
        // the two ends of a pair compute their springs from exactly opposite separations and
        // slips: their histories are exactly opposite (tangential) or equal (rolling), to the last
        // bit (Newton's third law for the tangential force too)
        std::size_t unequal = 0, first_unequal = 0;
        for (std::uint32_t a = 0; a < s.neighbours.rows(); ++a)
          for (std::uint32_t slot = 0; slot < s.neighbours.count(a); ++slot) {
            const std::size_t e = slot * s.neighbours.stride() + a;
            const std::uint32_t b = s.neighbours.indices()[e];
            if (b <= a || b >= s.neighbours.rows()) continue;
            for (std::uint32_t back = 0; back < s.neighbours.count(b); ++back) {
              const std::size_t f = back * s.neighbours.stride() + b;
              if (s.neighbours.indices()[f] != a) continue;
              const Vec3 want = static_cast<double>(back_sign) * history[e];
              // (equal as numbers: an open pair's zero may carry either sign)
              const bool same = history[f].x == want.x && history[f].y == want.y && history[f].z == want.z;
              if (!same && unequal++ == 0) first_unequal = e;
            }
          }
        EXPECT_EQ(unequal, 0u) << what << ": pairs whose two ends disagree in the last bits, the first at list entry "
                               << first_unequal;
      };
      if (law.tangential != ref::Law::Tangential::None)
        check_history("tangential history", s.tangential_history, expected.tangential, expected.max_history, -1);
      if (law.rolling) check_history("rolling history", s.rolling_history, expected.rolling, expected.max_rolling_history, +1);

      // The layer motion of the state the pass left (motion_sums: what the recorder sums
      // when the pass did not), rotation included.
      {
        ref::State after = state;
        after.velocity = v_final;
        after.angular_velocity = w_final;
        expect_motion(motion_of(s, geometry.layers), ref::motion(after, geometry.layers, rotating), after, p0, geometry.layers,
                      kicks * 1.0, dv, dw);
      }

      if (!sampled) continue;
      // layer stress, elastic energy
      ASSERT_EQ(sample.layer_stress.size(), 9u * geometry.layers);
      ASSERT_EQ(sample.layer_elastic.size(), static_cast<std::size_t>(geometry.layers) + 2);
      {
        Worst sigma{"layer stress", layer_component}, el{"layer elastic energy", layer_slot};
        for (int l = 0; l < geometry.layers; ++l)
          for (int k = 0; k < 9; ++k)
            sigma.add(9 * l + k, sample.layer_stress[9 * l + k], expected.layer_stress[9 * l + k],
                      kRelative * static_cast<double>(expected.stress_scale[l]) + 1e-300);
        for (std::size_t l = 0; l < sample.layer_elastic.size(); ++l)
          el.add(l, sample.layer_elastic[l], expected.layer_elastic[l], kRelative * static_cast<double>(expected.elastic_scale[l]) + 1e-300);
        expect_within(sigma);
        expect_within(el);
        Worst total{"elastic energy"};
        total.add(0, sample.elastic_energy, expected.elastic_energy, kRelative * static_cast<double>(expected.elastic_energy));
        expect_within(total);
        if (path == Path::Sampled) {
          if (threads == 1) stress_one_thread = sample.layer_stress;
          else EXPECT_EQ(stress_one_thread, sample.layer_stress) << "the layer stress depends on the number of threads";
        }
      }

      // layer motion, where the pass closed the step (the normal-spring kernel sums it; a pass
      // that kicks apart from the force loop leaves it to motion_sums)
      if (kicks > 0 && linear_spring_only) EXPECT_TRUE(sample.has_motion) << "a closing pass of the linear spring sums the motion";
      if (kicks == 0) EXPECT_FALSE(sample.has_motion);
      if (sample.has_motion) {
        ref::State closed = state;
        closed.velocity = v_closed;
        closed.angular_velocity = w_closed;
        expect_motion(sample.layer_motion, ref::motion(closed, geometry.layers, rotating), closed, p0, geometry.layers, 1.0, dv, dw);
      }
    }
  }
#ifdef GRANWAVE_HAVE_OPENMP
  omp_set_num_threads(1);
#endif
}

INSTANTIATE_TEST_SUITE_P(EveryLawAndPacking, ForcePass, testing::ValuesIn(all_cases()), case_name);
