#include "granwave/analysis/stiffness_tensor.hpp"

#include <Eigen/Eigenvalues>
#include <algorithm>
#include <cmath>
#include <fmt/format.h>
#include <limits>

#include "granwave/core/error.hpp"

namespace granwave::analysis {

StiffnessTensor stiffness_tensor(const ContactNetwork& network) {
  if (network.branch.size() != network.weight.size()) {
    throw Error(fmt::format("stiffness_tensor: {} branch vectors but {} weights; the contact network is inconsistent",
                            network.branch.size(), network.weight.size()));
  }
  if (!(network.volume > 0.0)) throw Error(fmt::format("stiffness_tensor: volume = {} m^3 must be > 0", network.volume));
  if (!(network.mass > 0.0)) throw Error(fmt::format("stiffness_tensor: mobile mass = {} kg must be > 0", network.mass));
  StiffnessTensor t;
  t.volume = network.volume;
  t.mass = network.mass;
  t.density = network.mass / network.volume;
  t.contacts = network.branch.size();
  const bool per_contact = !network.normal_stiffness.empty();
  if (per_contact && (network.normal_stiffness.size() != network.branch.size() ||
                      network.tangential_stiffness.size() != network.branch.size())) {
    throw Error(fmt::format("stiffness_tensor: {} branch vectors but {} normal and {} tangential stiffnesses; the contact "
                            "network is inconsistent", network.branch.size(), network.normal_stiffness.size(),
                            network.tangential_stiffness.size()));
  }
  if (per_contact) {
    // C_abgf += (w / V) [k_n l^2 nnnn + k_t l^2 (T_abgf - nnnn)], T the minor-symmetrised
    // (d_ag n_b n_f + d_af n_b n_g + d_bg n_a n_f + d_bf n_a n_g) / 4: the affine energy of the
    // tangential spring, k_t |(eps l n)_t|^2 / 2, as a quadratic form in the symmetric strain.
    for (std::size_t k = 0; k < network.branch.size(); ++k) {
      const Vec3& b = network.branch[k];
      const double l = norm(b);
      if (!(l > 0.0)) continue;
      const double w = network.weight[k] / network.volume;
      const double kn = network.normal_stiffness[k], kt = network.tangential_stiffness[k];
      auto delta = [](int i, int j) { return i == j ? 1.0 : 0.0; };
      for (int a = 0; a < 3; ++a)
        for (int bb = 0; bb < 3; ++bb)
          for (int g = 0; g < 3; ++g)
            for (int f = 0; f < 3; ++f) {
              const double nnnn = b[a] * b[bb] * b[g] * b[f] / (l * l);
              const double sym = 0.25 * (delta(a, g) * b[bb] * b[f] + delta(a, f) * b[bb] * b[g] + delta(bb, g) * b[a] * b[f] +
                                         delta(bb, f) * b[a] * b[g]);
              t.c[index4(a, bb, g, f)] += w * (kn * nnnn + kt * (sym - nnnn));
            }
    }
    return t;
  }
  // Per contact the dyad P_ab = b_a b_b / l (symmetric by construction), then
  // C_abgf += w k / V * P_ab P_gf = w k l^2 n_a n_b n_g n_f / V.
  const double scale = network.stiffness / network.volume;
  for (std::size_t k = 0; k < network.branch.size(); ++k) {
    const Vec3& b = network.branch[k];
    const double l = norm(b);
    if (!(l > 0.0)) continue;
    double p[3][3];
    for (int a = 0; a < 3; ++a)
      for (int g = a; g < 3; ++g) p[a][g] = p[g][a] = b[a] * b[g] / l;
    const double w = scale * network.weight[k];
    for (int a = 0; a < 3; ++a)
      for (int bb = 0; bb < 3; ++bb)
        for (int g = 0; g < 3; ++g)
          for (int f = 0; f < 3; ++f) t.c[index4(a, bb, g, f)] += w * (p[a][bb] * p[g][f]);
  }
  return t;
}

VoigtMatrix voigt_matrix(const Tensor4& c) {
  VoigtMatrix m{};
  for (int i = 0; i < 6; ++i)
    for (int j = 0; j < 6; ++j)
      m[6 * i + j] = c[index4(kVoigtPairs[i][0], kVoigtPairs[i][1], kVoigtPairs[j][0], kVoigtPairs[j][1])];
  return m;
}

namespace {
double max_abs(const Tensor4& c) {
  double m = 0.0;
  for (double v : c) m = std::max(m, std::abs(v));
  return m;
}
}  // namespace

double major_asymmetry(const Tensor4& c) {
  const double scale = max_abs(c);
  if (scale == 0.0) return 0.0;
  double worst = 0.0;
  for (int a = 0; a < 3; ++a)
    for (int b = 0; b < 3; ++b)
      for (int g = 0; g < 3; ++g)
        for (int f = 0; f < 3; ++f) worst = std::max(worst, std::abs(c[index4(a, b, g, f)] - c[index4(g, f, a, b)]));
  return worst / scale;
}

double minor_asymmetry(const Tensor4& c) {
  const double scale = max_abs(c);
  if (scale == 0.0) return 0.0;
  double worst = 0.0;
  for (int a = 0; a < 3; ++a)
    for (int b = 0; b < 3; ++b)
      for (int g = 0; g < 3; ++g)
        for (int f = 0; f < 3; ++f) {
          const double v = c[index4(a, b, g, f)];
          worst = std::max({worst, std::abs(v - c[index4(b, a, g, f)]), std::abs(v - c[index4(a, b, f, g)])});
        }
  return worst / scale;
}

namespace {
std::array<double, 3> unit(std::array<double, 3> d) {
  const double n = std::sqrt(d[0] * d[0] + d[1] * d[1] + d[2] * d[2]);
  if (!(n > 0.0) || !std::isfinite(n)) throw Error("christoffel: the propagation direction must be a finite non-zero vector");
  return {d[0] / n, d[1] / n, d[2] / n};
}
}  // namespace

std::array<double, 9> christoffel_matrix(const Tensor4& c, std::array<double, 3> direction) {
  const auto d = unit(direction);
  std::array<double, 9> g{};
  for (int i = 0; i < 3; ++i)
    for (int k = 0; k < 3; ++k) {
      double s = 0.0;
      for (int j = 0; j < 3; ++j)
        for (int l = 0; l < 3; ++l) s += c[index4(i, j, k, l)] * d[j] * d[l];
      g[3 * i + k] = s;
    }
  return g;
}

WaveSpeeds christoffel_speeds(const StiffnessTensor& tensor, std::array<double, 3> direction) {
  if (!(tensor.density > 0.0)) throw Error(fmt::format("christoffel: density = {} kg/m^3 must be > 0", tensor.density));
  WaveSpeeds w;
  w.direction = unit(direction);
  const auto g = christoffel_matrix(tensor.c, w.direction);
  Eigen::Matrix3d m;
  for (int i = 0; i < 3; ++i)
    for (int k = 0; k < 3; ++k) m(i, k) = 0.5 * (g[3 * i + k] + g[3 * k + i]);
  Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d> solver(m);
  const Eigen::Vector3d ev = solver.eigenvalues();  // ascending
  auto speed = [&](double lambda) {
    return lambda >= 0.0 ? std::sqrt(lambda / tensor.density) : std::numeric_limits<double>::quiet_NaN();
  };
  w.eigenvalues = {ev(2), ev(1), ev(0)};
  w.p = speed(ev(2));
  w.s_fast = speed(ev(1));
  w.s_slow = speed(ev(0));
  const Eigen::Vector3d pol = solver.eigenvectors().col(2);
  w.p_polarisation = {pol(0), pol(1), pol(2)};
  return w;
}

std::array<WaveSpeeds, 3> christoffel_speeds_xyz(const StiffnessTensor& tensor) {
  return {christoffel_speeds(tensor, {1, 0, 0}), christoffel_speeds(tensor, {0, 1, 0}), christoffel_speeds(tensor, {0, 0, 1})};
}

double p_wave_speed_z(const StiffnessTensor& tensor) {
  if (!(tensor.density > 0.0)) throw Error(fmt::format("p_wave_speed_z: density = {} kg/m^3 must be > 0", tensor.density));
  return std::sqrt(tensor(2, 2, 2, 2) / tensor.density);
}

}  // namespace granwave::analysis
