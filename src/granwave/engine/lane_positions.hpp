#pragma once
// A copy of the positions as three arrays (x, y, z) for the vector force pass. The neighbours
// that one slot of the list gives eight consecutive particles mostly lie within 16 consecutive
// particles (a window, NeighbourList::windows), whose coordinates are then two vector loads and
// a permutation each, instead of eight loads and a transpose of the interleaved positions.
//
// Particles::position stays the state. The copy is written by what moves particles between
// the opening and the force pass of a step (the drift, the list rebuild, the ghost refresh),
// which mark it current; the force pass refreshes it when it is not, and marks it stale after.
#include <algorithm>
#include <cstddef>
#include <vector>

#include "granwave/core/vec3.hpp"

namespace granwave {

struct LanePositions {
  static constexpr std::size_t kPadding = 16;  // a window reads 16 particles from its start
  std::vector<double> x, y, z;
  bool current = false;

  // Sized for n particles (the padding is zero).
  bool fits(std::size_t n) const { return x.size() == n + kPadding; }
  void copy(const std::vector<Vec3>& position, std::size_t first, std::size_t last) {
    for (std::size_t i = first; i < last; ++i) x[i] = position[i].x, y[i] = position[i].y, z[i] = position[i].z;
  }
  void refresh(const std::vector<Vec3>& position) {
    const std::size_t n = position.size();
    if (!fits(n)) {
      x.assign(n + kPadding, 0.0), y.assign(n + kPadding, 0.0), z.assign(n + kPadding, 0.0);
    }
    copy(position, 0, n);
    current = true;
  }
  void release() {
    std::vector<double>().swap(x), std::vector<double>().swap(y), std::vector<double>().swap(z);
    current = false;
  }
};

}  // namespace granwave
