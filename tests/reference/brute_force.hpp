#pragma once
// An independent reference for the force pass: every pair i < j of the packing (no neighbour
// list), the minimum image along periodic axes, in long double (64-bit mantissa on x86), one
// pair at a time (no vector code). Written from the formulas of the contact laws (see
// tests/test_reference.cpp and issue 17), not from the engine's kernels: it shares no code with
// src/ (it reads nothing of granwave but what the caller copies into a State).
//
// For a state (positions, velocities, spins, radii, masses, frozen flags, layers, box), a law
// and the spring histories of the pairs, it returns:
//  * the force and torque on every particle;
//  * per recorded layer (0 .. layers-1) the Love-Weber stress, compression positive:
//      sigma_ab = (1/V) sum_{mobile p of the layer} sum_{contacts c of p} arm_p f_a n_b,
//    arm_p = r_p - overlap/2, f the force on p, n the unit normal from the neighbour to p;
//  * the elastic energy per layer -1 .. layers (boundary layers clamped to the ends; each
//    pair's energy split half to each particle's layer);
//  * the contact count and how many tangential springs stick and slide;
//  * the updated spring histories (touching pairs only: the others are reset to zero);
//  * error scales (sums of magnitudes) against which a caller states its tolerances.
// motion() gives the layer motions (velocity sums and counts of the mobile particles of the
// recorded layers, kinetic energy with rotation per layer -1 .. layers).
#include <algorithm>
#include <cmath>
#include <cstddef>
#include <cstdint>
#include <map>
#include <numbers>
#include <stdexcept>
#include <string>
#include <utility>
#include <vector>

namespace granwave::reference {

using real = long double;

struct V3 {
  real x = 0, y = 0, z = 0;
  real& operator[](int a) { return a == 0 ? x : (a == 1 ? y : z); }
  real operator[](int a) const { return a == 0 ? x : (a == 1 ? y : z); }
};
inline V3 operator+(V3 a, V3 b) { return {a.x + b.x, a.y + b.y, a.z + b.z}; }
inline V3 operator-(V3 a, V3 b) { return {a.x - b.x, a.y - b.y, a.z - b.z}; }
inline V3 operator-(V3 a) { return {-a.x, -a.y, -a.z}; }
inline V3 operator*(real s, V3 a) { return {s * a.x, s * a.y, s * a.z}; }
inline real dot(V3 a, V3 b) { return a.x * b.x + a.y * b.y + a.z * b.z; }
inline V3 cross(V3 a, V3 b) { return {a.y * b.z - a.z * b.y, a.z * b.x - a.x * b.z, a.x * b.y - a.y * b.x}; }
inline real length(V3 a) { return std::sqrt(dot(a, a)); }

// The contact law, as the formulas of the issue give it.
//   normal linear:  F = k d,                          E = k d^2 / 2,                      dF/dd = k
//   normal hertz:   F = 4/3 E* sqrt(R*) d^1.5,        E = 8/15 E* sqrt(R*) d^2.5,         E* = E / (2 (1 - nu^2))
//   damping along n on i: -eta v_n, v_n = (v_i - v_j).n; eta = gamma, or (restitution e)
//                   eta = alpha(e) sqrt(m* dF/dd)
//   tangential:     F_t = -k_t xi (xi rotated into the tangent plane, then += dt v_t), Coulomb
//                   |F_t| <= mu max(F_n, 0) (sliding: xi = -F_t / k_t); linear k_t, or Mindlin
//                   k_t = 8 G* sqrt(R* d), G* = E / (4 (2 - nu) (1 + nu)); energy k_t |xi|^2 / 2
//   rolling (sds):  zeta += dt v_roll, v_roll = R* (w_i - w_j) x n (tangent part), F_r = -k_r
//                   zeta - gamma_r v_roll, |F_r| <= mu_r max(F_n, 0) (then zeta = -(F_r + gamma_r
//                   v_roll) / k_r); torque R* n x F_r on i, the opposite on j; energy k_r |zeta|^2 / 2
struct Law {
  enum class Normal { Linear, Hertz };
  enum class Damping { None, Constant, Restitution };
  enum class Tangential { None, Linear, Mindlin };
  Normal normal = Normal::Linear;
  real stiffness = 0;                          // k [N/m] (linear)
  real youngs_modulus = 0, poisson_ratio = 0;  // E [Pa], nu (hertz, mindlin; one material)
  Damping damping = Damping::None;
  real damping_coefficient = 0;  // gamma [kg/s] (constant)
  real restitution = 1;          // e (restitution)
  Tangential tangential = Tangential::None;
  real tangential_stiffness = 0;  // k_t [N/m] (linear)
  real friction = 0;              // mu
  bool rolling = false;
  real rolling_stiffness = 0, rolling_damping = 0, rolling_friction = 0;  // k_r [N/m], gamma_r [kg/s], mu_r

