#pragma once
// The relaxed (non-affine) elastic moduli of a packing at rest: its linear response to a
// homogeneous strain when the particles are free to find their new equilibrium, beside the
// affine (Born) moduli in which every particle follows the strain.
//
// Energy of a contact c between particles a and b (branch l = x_b - x_a, r = |l|, n = l / r,
// normal force F > 0 at rest, tangent stiffnesses k_n = dF/ddelta and k_t, arms rho_a, rho_b from
// the centres to the contact point), to second order in the displacements u and rotations theta
// of the two particles (d = u_b - u_a, s = rho_a theta_a + rho_b theta_b, P = I - n n):
//   e_c = k_n (n.d)^2 / 2 - (F / r) |P d|^2 / 2 + k_t |P d - s x n|^2 / 2.
// The middle term is the pre-stress (geometric) term: a compressed contact that turns loses
// length along n. The Hessian of the packing is H = sum_c J_c^T K_c J_c over the mobile particles'
// degrees of freedom (the frozen boundary particles are held, as in the wave run; rotations enter
// only where some contact has k_t > 0; particles without a contact, rattlers, are left out).
//
// A homogeneous strain eps moves every particle affinely (d = eps l, s = 0); the frozen ones too.
//   affine:  C_abgf = (1/V) sum_c w_c r^2 [k_n n_a n_b n_g n_f + (k_t - F / r)(T_abgf - n_a n_b n_g n_f)],
//            T_abgf = (d_ag n_b n_f + d_af n_b n_g + d_bg n_a n_f + d_bf n_a n_g) / 4,
//   the force field of a unit strain E^(gf) = (e_g e_f + e_f e_g)/2 on the particles:
//            Xi^(gf) = sum_c J_c^T K_c (E^(gf) l, 0)    (the mixed derivative d^2 U / dq deps_gf),
//   relaxed: C_relaxed,abgf = C_abgf - (1/V) Xi_w^(ab) . H^-1 Xi^(gf).
// w_c: the network's weights (1, or 1/2 for a contact with a frozen particle: the stress of the
// mobile layers counts such a contact from one side), V the network's volume. Xi_w is the force
// field of the weighted network, Xi the physical one: their product is what a finite strain
// gives, d/deps of (1/V) sum_c w_c de_c/deps with the particles relaxed (tested against FIRE).
// The stress term's share of C (the affine formula of stiffness_tensor.hpp leaves it out) is
// reported apart: it is of relative order F / (k_n r) ~ overlap / l.
//
// In the monodisperse lattice every particle sits at a centre of symmetry of its contacts, so Xi
// vanishes and the relaxed moduli are the affine ones. H is solved sparse (Eigen's simplicial
// LDL^T, deterministic); each solve is checked by its residual.
#include <cstddef>
#include <string>

#include "granwave/analysis/stiffness_tensor.hpp"
#include "granwave/probe/contact_network.hpp"

namespace granwave::analysis {

struct RelaxedModuli {
  bool computed = false;
  std::string why_not;       // when not computed
  Tensor4 affine{};          // C with the stress term [Pa]
  Tensor4 stress_term{};     // the stress term's part of it [Pa]
  Tensor4 relaxed{};         // C_relaxed [Pa]
  std::size_t particles = 0; // mobile particles with a contact
  std::size_t rattlers = 0;  // mobile particles without one
  std::size_t dofs = 0;      // degrees of freedom of H
  double residual = 0.0;     // largest |H x - Xi| / |Xi| of the six solves
};

// The direct solver's fill grows faster than the packing: above this many degrees of freedom
// (about 100,000 spheres without tangential springs) the moduli are not computed (why_not says so).
inline constexpr std::size_t kRelaxedModuliMaxDofs = 300'000;

// Needs the network's connectivity (first, second, force, arms, frozen). Without it, or with more
// than max_dofs degrees of freedom, returns computed = false and why_not. Throws granwave::Error
// for inconsistent sizes, or a Hessian that cannot be solved (a packing that is not at a stable
// rest: a floppy or unstable mode).
RelaxedModuli relaxed_moduli(const ContactNetwork& network, std::size_t max_dofs = kRelaxedModuliMaxDofs);

}  // namespace granwave::analysis
