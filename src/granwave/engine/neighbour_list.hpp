#pragma once
// Contact detection: a cell grid finds every pair closer than the contact distance plus a skin,
// through the minimum image along periodic axes, and stores it as a full neighbour list: each
// pair appears from both sides, the neighbours of a particle are sorted by index, and the list
// is slot-major (ELL): neighbour s of particle p is entry s * size + p, so that a pass over
// consecutive particles reads consecutive entries (vectorises across particles). The
// list is reused until the particles may have moved more than half the skin since the build
// (bounded by the sum over steps of dt x the largest speed: no copy of the positions is kept),
// or one has left the box along a periodic axis.
//
// A full list costs two evaluations per pair but lets every particle sum its own forces in a
// canonical order (by neighbour index): the same numbers whatever the number of threads or
// which pairs beyond contact happen to be listed, and Newton's third law holds bit for bit (the
// two sides compute exactly negated forces and tangential springs: the kernels round every term
// alike from both sides, see spin_slip in kernel_generic.cpp).
#include <cstddef>
#include <climits>
#include <cstdint>
#include <span>
#include <vector>

#include "granwave/core/box.hpp"
#include "granwave/core/particles.hpp"

namespace granwave {

class NeighbourList {
 public:
  // skin: the margin beyond contact (sum of radii) within which pairs are listed [m].
  explicit NeighbourList(double skin) : skin_(skin) {}

  // Wraps positions that left the box back into it along periodic axes (positions inside are
  // left untouched) and rebuilds the list. With `history` (one entry per list entry, e.g. the
  // tangential springs), entries of pairs that persist are carried over, others start at zero.
  // Throws Error if the box is too narrow for a unique minimum image.
  //
  // rows: only particles [0, rows) get a list (the others, ghosts of a distributed run, are
  // candidates only). order: if given, each list is sorted by order[neighbour] (a global id)
  // instead of by index, so that forces are summed in the same order as in one process.
  void build(Particles& particles, const Box& box, std::vector<Vec3>* history = nullptr,
             std::size_t rows = static_cast<std::size_t>(-1), const std::uint32_t* order = nullptr) {
    std::vector<Vec3>* one[1] = {history};
    build_carrying(particles, box, std::span<std::vector<Vec3>* const>(one, history ? 1 : 0), rows, order);
  }
  // The same, carrying several per-entry histories (e.g. tangential and rolling springs).
  void build_carrying(Particles& particles, const Box& box, std::span<std::vector<Vec3>* const> histories,
                      std::size_t rows = static_cast<std::size_t>(-1), const std::uint32_t* order = nullptr);

  double skin() const { return skin_; }
  // A bound on how far any particle has moved since the build: the integrator adds dt x the
  // largest speed of each drift. True when the list must be rebuilt (bound above skin / 2).
  bool add_drift(double distance) {
    drift_bound_ += distance;
    return drift_bound_ > 0.5 * skin_;
  }
  // Particles that have a list (the owned ones; 0 before the first build).
  std::size_t rows() const { return counts_.size(); }
  double cutoff() const { return cutoff_; }
  std::size_t builds() const { return builds_; }
  // Every particle (ghosts included) had the same radius at the build: a monodisperse packing.
  bool uniform_radius() const { return uniform_radius_; }
  // For a distributed run whose whole packing is not monodisperse while this rank's part is.
  void forget_uniform_radius() { uniform_radius_ = false; }

  // Slot-major layout: particle p has count(p) neighbours, neighbour s < count(p) is
  // indices()[s * stride() + p]; entries past a particle's count hold p itself (padding).
  std::size_t slots() const { return slots_; }
  std::size_t stride() const { return stride_; }
  std::uint32_t count(std::size_t p) const { return counts_[p]; }
  const std::vector<std::uint32_t>& counts() const { return counts_; }
  const std::vector<std::uint32_t>& indices() const { return indices_; }
  // Per particle with a list, bit c (c = 0, 1, 2 for x, y, z) set when some listed pair may
  // need a periodic image along c before the next build (it crosses the box there, or comes
  // within a skin of half its length); padded with 8 zero bytes. A pair without the bit has a
  // zero image along c until the list is rebuilt.
  const std::vector<std::uint8_t>& image_axes() const { return image_axes_; }
  // Windows: for the group of eight particles 8g .. 8g + 7 and slot s, entry g * slots() + s
  // is w - 8g when the listed neighbours of that slot (of the group's particles that have one)
  // all lie in [w, w + 16), and kNoWindow otherwise.
  static constexpr std::int16_t kNoWindow = INT16_MIN;
  const std::vector<std::int16_t>& windows() const { return windows_; }
  // Consecutive neighbours: for the group of eight particles 8g .. 8g + 7, bit s of entry g is
  // set when slot s lists eight consecutive particles j, j + 1, .. j + 7 for them (as lattice
  // order gives most slots of a large packing: their positions are three vector loads). Slots
  // from 64 on are never marked.
  const std::vector<std::uint64_t>& consecutive_slots() const { return consecutive_; }
  // The same list, packed group by group for streaming (large packings read it instead of the
  // slot-major one: a sixth of the bytes for lattice order): group g's entries start at
  // packed_start()[g]; for each slot in order, a consecutive slot (above) holds its first
  // neighbour only, any other slot the eight slot-major entries of its group (padding
  // included). Empty if the entries would not fit 32-bit offsets, or when not wanted.
  // want_packed(false): the next builds make no packed copy (for force passes that do not read
  // it: 4 B per listed entry saved).
  void want_packed(bool wanted) { packed_wanted_ = wanted; }
  const std::vector<std::uint32_t>& packed_indices() const { return packed_; }
  const std::vector<std::uint32_t>& packed_start() const { return packed_start_; }
  std::size_t entries() const { return slots_ * stride_; }  // (indices() holds 24 more, as padding)

 private:
  // The steps of build_carrying (neighbour_list.cpp).
  struct CellGrid;
  struct PreviousLists;
  void set_cutoff(const Particles& particles);
  void sort_into_cells(const Particles& particles, const CellGrid& grid);
  template <class Visit>
  void for_each_neighbour(const Particles& particles, const Box& box, const CellGrid& grid, std::size_t a,
                          Visit&& visit) const;
  void count_neighbours(const Particles& particles, const Box& box, const CellGrid& grid, std::size_t rows);
  void fill_lists(const Particles& particles, const Box& box, const CellGrid& grid, const std::uint32_t* order);
  void mark_groups();
  void pack_groups();
  void carry_histories(const PreviousLists& previous, std::span<std::vector<Vec3>* const> histories,
                       const std::uint32_t* order) const;

  double skin_;
  double cutoff_ = 0.0;
  std::size_t builds_ = 0;
  bool uniform_radius_ = false;
  std::size_t slots_ = 0, stride_ = 0;
  std::vector<std::uint32_t> counts_, indices_;
  std::vector<std::uint8_t> image_axes_;
  std::vector<std::int16_t> windows_;
  std::vector<std::uint64_t> consecutive_;
  std::vector<std::uint32_t> packed_, packed_start_;
  double drift_bound_ = 0.0;
  bool packed_wanted_ = true;
  // scratch, kept to avoid allocation at each build
  std::vector<std::uint32_t> cell_start_, cell_particles_, particle_cell_;
};

}  // namespace granwave
