#pragma once
// The contact law, as small orthogonal parts composed once from the config:
//   LinearNormal      f_n = k * overlap                          (the reference law)
//   ViscousDamping    f_n -= gamma_n * v_n                       (optional; v_n: normal approach rate)
//   TangentialSpring  f_t = -k_t * xi, |f_t| <= mu * f_n         (optional; xi: spring history)
// The force pass (engine/force_pass) is compiled for the combination in use, so a part that is
// switched off costs nothing per contact.
#include <algorithm>
#include <cmath>

#include "granwave/core/vec3.hpp"

namespace granwave {

struct LinearNormal {
  double stiffness = 0.0;  // k [N/m]
  double force(double overlap) const { return stiffness * overlap; }
  double energy(double overlap) const { return 0.5 * stiffness * overlap * overlap; }
};

struct ViscousDamping {
  double coefficient = 0.0;  // gamma_n [kg/s]
  // Normal damping force along the normal that pushes particle i away from j.
  // separation_rate = d|x_i - x_j|/dt (> 0 while the spheres move apart).
  double force(double separation_rate) const { return -coefficient * separation_rate; }
};

struct TangentialSpring {
  double stiffness = 0.0;  // k_t [N/m]
  double friction = 0.0;   // Coulomb coefficient mu

  // Advances the spring history by the tangential slip `slip` (relative tangential
  // displacement of i against j over one step) and returns the tangential force on i.
  // Sticking: f_t = -k_t xi. Sliding (|k_t xi| > mu f_n): |f_t| = mu f_n and xi is cut back
  // to the length that the Coulomb limit allows.
  Vec3 update(Vec3& history, const Vec3& normal, const Vec3& slip, double normal_force) const {
    // Keep the history in the current tangent plane, with its length (contact rotation).
    const double old_len2 = norm2(history);
    history -= dot(history, normal) * normal;
    const double new_len2 = norm2(history);
    if (new_len2 > 0.0) history *= std::sqrt(old_len2 / new_len2);
    history += slip;
    Vec3 f = -stiffness * history;
    const double limit = friction * std::max(normal_force, 0.0);
    const double f2 = norm2(f);
    if (f2 > limit * limit) {
      const double scale = f2 > 0.0 ? limit / std::sqrt(f2) : 0.0;
      f *= scale;
      history = (-1.0 / stiffness) * f;
    }
    return f;
  }
  double energy(const Vec3& history) const { return 0.5 * stiffness * norm2(history); }
};

struct ContactLaw {
  LinearNormal normal{};
  ViscousDamping damping{};      // coefficient 0: off
  TangentialSpring tangential{};  // stiffness 0: off

  bool damped() const { return damping.coefficient > 0.0; }
  bool has_tangential() const { return tangential.stiffness > 0.0; }
};

}  // namespace granwave
