#pragma once
// Contact detection: a cell grid finds every pair closer than the cut-off plus a skin, once,
// through the minimum image along periodic axes; the list is reused until some particle has
// moved more than half the skin since it was built.
#include <cstddef>
#include <vector>

#include "granwave/contact/contact_list.hpp"
#include "granwave/core/box.hpp"
#include "granwave/core/particles.hpp"

namespace granwave {

class NeighbourList {
 public:
  // skin: the margin beyond contact (2 * largest radius) within which pairs are listed [m].
  explicit NeighbourList(double skin) : skin_(skin) {}

  // Wraps positions that left the box back into it along periodic axes, rebuilds the pair list and carries the
  // tangential history of pairs that persist. Throws Error if the box is too narrow for a
  // unique minimum image.
  void build(Particles& particles, const Box& box, ContactList& contacts);

  // True when some particle moved more than skin/2 since the last build, or left the box along
  // a periodic axis (it is wrapped back at the rebuild). Positions inside the box are never
  // changed by a build, so when the list is rebuilt (e.g. after a restart) does not change the
  // trajectory: forces depend only on the pairs in contact, summed in a canonical order.
  bool needs_rebuild(const Particles& particles, const Box& box) const;

  double skin() const { return skin_; }
  double cutoff() const { return cutoff_; }
  std::size_t builds() const { return builds_; }

 private:
  double skin_;
  double cutoff_ = 0.0;
  std::size_t builds_ = 0;
  std::vector<Vec3> reference_position_;
  // scratch, kept to avoid allocation at each build
  std::vector<std::size_t> cell_start_, cell_particles_, particle_cell_;
};

}  // namespace granwave
