#pragma once
// The spring-slider of a history-dependent contact part (tangential friction, rolling
// resistance): the elastic displacement `history` lives in the tangent plane of the contact,
// advances by the relative motion of each step and is cut back where the force would pass its
// Coulomb limit.
#include <algorithm>
#include <cmath>

#include "granwave/core/vec3.hpp"

namespace granwave {

// One step of a slider: the force on i and the history it leaves.
struct SliderStep {
  Vec3 force;
  Vec3 history;
};

// (Written as functions of values, without branches or locals changed in place: the force
// kernel runs them in `omp simd` lanes, and GCC vectorises neither a loop that modifies a
// Vec3 local after its initialisation nor one with branches. The selects give the same
// numbers as the branches would.)

// The history turned into the present tangent plane (normal n), keeping its length: the
// contact has rotated with the pair (Luding, Granular Matter 10, 235 (2008), eq. 17).
inline Vec3 rotated_into_tangent_plane(const Vec3& history, const Vec3& normal) {
  const double old_len2 = norm2(history);
  const Vec3 projected = history - dot(history, normal) * normal;
  const double new_len2 = norm2(projected);
  // sqrt(old / new), or 1 where the projection is zero (blended: see `blend` below)
  const double s = new_len2 > 0.0 ? 1.0 : 0.0;
  const double keep = s * std::sqrt(old_len2 / (new_len2 + (1.0 - s))) + (1.0 - s);
  return keep * projected;
}

// a where `take`, else b, component by component.
inline Vec3 select(bool take, const Vec3& a, const Vec3& b) {
  return {take ? a.x : b.x, take ? a.y : b.y, take ? a.z : b.z};
}

// a where `take`, else b: s a + (1 - s) b with s = 1 or 0, the same numbers as a select where
// both are finite (x + 0 = x), but computed on both sides: GCC moves what only one arm of a
// select uses into a branch, and does not vectorise a loop with a square root or a division in
// one.
inline Vec3 blend(bool take, const Vec3& a, const Vec3& b) {
  const double s = take ? 1.0 : 0.0, r = 1.0 - s;
  return {s * a.x + r * b.x, s * a.y + r * b.y, s * a.z + r * b.z};
}

// The Coulomb cut of a slider: the trial force `spring` (of the elastic displacement `loaded`
// and, for a dashpot, its part `viscous`) if it stays within `limit`, else the force scaled
// back to the limit and the displacement that the spring keeps of it, -(f - viscous) / k.
inline SliderStep slide_at_limit(const Vec3& spring, const Vec3& loaded, double stiffness, double limit,
                                 const Vec3& viscous) {
  const double f2 = norm2(spring);
  const bool slides = f2 > limit * limit;  // (then f2 > 0 and, with limit >= 0, stiffness > 0 or viscous)
  const double scale = (slides ? 1.0 : 0.0) * (limit / std::sqrt(f2 + (slides ? 0.0 : 1.0)));
  const Vec3 capped = scale * spring;
  const double k = stiffness + (slides ? 0.0 : 1.0) * (stiffness > 0.0 ? 0.0 : 1.0);  // > 0 where it matters
  return {blend(slides, capped, spring), blend(slides, (-1.0 / k) * (capped + viscous), loaded)};
}

// Advances the history by `increment` and gives the spring force -k history, capped at
// `limit`: sliding keeps the force at the limit and sets the history to what the capped force
// asks of the spring (so that unloading starts from the slider's force, not from the
// accumulated slip).
inline SliderStep spring_slider(const Vec3& history, const Vec3& normal, const Vec3& increment, double stiffness,
                                double limit) {
  const Vec3 loaded = rotated_into_tangent_plane(history, normal) + increment;
  const Vec3 spring = -stiffness * loaded;
  return slide_at_limit(spring, loaded, stiffness, limit, Vec3{});
}

// The same with a dashpot beside the spring, advanced by dt rate: force -k history - eta rate;
// when it slides, the history keeps what the capped force leaves to the spring,
// -(f + eta rate) / k (LAMMPS `rolling sds`).
inline SliderStep spring_dashpot_slider(const Vec3& history, const Vec3& normal, const Vec3& rate, double dt,
                                        double stiffness, double eta, double limit) {
  const Vec3 loaded = rotated_into_tangent_plane(history, normal) + dt * rate;
  const Vec3 spring = -stiffness * loaded - eta * rate;
  return slide_at_limit(spring, loaded, stiffness, limit, eta * rate);
}

// The Coulomb limit of a slider for the normal force F_n (no adhesion: an opening force
// allows no tangential force).
inline double coulomb_limit(double friction, double normal_force) { return friction * (normal_force < 0.0 ? 0.0 : normal_force); }

}  // namespace granwave
