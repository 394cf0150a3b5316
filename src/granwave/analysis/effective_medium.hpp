#pragma once
// The affine effective-medium theory of a random packing (Digby 1981, Walton 1987): every contact
// carries the mean force, the contact normals are isotropic, and the particles follow a
// homogeneous strain. From the pressure p, the volume fraction phi, the coordination Z and the
// mean radius R of the grains (mean grain volume v_g = 4/3 pi <r^3>):
//
//   contacts per volume   n_c = Z phi / (2 v_g),  branch l = 2 R - delta
//   mean contact force    p = n_c F l / 3                         (Love-Weber, isotropic)
//   contact stiffnesses   k_n = dF/ddelta and k_t of the law at the overlap delta(F), R* = R / 2
//   bulk modulus          K = n_c l^2 k_n / 9
//   shear modulus         G = n_c l^2 (2 k_n + 3 k_t) / 30
//   speeds                v_P = sqrt((K + 4 G / 3) / rho),  v_S = sqrt(G / rho),  rho = phi rho_p
//
// (the isotropic average of stiffness_tensor.hpp's C over the directions: <n_a n_b n_g n_f> =
// (d_ab d_gf + d_ag d_bf + d_af d_bg) / 15). For Hertz (k_n = 2 E* a) and Mindlin (k_t = 8 G* a),
// a ~ F^(1/3) ~ p^(1/3), so at fixed Z and phi both speeds grow as p^(1/6). G / K =
// (3/5) (1 + 3 k_t / (2 k_n)): 3/5 without tangential springs (Walton's smooth grains), and
// with Mindlin's k_t / k_n = 2 (1 - nu) / (2 - nu) the no-slip (rough) limit. The averages K_V, G_V of any fabric's affine tensor are these formulas with the
// network's own contact density: for a lattice they agree exactly (tests/test_effective_medium.cpp).
#include "granwave/analysis/stiffness_tensor.hpp"
#include "granwave/contact/contact_law.hpp"

namespace granwave::analysis {

struct EffectiveMediumInput {
  double pressure = 0.0;         // p [Pa]
  double volume_fraction = 0.0;  // phi
  double coordination = 0.0;     // Z: contacts per grain, rattlers included (n_c = Z phi / 2 v_g)
  double radius = 0.0;           // R, the mean grain radius [m]
  double grain_volume = 0.0;     // v_g, the mean grain volume [m^3]
  double particle_density = 0.0; // rho_p [kg/m^3]
};

struct EffectiveMedium {
  double contact_force = 0.0;  // F [N]
  double overlap = 0.0;        // delta(F) [m]
  double k_n = 0.0, k_t = 0.0; // [N/m]
  double bulk = 0.0, shear = 0.0;  // K, G [Pa]
  double p_speed = 0.0, s_speed = 0.0;  // [m/s]
};

// Throws granwave::Error for a non-positive input.
EffectiveMedium effective_medium(const ContactLaw& law, const EffectiveMediumInput& input);

// The Voigt (direction) average of a stiffness tensor: K_V = C_aabb / 9, G_V = (3 C_abab - C_aabb) / 30 [Pa].
struct IsotropicModuli {
  double bulk = 0.0, shear = 0.0;
};
IsotropicModuli voigt_average(const Tensor4& c);

}  // namespace granwave::analysis
