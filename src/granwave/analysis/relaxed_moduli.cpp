#include "granwave/analysis/relaxed_moduli.hpp"

// Eigen's AVX-512 packet code trips GCC 12's false -Wmaybe-uninitialized on its own intrinsic
// headers (GCC bug 105593, fixed in 13), as the hand-vectorised kernels do.
#if defined(__GNUC__) && !defined(__clang__)
#pragma GCC diagnostic ignored "-Wmaybe-uninitialized"
#endif

#include <Eigen/Dense>
#include <Eigen/Sparse>
#include <Eigen/SparseCholesky>
#include <algorithm>
#include <array>
#include <cmath>
#include <fmt/format.h>
#include <limits>
#include <vector>

#include "granwave/core/error.hpp"

namespace granwave::analysis {

namespace {

using Mat3 = Eigen::Matrix3d;
using V3 = Eigen::Vector3d;

// One contact's stiffness in (d, s): K = [[k_n N + (k_t - F/r) P, k_t X], [k_t X^T, k_t P]] with
// N = n n, P = I - N and X = [n]_x, the cross-product matrix (X v = n x v): the tangential
// displacement is g = P d - s x n = P d + X s, and X^T X = P.
struct ContactStiffness {
  Mat3 dd, ds, ss;
};

ContactStiffness contact_stiffness(const V3& n, double r, double kn, double kt, double force) {
  const Mat3 N = n * n.transpose(), P = Mat3::Identity() - N;
  Mat3 X;
  X << 0.0, -n.z(), n.y(), n.z(), 0.0, -n.x(), -n.y(), n.x(), 0.0;
  return {kn * N + (kt - force / r) * P, kt * X, kt * (X.transpose() * X)};
}

// The six independent strain components, as (a, b) with the unit symmetric strain (e_a e_b + e_b e_a)/2.
constexpr std::array<std::array<int, 2>, 6> kStrains{{{0, 0}, {1, 1}, {2, 2}, {1, 2}, {0, 2}, {0, 1}}};

Mat3 unit_strain(int a, int b) {
  Mat3 e = Mat3::Zero();
  e(a, b) += 0.5;
  e(b, a) += 0.5;
  return e;
}

}  // namespace

RelaxedModuli relaxed_moduli(const ContactNetwork& net, std::size_t max_dofs) {
  RelaxedModuli out;
  const std::size_t nc = net.branch.size();
  if (net.first.empty() && nc > 0) {
    out.why_not = "the contact network has no connectivity (a results file of an earlier release)";
    return out;
  }
  if (net.first.size() != nc || net.second.size() != nc || net.force.size() != nc || net.arm_first.size() != nc ||
      net.arm_second.size() != nc || net.weight.size() != nc ||
      (!net.normal_stiffness.empty() && (net.normal_stiffness.size() != nc || net.tangential_stiffness.size() != nc))) {
    throw Error(fmt::format("relaxed moduli: the contact network's arrays differ in length ({} contacts); the file is "
                            "inconsistent", nc));
  }
  if (!(net.volume > 0.0)) throw Error("relaxed moduli: the contact network has no volume");
  const std::size_t np = net.frozen.size();
  auto kn_of = [&](std::size_t c) { return net.normal_stiffness.empty() ? net.stiffness : net.normal_stiffness[c]; };
  auto kt_of = [&](std::size_t c) { return net.tangential_stiffness.empty() ? 0.0 : net.tangential_stiffness[c]; };

  // degrees of freedom: 3 (or 6 with tangential springs) per mobile particle with a contact
  bool rotations = false;
  std::vector<long> slot(np, -1);
  for (std::size_t c = 0; c < nc; ++c) {
    if (net.first[c] >= np || net.second[c] >= np) {
      throw Error(fmt::format("relaxed moduli: contact {} joins particle {} and {} of {}; the file is inconsistent", c,
                              net.first[c], net.second[c], np));
    }
    rotations = rotations || kt_of(c) > 0.0;
    for (const std::uint32_t p : {net.first[c], net.second[c]})
      if (!net.frozen[p]) slot[p] = 0;
  }
  const int per = rotations ? 6 : 3;
  long dofs = 0;
  for (std::size_t p = 0; p < np; ++p) {
    if (net.frozen[p]) continue;
    if (slot[p] < 0) {
      ++out.rattlers;
      continue;
    }
    slot[p] = dofs;
    dofs += per;
    ++out.particles;
  }
  out.dofs = static_cast<std::size_t>(dofs);
  if (out.dofs > max_dofs) {
    out.why_not = fmt::format("{} degrees of freedom, more than the direct solver's limit of {} (its memory grows faster "
                              "than the packing); analyse a smaller packing of the same material for the relaxed moduli",
                              out.dofs, max_dofs);
    return out;
  }

  // affine moduli with the stress term; H; the force fields Xi (physical) and Xi_w (weighted)
  std::vector<Eigen::Triplet<double>> triplets;
  triplets.reserve(nc * (rotations ? 144 : 36));
  Eigen::MatrixXd xi = Eigen::MatrixXd::Zero(dofs, 6), xi_w = Eigen::MatrixXd::Zero(dofs, 6);
  for (std::size_t c = 0; c < nc; ++c) {
    const V3 l(net.branch[c].x, net.branch[c].y, net.branch[c].z);
    const double r = l.norm();
    const V3 n = l / r;
    const double kn = kn_of(c), kt = kt_of(c), f = net.force[c], w = net.weight[c];
    for (int a = 0; a < 3; ++a)
      for (int b = 0; b < 3; ++b)
        for (int g = 0; g < 3; ++g)
          for (int h = 0; h < 3; ++h) {
            const double nnnn = n[a] * n[b] * n[g] * n[h];
            const double t = 0.25 * ((a == g) * n[b] * n[h] + (a == h) * n[b] * n[g] + (b == g) * n[a] * n[h] +
                                     (b == h) * n[a] * n[g]);
            const double scale = w * r * r / net.volume;
            out.affine[index4(a, b, g, h)] += scale * (kn * nnnn + (kt - f / r) * (t - nnnn));
            out.stress_term[index4(a, b, g, h)] -= scale * (f / r) * (t - nnnn);
          }
    const ContactStiffness k = contact_stiffness(n, r, kn, kt, f);
    // J: d = u_second - u_first, s = arm_first theta_first + arm_second theta_second
    const std::array<long, 2> at = {net.frozen[net.first[c]] ? -1 : slot[net.first[c]],
                                    net.frozen[net.second[c]] ? -1 : slot[net.second[c]]};
    const std::array<double, 2> sign = {-1.0, 1.0}, arm = {net.arm_first[c], net.arm_second[c]};
    for (int i = 0; i < 2; ++i) {
      if (at[i] < 0) continue;
      for (int j = 0; j < 2; ++j) {
        if (at[j] < 0) continue;
        // blocks of J_i^T K J_j
        const Mat3 uu = sign[i] * sign[j] * k.dd;
        for (int x = 0; x < 3; ++x)
          for (int y = 0; y < 3; ++y) triplets.emplace_back(at[i] + x, at[j] + y, uu(x, y));
        if (!rotations) continue;
        const Mat3 ut = sign[i] * arm[j] * k.ds, tu = arm[i] * sign[j] * k.ds.transpose(), tt = arm[i] * arm[j] * k.ss;
        for (int x = 0; x < 3; ++x)
          for (int y = 0; y < 3; ++y) {
            triplets.emplace_back(at[i] + x, at[j] + 3 + y, ut(x, y));
            triplets.emplace_back(at[i] + 3 + x, at[j] + y, tu(x, y));
            triplets.emplace_back(at[i] + 3 + x, at[j] + 3 + y, tt(x, y));
          }
      }
      // Xi of the six unit strains: J_i^T K (E l, 0)
      for (int e = 0; e < 6; ++e) {
        const V3 d = unit_strain(kStrains[e][0], kStrains[e][1]) * l;
        const V3 fu = sign[i] * (k.dd * d);
        xi.block<3, 1>(at[i], e) += fu;
        xi_w.block<3, 1>(at[i], e) += w * fu;
        if (rotations) {
          const V3 ft = arm[i] * (k.ds.transpose() * d);
          xi.block<3, 1>(at[i] + 3, e) += ft;
          xi_w.block<3, 1>(at[i] + 3, e) += w * ft;
        }
      }
    }
  }
  out.relaxed = out.affine;
  if (dofs == 0) {
    out.computed = true;
    return out;
  }
  Eigen::SparseMatrix<double> h(dofs, dofs);
  h.setFromTriplets(triplets.begin(), triplets.end());
  Eigen::SimplicialLDLT<Eigen::SparseMatrix<double>> solver(h);
  if (solver.info() != Eigen::Success) {
    throw Error(fmt::format("relaxed moduli: the Hessian of the packing ({} degrees of freedom) could not be factorised; "
                            "the packing is not at a stable rest (relax it to a tighter tolerance)", dofs));
  }
  const Eigen::MatrixXd x = solver.solve(xi);
  for (int e = 0; e < 6; ++e) {
    const double norm = xi.col(e).norm();
    if (norm > 0.0) out.residual = std::max(out.residual, (h * x.col(e) - xi.col(e)).norm() / norm);
  }
  if (!(out.residual < 1e-6)) {
    throw Error(fmt::format("relaxed moduli: the Hessian of the packing ({} degrees of freedom) is singular or unstable "
                            "(solve residual {:.2g}); the packing has a floppy or unstable mode", dofs, out.residual));
  }
  const Eigen::MatrixXd correction = xi_w.transpose() * x / net.volume;  // [ab][gf], Voigt order
  for (int i = 0; i < 6; ++i)
    for (int j = 0; j < 6; ++j) {
      const double v = correction(i, j);
      const int a = kStrains[i][0], b = kStrains[i][1], g = kStrains[j][0], f = kStrains[j][1];
      for (const auto& [p, q] : {std::array<int, 2>{a, b}, std::array<int, 2>{b, a}})
        for (const auto& [s, t] : {std::array<int, 2>{g, f}, std::array<int, 2>{f, g}})
          out.relaxed[index4(p, q, s, t)] = out.affine[index4(p, q, s, t)] - v;
    }
  out.computed = true;
  return out;
}

}  // namespace granwave::analysis
