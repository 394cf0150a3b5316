#pragma once
// Tangential parts: a spring on the elastic tangential displacement xi (one history per pair),
// capped by Coulomb friction |f_t| <= mu F_n (contact/spring_slider.hpp):
//   NoTangential       no tangential force (frictionless)
//   LinearTangential   f_t = -k_t xi, k_t constant (LAMMPS `tangential linear_history k_t 0 mu`;
//                      LIGGGHTS tangential history with constant k_t)
// (MindlinTangential: contact/tangential_mindlin.hpp.)
// xi advances by dt v_t each step, v_t: the tangential velocity of the contact point.
#include "granwave/contact/pair.hpp"
#include "granwave/contact/spring_slider.hpp"
#include "granwave/core/vec3.hpp"

namespace granwave {

struct NoTangential {
  static constexpr const char* name = "none";
  static constexpr bool active = false;
  static constexpr bool needs_effective_radius = false;
  double stiffness(const ContactPair&) const { return 0.0; }
};

struct LinearTangential {
  static constexpr const char* name = "linear";
  static constexpr bool active = true;
  static constexpr bool needs_effective_radius = false;
  double spring = 0.0;    // k_t [N/m]
  double friction = 0.0;  // mu

  double stiffness(const ContactPair&) const { return spring; }
  // Advances the history by `slip` (= dt v_t): the tangential force on i and the new history.
  SliderStep update(const Vec3& history, const Vec3& normal, const Vec3& slip, double normal_force, const ContactPair&) const {
    return spring_slider(history, normal, slip, spring, coulomb_limit(friction, normal_force));
  }
  double energy(const Vec3& history, const ContactPair&) const { return 0.5 * spring * norm2(history); }
};

}  // namespace granwave
