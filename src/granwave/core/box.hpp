#pragma once
// The simulation box: periodic along some axes (x and y in wave studies), bounded along the others.
// Along a periodic axis, pairs interact through the minimum image; along a bounded axis the
// extent is only used to size the cell grid and the packing is held by frozen boundary layers.
#include <array>
#include <cmath>

#include "granwave/core/vec3.hpp"

namespace granwave {

struct Box {
  Vec3 lo{};                                   // lower corner [m]
  Vec3 hi{};                                   // upper corner [m]
  std::array<bool, 3> periodic{true, true, false};

  double length(int axis) const { return hi[axis] - lo[axis]; }
  double volume() const { return length(0) * length(1) * length(2); }

  // Periodic image offset to add to b so that a - (b + offset) is the minimum-image separation.
  Vec3 image_offset(const Vec3& a, const Vec3& b) const {
    Vec3 offset{};
    for (int axis = 0; axis < 3; ++axis) {
      if (!periodic[axis]) continue;
      const double L = length(axis);
      offset[axis] = L * std::nearbyint((a[axis] - b[axis]) / L);
    }
    return offset;
  }

  // Maps a position into the primary cell along periodic axes.
  Vec3 wrap(Vec3 p) const {
    for (int axis = 0; axis < 3; ++axis) {
      if (!periodic[axis]) continue;
      const double L = length(axis);
      p[axis] -= L * std::floor((p[axis] - lo[axis]) / L);
      if (p[axis] >= hi[axis]) p[axis] -= L;  // guard against rounding up to hi
    }
    return p;
  }
};

}  // namespace granwave
