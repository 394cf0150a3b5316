#pragma once
// Rolling resistance parts. The relative rolling velocity of a pair (normal n from j to i) is
//   v_r = R* (w_i - w_j) x n,
// and the rolling part acts as a torque only (no force):
//   NoRolling    none
//   SdsRolling   spring-dashpot-slider on the rolling displacement zeta (one history per pair):
//                f_r = -k_r zeta - gamma_r v_r, |f_r| <= mu_r F_n; torque R* n x f_r on i and
//                its opposite on j (LAMMPS `rolling sds k_r gamma_r mu_r`).
// Sliding keeps |f_r| at the limit and zeta = -(f_r + gamma_r v_r) / k_r. A sphere rolling
// without slip on others therefore feels, once the slider slips, the constant resisting torque
// R* mu_r F_n.
#include "granwave/contact/pair.hpp"
#include "granwave/contact/spring_slider.hpp"
#include "granwave/core/vec3.hpp"

namespace granwave {

struct NoRolling {
  static constexpr const char* name = "none";
  static constexpr bool active = false;
};

struct SdsRolling {
  static constexpr const char* name = "sds";
  static constexpr bool active = true;
  double spring = 0.0;    // k_r [N/m]
  double damping = 0.0;   // gamma_r [kg/s]
  double friction = 0.0;  // mu_r

  // The rolling velocity of the pair from its angular velocities.
  static Vec3 rolling_velocity(const Vec3& wi, const Vec3& wj, const Vec3& normal, double effective_radius) {
    return effective_radius * cross(wi - wj, normal);
  }
  // Advances zeta over dt: f_r and the new zeta; the torque on i is R* n x f_r.
  SliderStep update(const Vec3& history, const Vec3& normal, const Vec3& rolling_velocity, double dt, double normal_force) const {
    return spring_dashpot_slider(history, normal, rolling_velocity, dt, spring, damping, coulomb_limit(friction, normal_force));
  }
  double energy(const Vec3& history) const { return 0.5 * spring * norm2(history); }
};

}  // namespace granwave
