#pragma once
// The spring-slider of a history-dependent contact part (tangential friction, rolling
// resistance): the elastic displacement `history` lives in the tangent plane of the contact,
// advances by the relative motion of each step and is cut back where the force would pass its
// Coulomb limit.
#include <algorithm>
#include <cmath>

#include "granwave/core/vec3.hpp"

namespace granwave {

// Turns the history into the present tangent plane (normal n), keeping its length: the
// contact has rotated with the pair (Luding, Granular Matter 10, 235 (2008), eq. 17).
inline void rotate_into_tangent_plane(Vec3& history, const Vec3& normal) {
  const double old_len2 = norm2(history);
  history -= dot(history, normal) * normal;
  const double new_len2 = norm2(history);
  if (new_len2 > 0.0) history *= std::sqrt(old_len2 / new_len2);
}

// Advances the history by `increment` and returns the spring force -k history, capped at
// `limit`: sliding keeps the force at the limit and sets the history to what the capped force
// asks of the spring (so that unloading starts from the slider's force, not from the
// accumulated slip).
inline Vec3 spring_slider(Vec3& history, const Vec3& normal, const Vec3& increment, double stiffness, double limit) {
  rotate_into_tangent_plane(history, normal);
  history += increment;
  Vec3 f = -stiffness * history;
  const double f2 = norm2(f);
  if (f2 > limit * limit) {
    const double scale = f2 > 0.0 ? limit / std::sqrt(f2) : 0.0;
    f *= scale;
    history = (-1.0 / stiffness) * f;
  }
  return f;
}

// The same with a dashpot beside the spring: force -k history - eta rate; when it slides,
// the history keeps what the capped force leaves to the spring, -(f + eta rate) / k
// (LAMMPS `rolling sds`).
inline Vec3 spring_dashpot_slider(Vec3& history, const Vec3& normal, const Vec3& rate, double dt, double stiffness,
                                  double eta, double limit) {
  rotate_into_tangent_plane(history, normal);
  history += dt * rate;
  Vec3 f = -stiffness * history - eta * rate;
  const double f2 = norm2(f);
  if (f2 > limit * limit) {
    const double scale = f2 > 0.0 ? limit / std::sqrt(f2) : 0.0;
    f *= scale;
    history = (-1.0 / stiffness) * (f + eta * rate);
  }
  return f;
}

// The Coulomb limit of a slider for the normal force F_n (no adhesion: an opening force
// allows no tangential force).
inline double coulomb_limit(double friction, double normal_force) { return friction * std::max(normal_force, 0.0); }

}  // namespace granwave
