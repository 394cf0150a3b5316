#include "granwave/analysis/lattice_dynamics.hpp"

#include <algorithm>
#include <cmath>
#include <complex>
#include <numbers>

#include <Eigen/Dense>
#include <fmt/format.h>

#include "granwave/core/error.hpp"
#include "granwave/core/lattice.hpp"
#include "granwave/core/sphere.hpp"

namespace granwave::analysis {

namespace {

using Matrix6 = Eigen::Matrix<std::complex<double>, 6, 6>;
using Real3 = Eigen::Matrix3d;

Real3 cross_matrix(const Eigen::Vector3d& n) {
  Real3 m;
  m << 0.0, -n.z(), n.y(), n.z(), 0.0, -n.x(), -n.y(), n.x(), 0.0;
  return m;
}

}  // namespace

LayeredLattice square_layer_fcc(double radius, double overlap, double density, double normal_stiffness,
                                double tangential_stiffness, double rolling_stiffness) {
  LayeredLattice lattice;
  lattice.mass = sphere_mass(radius, density);
  lattice.inertia = sphere_inertia(lattice.mass, radius);
  lattice.layer_spacing = lattice_layer_spacing(radius, overlap);
  const double arm = radius - 0.5 * overlap;
  auto contact = [&](double x, double y, double z, int s) {
    const double norm = std::sqrt(x * x + y * y + z * z);
    lattice.contacts.push_back({{x / norm, y / norm, z / norm}, s, arm, arm, reduced(radius, radius), normal_stiffness,
                                tangential_stiffness, rolling_stiffness});
  };
  // in the layer: along +-x and +-y; above and below: over the centres of the squares
  for (int sign : {1, -1}) {
    contact(sign, 0.0, 0.0, 0);
    contact(0.0, sign, 0.0, 0);
  }
  for (int s : {1, -1})
    for (int sx : {1, -1})
      for (int sy : {1, -1}) contact(0.5 * sx, 0.5 * sy, std::numbers::sqrt2 / 2.0 * s, s);
  return lattice;
}

std::string_view branch_kind_name(BranchKind kind) {
  switch (kind) {
    case BranchKind::p: return "P";
    case BranchKind::s: return "S";
    case BranchKind::rotation: return "rotation";
    case BranchKind::torsion: return "torsion";
  }
  return "?";
}

BranchesAt lattice_branches(const LayeredLattice& lattice, double q) {
  if (!(lattice.mass > 0.0) || !(lattice.inertia > 0.0))
    throw Error(fmt::format("lattice dynamics: mass {} kg and inertia {} kg m^2 must be > 0", lattice.mass, lattice.inertia));
  Matrix6 d = Matrix6::Zero();
  for (const ChainContact& c : lattice.contacts) {
    const Eigen::Vector3d n(c.normal[0], c.normal[1], c.normal[2]);
    const Real3 nn = n * n.transpose();
    const Real3 tangent = Real3::Identity() - nn;
    const Real3 k = c.normal_stiffness * nn + c.tangential_stiffness * tangent;
    const Real3 nx = cross_matrix(n);
    Eigen::Matrix<double, 3, 6> ga, gb;
    ga << -Real3::Identity(), c.arm * nx;
    gb << Real3::Identity(), c.partner_arm * nx;
    const std::complex<double> phase = std::exp(std::complex<double>(0.0, q * c.layer_offset * lattice.layer_spacing));
    const Eigen::Matrix<double, 6, 6> self = ga.transpose() * k * ga, other = ga.transpose() * k * gb;
    d += self.cast<std::complex<double>>() + phase * other.cast<std::complex<double>>();
    const double kr = c.rolling_stiffness * c.effective_radius * c.effective_radius;
    d.bottomRightCorner<3, 3>() += (kr * (1.0 - phase)) * tangent.cast<std::complex<double>>();
  }
  // M^(-1/2) D M^(-1/2), Hermitian for a centro-symmetric contact set
  Eigen::Matrix<double, 6, 1> scale;
  const double sm = 1.0 / std::sqrt(lattice.mass), si = 1.0 / std::sqrt(lattice.inertia);
  scale << sm, sm, sm, si, si, si;
  const Matrix6 a = scale.asDiagonal() * d * scale.asDiagonal();
  const double size = a.cwiseAbs().maxCoeff();
  const double asymmetry = (a - a.adjoint()).cwiseAbs().maxCoeff();
  if (asymmetry > 1e-9 * size) {
    throw Error(fmt::format("lattice dynamics: the dynamical matrix is not Hermitian (asymmetry {:.3g} of {:.3g}): every "
                            "contact needs its partner through the centre (normal -n, layer offset -s)",
                            asymmetry, size));
  }
  Eigen::SelfAdjointEigenSolver<Matrix6> solver(0.5 * (a + a.adjoint()));
  BranchesAt out;
  for (int b = 0; b < 6; ++b) {
    const double w2 = solver.eigenvalues()(b);
    out.frequency[static_cast<std::size_t>(b)] = std::copysign(std::sqrt(std::abs(w2)), w2) / (2.0 * std::numbers::pi);
    const auto v = solver.eigenvectors().col(b);
    std::array<double, 6>& share = out.energy_share[static_cast<std::size_t>(b)];
    for (int i = 0; i < 6; ++i) share[static_cast<std::size_t>(i)] = std::norm(v(i));
    const std::array<double, 4> group{share[2], share[0] + share[1], share[3] + share[4], share[5]};
    out.kind[static_cast<std::size_t>(b)] =
        static_cast<BranchKind>(std::max_element(group.begin(), group.end()) - group.begin());
  }
  return out;
}

double rotational_gap_frequency(const LayeredLattice& lattice) {
  const BranchesAt at = lattice_branches(lattice, 0.0);
  double gap = INFINITY;
  for (std::size_t b = 0; b < 6; ++b)
    if (at.kind[b] == BranchKind::rotation || at.kind[b] == BranchKind::torsion) gap = std::min(gap, at.frequency[b]);
  return gap;
}

}  // namespace granwave::analysis
