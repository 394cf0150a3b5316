#pragma once
// Mindlin tangential spring of elastic spheres of one material, with Coulomb friction:
//   f_t = -k_t xi,  k_t = 8 G* a,  a = sqrt(R* delta),
//   1/G* = 2 (2 - nu_i)(1 + nu_i)/E_i + 2 (2 - nu_j)(1 + nu_j)/E_j,
//   |f_t| <= mu F_n (sliding: the force stays at the limit and xi = -f_t / k_t).
// History rule (as LAMMPS `tangential mindlin NULL 0 mu`): xi is the elastic tangential
// displacement, carried in the tangent plane and advanced by dt v_t; the force is k_t of the
// present contact radius times xi, on loading and unloading alike (no rescaling of xi when a
// shrinks, unlike `mindlin_rescale`; no incremental force, unlike `mindlin/force`).
// Energy: k_t |xi|^2 / 2 at the present k_t (exact while delta does not change).
#include <cmath>

#include "granwave/contact/pair.hpp"
#include "granwave/contact/spring_slider.hpp"
#include "granwave/core/vec3.hpp"

namespace granwave {

struct MindlinTangential {
  static constexpr const char* name = "mindlin";
  static constexpr bool active = true;
  static constexpr bool needs_effective_radius = true;
  double shear_modulus = 0.0;  // G* [Pa]
  double friction = 0.0;       // mu

  static double effective_shear_modulus(double youngs_modulus, double poisson_ratio) {
    return youngs_modulus / (4.0 * (2.0 - poisson_ratio) * (1.0 + poisson_ratio));
  }
  double stiffness(const ContactPair& c) const { return 8.0 * shear_modulus * std::sqrt(c.effective_radius * c.overlap); }
  SliderStep update(const Vec3& history, const Vec3& normal, const Vec3& slip, double normal_force, const ContactPair& c) const {
    return spring_slider(history, normal, slip, stiffness(c), coulomb_limit(friction, normal_force));
  }
  double energy(const Vec3& history, const ContactPair& c) const { return 0.5 * stiffness(c) * norm2(history); }
};

}  // namespace granwave