  bool has_springs() const { return tangential != Tangential::None || rolling; }
  real effective_modulus() const { return youngs_modulus / (2 * (1 - poisson_ratio * poisson_ratio)); }
  real effective_shear_modulus() const { return youngs_modulus / (4 * (2 - poisson_ratio) * (1 + poisson_ratio)); }
  // alpha(e), set by law_from_contact_section (restitution_alpha_linear / _hertz below), and
  // how well it is known (relative): 0 for the linear spring's closed form; for Hertz, the
  // root of a numerically integrated collision, 1e-6: this integration (implicit midpoint,
  // h = 2e-5, converged to ~1e-8 in e) and granwave's (RK4, h = 5e-5, linear exit
  // interpolation) give alphas 4-5e-7 apart for e = 0.5 .. 0.8. A caller adds it to the
  // relative tolerance of everything the dashpot enters (it is at most the contact force).
  real alpha = 0, alpha_precision = 0;
};

// alpha(e) for the linear spring: the damped oscillator's, alpha = 2 zeta with
// zeta = -ln e / sqrt(pi^2 + ln^2 e) (exact).
inline real restitution_alpha_linear(real e) {
  const real l = std::log(e);
  return -2 * l / std::sqrt(std::numbers::pi_v<real> * std::numbers::pi_v<real> + l * l);
}

// The restitution of the dimensionless Hertz collision with eta = alpha sqrt(m* dF/ddelta):
// u'' = -u^1.5 - alpha sqrt(3/2) u^0.25 u', u(0) = 0, u'(0) = 1 (delta in units of
// (m* v^2 / K)^(2/5) for F = K delta^1.5; the impact speed drops out), e = -u'(exit).
// Integrated here in long double by the implicit midpoint rule (a fixed-point iteration per
// step), 5e4 steps per unit time; the exit is where u crosses zero, found by a quadratic
// through the last step.
inline real hertz_restitution(real alpha) {
  const real c = alpha * std::sqrt(real(1.5)), h = real(2e-5);
  auto acc = [c](real u, real w) {
    const real p = u > 0 ? u : 0;
    return -p * std::sqrt(p) - c * std::sqrt(std::sqrt(p)) * w;
  };
  real u = 0, w = 1;
  for (long step = 0; step < 100'000'000; ++step) {
    // implicit midpoint: w_mid from a fixed-point iteration (the dashpot is linear in w)
    real wn = w, un = u;
    for (int it = 0; it < 4; ++it) {
      const real wm = (w + wn) / 2, um = u + h / 2 * wm;
      wn = w + h * acc(um, wm);
      un = u + h * (w + wn) / 2;
    }
    if (step > 0 && un <= 0) {
      // u(s) ~ u + w s + a s^2 / 2 over the step: its root, and w there
      const real a = (wn - w) / h;
      const real s = a != 0 ? (-w - std::sqrt(std::max(w * w - 2 * a * u, real(0)))) / a : -u / w;
      const real frac = std::clamp(s / h, real(0), real(1));
      return -(w + a * frac * h);
    }
    u = un, w = wn;
  }
  return 0;
}

// alpha(e) for the Hertz spring: the root of hertz_restitution(alpha) = e by the secant
// method, from the linear spring's alpha.
inline real restitution_alpha_hertz(real e) {
  real a0 = restitution_alpha_linear(e), a1 = real(1.2) * a0;
  real f0 = hertz_restitution(a0) - e, f1 = hertz_restitution(a1) - e;
  for (int it = 0; it < 40 && f1 != f0 && std::abs(a1 - a0) > real(1e-14) * a1; ++it) {
    const real a2 = a1 - f1 * (a1 - a0) / (f1 - f0);
    a0 = a1, f0 = f1;
    a1 = a2, f1 = hertz_restitution(a1) - e;
  }
  return a1;
}

struct Box {
  V3 lo, hi;
  bool periodic[3] = {true, true, false};
};

struct State {
  std::vector<V3> position, velocity, angular_velocity;  // angular velocity: zeros where not rotating
  std::vector<real> radius, mass;
  std::vector<bool> frozen;
  std::vector<int> layer;
  Box box;
  std::size_t size() const { return position.size(); }
};

// The spring histories of the pairs: key (i, j), i < j, the history of i against j. That of j
// against i is its opposite for the tangential spring (the slip is antisymmetric) and the same
// for the rolling spring (v_roll = R* (w_i - w_j) x n_ij is symmetric in i and j).
using PairKey = std::pair<std::uint32_t, std::uint32_t>;
using Histories = std::map<PairKey, V3>;

struct Result {
  std::vector<V3> force, torque;
  int layers = 0;
  std::vector<real> layer_stress;   // [layers][9], row-major, [Pa]
  std::vector<real> layer_elastic;  // [layers + 2], layers -1 .. layers [J]
  real elastic_energy = 0;
  std::size_t contacts = 0, sticking = 0, sliding = 0, rolling_sliding = 0;
  Histories tangential, rolling;  // after the pass, touching pairs only
  // Error scales: per particle, the sums over its contacts of |pair force| and of arm |pair
  // force| (+ R* |F_r|); per layer, (1/V) sum of arm |pair force| over what enters its stress,
  // and the sum of the pair energies that enter its elastic energy.
  std::vector<real> force_scale, torque_scale, stress_scale, elastic_scale;
  real max_contact_force = 0, max_history = 0, max_rolling_history = 0;
};

// Minimum-image separation x_a - x_b along the periodic axes. The positions must lie inside
// the box along those axes (as the engine keeps them after a list build, which wraps them):
// then |x_a - x_b| < L, and one length at most is to be taken off (exactly, in long double).
inline V3 separation(const State& s, std::size_t a, std::size_t b) {
  V3 d = s.position[a] - s.position[b];
  for (int axis = 0; axis < 3; ++axis) {
    if (!s.box.periodic[axis]) continue;
    const real L = s.box.hi[axis] - s.box.lo[axis];
    real& c = d[axis];
    if (c > L / 2) c -= L;
    else if (c < -L / 2) c += L;
  }
  return d;
}

// Throws unless every position lies inside the box along the periodic axes (see separation).
inline void check_inside(const State& s) {
  for (std::size_t p = 0; p < s.size(); ++p)
    for (int axis = 0; axis < 3; ++axis)
      if (s.box.periodic[axis] && !(s.position[p][axis] >= s.box.lo[axis] && s.position[p][axis] < s.box.hi[axis]))
        throw std::invalid_argument("reference: particle " + std::to_string(p) + " lies outside the periodic box");
}

inline std::size_t layer_slot(int layer, int layers) { return static_cast<std::size_t>(std::clamp(layer + 1, 0, layers + 1)); }

// Keeps a history in the tangent plane of n with its length (the contact rotates), as the
// laws above ask.
inline V3 rotate_into_plane(V3 h, V3 n) {
  const real before = length(h);
  h = h - dot(h, n) * n;
  const real after = length(h);
  if (after > 0) h = (before / after) * h;
  return h;
}

// One pass of the law over every pair. dt: the step by which the histories advance.
// histories: the tangential and rolling histories before the pass (missing pairs: zero).
inline Result evaluate(const State& s, const Law& law, int layers, real layer_volume, real dt,
                       const Histories& tangential_in = {}, const Histories& rolling_in = {}) {
  check_inside(s);
  const std::size_t n = s.size();
  Result out;
  out.layers = layers;
  out.force.assign(n, V3{});
  out.torque.assign(n, V3{});
  out.layer_stress.assign(9 * static_cast<std::size_t>(layers), 0);
  out.layer_elastic.assign(static_cast<std::size_t>(layers) + 2, 0);
  out.force_scale.assign(n, 0);
  out.torque_scale.assign(n, 0);
  out.stress_scale.assign(static_cast<std::size_t>(layers), 0);
  out.elastic_scale.assign(static_cast<std::size_t>(layers) + 2, 0);
  real max_radius = 0;
  for (real r : s.radius) max_radius = std::max(max_radius, r);
  const real widest = 2 * max_radius;
  auto history_of = [](const Histories& h, PairKey key) {
    const auto it = h.find(key);
    return it == h.end() ? V3{} : it->second;
  };
  auto recorded = [&](std::size_t p) { return !s.frozen[p] && s.layer[p] >= 0 && s.layer[p] < layers; };
  // A quick look in double first (still every pair): a pair whose centres are apart by more
  // than 1.001 x the widest contact along an axis cannot touch, whatever the rounding.
  std::vector<double> cx(n), cy(n), cz(n);
  for (std::size_t p = 0; p < n; ++p)
    cx[p] = static_cast<double>(s.position[p].x), cy[p] = static_cast<double>(s.position[p].y),
    cz[p] = static_cast<double>(s.position[p].z);
  double box_length[3];
  for (int a = 0; a < 3; ++a) box_length[a] = s.box.periodic[a] ? static_cast<double>(s.box.hi[a] - s.box.lo[a]) : 0.0;
  const double apart = 1.001 * static_cast<double>(widest);
  auto far_apart = [&](double d, double L) {
    d = std::abs(d);
    return std::min(d, L > 0 ? std::abs(L - d) : d) > apart;
  };

  for (std::size_t i = 0; i < n; ++i) {
    for (std::size_t j = i + 1; j < n; ++j) {
      if (far_apart(cz[i] - cz[j], box_length[2]) || far_apart(cy[i] - cy[j], box_length[1]) ||
          far_apart(cx[i] - cx[j], box_length[0]))
        continue;
      const V3 d = separation(s, i, j);
      if (std::abs(d.x) >= widest || std::abs(d.y) >= widest || std::abs(d.z) >= widest) continue;  // cannot touch
      const real ri = s.radius[i], rj = s.radius[j];
      const real r = length(d);
      const real overlap = ri + rj - r;
      if (!(overlap > 0)) continue;  // not touching: no force, histories reset (left out of the result)
      const PairKey key{static_cast<std::uint32_t>(i), static_cast<std::uint32_t>(j)};
      ++out.contacts;
      const V3 nrm = (1 / r) * d;  // from j to i
      const real r_eff = ri * rj / (ri + rj);
      const real m_eff = s.mass[i] * s.mass[j] / (s.mass[i] + s.mass[j]);

      real fn = 0, slope = 0, energy = 0;  // elastic normal force, dF/d(overlap), energy
      if (law.normal == Law::Normal::Linear) {
        fn = law.stiffness * overlap;
        slope = law.stiffness;
        energy = law.stiffness * overlap * overlap / 2;
      } else {
        const real es = law.effective_modulus();
        fn = real(4) / 3 * es * std::sqrt(r_eff) * std::pow(overlap, real(1.5));
        slope = 2 * es * std::sqrt(r_eff * overlap);
        energy = real(8) / 15 * es * std::sqrt(r_eff) * std::pow(overlap, real(2.5));
      }
      const V3 vrel = s.velocity[i] - s.velocity[j];
      real eta = 0;
      if (law.damping == Law::Damping::Constant) eta = law.damping_coefficient;
      if (law.damping == Law::Damping::Restitution) eta = law.alpha * std::sqrt(m_eff * slope);
      const real normal_total = fn - eta * dot(vrel, nrm);
      V3 f = normal_total * nrm;  // on i

      const real arm_i = ri - overlap / 2, arm_j = rj - overlap / 2;
      V3 ti{}, tj{};
      real rolling_torque_size = 0;
      if (law.tangential != Law::Tangential::None) {
        const V3 vc = vrel - cross(arm_i * s.angular_velocity[i] + arm_j * s.angular_velocity[j], nrm);
        const V3 vt = vc - dot(vc, nrm) * nrm;
        V3 xi = rotate_into_plane(history_of(tangential_in, key), nrm) + dt * vt;
        const real kt = law.tangential == Law::Tangential::Linear
                            ? law.tangential_stiffness
                            : 8 * law.effective_shear_modulus() * std::sqrt(r_eff * overlap);
        V3 ft = -kt * xi;
        const real limit = law.friction * std::max(normal_total, real(0));
        const real size = length(ft);
        if (size > limit) {
          ft = size > 0 ? (limit / size) * ft : V3{};
          xi = (-1 / kt) * ft;
          ++out.sliding;
        } else {
          ++out.sticking;
        }
        f = f + ft;
        ti = ti - arm_i * cross(nrm, ft);
        tj = tj - arm_j * cross(nrm, ft);
        energy += kt * dot(xi, xi) / 2;
        out.tangential[key] = xi;
        out.max_history = std::max(out.max_history, length(xi));
      }
      if (law.rolling) {
        V3 vroll = r_eff * cross(s.angular_velocity[i] - s.angular_velocity[j], nrm);
        vroll = vroll - dot(vroll, nrm) * nrm;
        V3 zeta = rotate_into_plane(history_of(rolling_in, key), nrm) + dt * vroll;
        V3 fr = -law.rolling_stiffness * zeta - law.rolling_damping * vroll;
        const real limit = law.rolling_friction * std::max(normal_total, real(0));
        const real size = length(fr);
        if (size > limit) {
          fr = size > 0 ? (limit / size) * fr : V3{};
          zeta = (-1 / law.rolling_stiffness) * (fr + law.rolling_damping * vroll);
          ++out.rolling_sliding;
        }
        const V3 tr = r_eff * cross(nrm, fr);
        ti = ti + tr;
        tj = tj - tr;
        rolling_torque_size = r_eff * length(fr);
        energy += law.rolling_stiffness * dot(zeta, zeta) / 2;
        out.rolling[key] = zeta;
        out.max_rolling_history = std::max(out.max_rolling_history, length(zeta));
      }

      out.force[i] = out.force[i] + f;
      out.force[j] = out.force[j] - f;
      out.torque[i] = out.torque[i] + ti;
      out.torque[j] = out.torque[j] + tj;
      const real fsize = length(f);
      out.max_contact_force = std::max(out.max_contact_force, fsize);
      out.force_scale[i] += fsize;
      out.force_scale[j] += fsize;
      out.torque_scale[i] += arm_i * fsize + rolling_torque_size;
      out.torque_scale[j] += arm_j * fsize + rolling_torque_size;
      // stress: on i, arm_i f (x) n; on j the force is -f and its normal -n: arm_j f (x) n
      for (const auto& [p, arm] : {std::pair{i, arm_i}, std::pair{j, arm_j}}) {
        const std::size_t l = layer_slot(s.layer[p], layers);
        out.layer_elastic[l] += energy / 2;
        out.elastic_scale[l] += energy / 2;
        if (!recorded(p)) continue;
        real* sigma = out.layer_stress.data() + 9 * static_cast<std::size_t>(s.layer[p]);
        for (int a = 0; a < 3; ++a)
          for (int b = 0; b < 3; ++b) sigma[3 * a + b] += arm * f[a] * nrm[b];
        out.stress_scale[static_cast<std::size_t>(s.layer[p])] += arm * fsize;
      }
    }
  }
  for (real& c : out.layer_stress) c /= layer_volume;
  for (real& c : out.stress_scale) c /= layer_volume;
  for (real e : out.layer_elastic) out.elastic_energy += e;
  return out;
}

// The layer motions of a state, in the layout of granwave's ForceSample::layer_motion:
// [layers][3] velocity sums and [layers] counts of the mobile particles of the recorded layers,
// then [layers + 2] kinetic energies (translation + rotation, I = 2/5 m r^2) of the mobile
// particles per layer -1 .. layers (clamped). rotating: whether the spins count.
inline std::vector<real> motion(const State& s, int layers, bool rotating) {
  const std::size_t L = static_cast<std::size_t>(layers);
  std::vector<real> out(3 * L + L + L + 2, 0);
  for (std::size_t p = 0; p < s.size(); ++p) {
    if (s.frozen[p]) continue;
    const real inertia = real(2) / 5 * s.mass[p] * s.radius[p] * s.radius[p];
    real kinetic = s.mass[p] * dot(s.velocity[p], s.velocity[p]) / 2;
    if (rotating) kinetic += inertia * dot(s.angular_velocity[p], s.angular_velocity[p]) / 2;
    out[4 * L + layer_slot(s.layer[p], layers)] += kinetic;
    if (s.layer[p] < 0 || s.layer[p] >= layers) continue;
    const std::size_t l = static_cast<std::size_t>(s.layer[p]);
    for (int c = 0; c < 3; ++c) out[3 * l + static_cast<std::size_t>(c)] += s.velocity[p][c];
    out[3 * L + l] += 1;
  }
  return out;
}

// Every pair i < j closer than the sum of the radii (minimum image), by brute force.
inline std::vector<PairKey> touching_pairs(const State& s) {
  check_inside(s);
  std::vector<PairKey> pairs;
  for (std::size_t i = 0; i < s.size(); ++i)
    for (std::size_t j = i + 1; j < s.size(); ++j) {
      const V3 d = separation(s, i, j);
      const real reach = s.radius[i] + s.radius[j];
      if (std::abs(d.x) >= reach || std::abs(d.y) >= reach || std::abs(d.z) >= reach) continue;
      if (dot(d, d) < reach * reach) pairs.emplace_back(static_cast<std::uint32_t>(i), static_cast<std::uint32_t>(j));
    }
  return pairs;
}

// The law of a [contact] section of a case file, read from its text here (a line reader for
// `key = value`, not the engine's parser), with granwave's defaults for what it leaves out
// (stiffness 1e5 N/m, poisson_ratio 0.25, everything else off; tangential on when
// tangential_stiffness > 0 unless `tangential` says otherwise; a constant damping > 0 wins over
// a restitution < 1).
inline Law law_from_contact_section(const std::string& toml) {
  std::map<std::string, std::string> kv;
  bool in_contact = false;
  std::size_t start = 0;
  while (start <= toml.size()) {
    std::size_t end = toml.find('\n', start);
    if (end == std::string::npos) end = toml.size();
    std::string line = toml.substr(start, end - start);
    start = end + 1;
    if (const auto hash = line.find('#'); hash != std::string::npos) line.resize(hash);
    auto trim = [](std::string t) {
      const auto a = t.find_first_not_of(" \t\r"), b = t.find_last_not_of(" \t\r");
      return a == std::string::npos ? std::string{} : t.substr(a, b - a + 1);
    };
    line = trim(line);
    if (line.empty()) continue;
    if (line.front() == '[') {
      in_contact = line == "[contact]";
      continue;
    }
    const auto eq = line.find('=');
    if (!in_contact || eq == std::string::npos) continue;
    std::string value = trim(line.substr(eq + 1));
    if (value.size() >= 2 && value.front() == '"') value = value.substr(1, value.size() - 2);
    kv[trim(line.substr(0, eq))] = value;
  }
  auto number = [&](const char* key, real fallback) { return kv.count(key) ? std::stold(kv[key]) : fallback; };
  Law law;
  const std::string model = kv.count("model") ? kv["model"] : "linear";
  if (model == "linear") law.normal = Law::Normal::Linear;
  else if (model == "hertz") law.normal = Law::Normal::Hertz;
  else throw std::invalid_argument("reference: unknown contact.model " + model);
  law.stiffness = number("stiffness", 1e5L);
  law.youngs_modulus = number("youngs_modulus", 0);
  law.poisson_ratio = number("poisson_ratio", 0.25L);
  law.damping_coefficient = number("damping", 0);
  law.restitution = number("restitution", 1);
  if (law.damping_coefficient > 0) {
    law.damping = Law::Damping::Constant;
  } else if (law.restitution < 1) {
    law.damping = Law::Damping::Restitution;
    law.alpha = law.normal == Law::Normal::Linear ? restitution_alpha_linear(law.restitution)
                                                  : restitution_alpha_hertz(law.restitution);
    law.alpha_precision = law.normal == Law::Normal::Linear ? 0 : real(1e-6);
  }
  law.tangential_stiffness = number("tangential_stiffness", 0);
  law.friction = number("friction", 0);
  const std::string tangential = kv.count("tangential") ? kv["tangential"] : (law.tangential_stiffness > 0 ? "linear" : "none");
  if (tangential == "none") law.tangential = Law::Tangential::None;
  else if (tangential == "linear") law.tangential = Law::Tangential::Linear;
  else if (tangential == "mindlin") law.tangential = Law::Tangential::Mindlin;
  else throw std::invalid_argument("reference: unknown contact.tangential " + tangential);
  law.rolling_stiffness = number("rolling_stiffness", 0);
  law.rolling_damping = number("rolling_damping", 0);
  law.rolling_friction = number("rolling_friction", 0);
  law.rolling = law.rolling_stiffness > 0;
  return law;
}

}  // namespace granwave::reference
