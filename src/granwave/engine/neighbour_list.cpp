#include "granwave/engine/neighbour_list.hpp"

#include <algorithm>
#include <bit>
#include <array>
#include <cmath>
#include <fmt/format.h>
#include <numeric>

#include "granwave/core/error.hpp"

namespace granwave {

namespace {

// Distinct neighbour cell indices of cell c along one axis (deduplicated when few cells).
int neighbour_cells(int c, int n, bool periodic, std::array<int, 3>& out) {
  int count = 0;
  for (int o = -1; o <= 1; ++o) {
    int d = c + o;
    if (periodic) {
      d = (d % n + n) % n;
    } else if (d < 0 || d >= n) {
      continue;
    }
    bool seen = false;
    for (int q = 0; q < count; ++q) seen = seen || out[q] == d;
    if (!seen) out[count++] = d;
  }
  return count;
}

// Throws Error if a periodic axis is too short for every pair to have one nearest image.
void check_periodic_lengths(const Box& box, double cutoff) {
  for (int axis = 0; axis < 3; ++axis) {
    if (box.periodic[axis] && box.length(axis) <= 2.0 * cutoff) {
      throw Error(fmt::format(
          "box: the periodic length along {} ({:.6g} m) must exceed twice the contact cut-off "
          "({:.6g} m = 2 x largest diameter + skin) so that every pair has one nearest image; "
          "use more particles across that axis or a smaller neighbour skin",
          "xyz"[axis], box.length(axis), 2.0 * cutoff));
    }
  }
}

}  // namespace

// The cell grid of one build: cells at least a cut-off wide, spanning the box along periodic
// axes and the particles' bounding box along bounded ones.
struct NeighbourList::CellGrid {
  std::array<double, 3> lo{}, len{};
  std::array<int, 3> ncell{};

  CellGrid(const Particles& particles, const Box& box, double cutoff) {
    const std::size_t n = particles.size();
    for (int axis = 0; axis < 3; ++axis) {
      if (box.periodic[axis]) {
        lo[axis] = box.lo[axis];
        len[axis] = box.length(axis);
      } else {
        double mn = 0.0, mx = 0.0;
        if (n) {
          mn = mx = particles.position[0][axis];
          for (const auto& p : particles.position) {
            mn = std::min(mn, p[axis]);
            mx = std::max(mx, p[axis]);
          }
        }
        lo[axis] = mn;
        len[axis] = std::max(mx - mn, cutoff);
      }
      ncell[axis] = std::max(1, static_cast<int>(std::floor(len[axis] / cutoff)));
    }
  }
  std::size_t cells() const { return static_cast<std::size_t>(ncell[0]) * ncell[1] * ncell[2]; }
  int coord(const Vec3& p, int axis) const {
    const int c = static_cast<int>(std::floor((p[axis] - lo[axis]) / len[axis] * ncell[axis]));
    return std::clamp(c, 0, ncell[axis] - 1);
  }
  std::size_t index(int cx, int cy, int cz) const {
    return (static_cast<std::size_t>(cz) * ncell[1] + cy) * ncell[0] + cx;
  }
};

// The lists of the previous build, kept while the new one is made (to carry the histories over).
struct NeighbourList::PreviousLists {
  std::vector<std::uint32_t> counts, indices;
  std::vector<std::vector<Vec3>> histories;
  std::size_t stride = 0;
};

void NeighbourList::build_carrying(Particles& particles, const Box& box, std::span<std::vector<Vec3>* const> histories,
                                   std::size_t rows, const std::uint32_t* order) {
  rows = std::min(rows, particles.size());
  set_cutoff(particles);
  check_periodic_lengths(box, cutoff_);
  for (auto& p : particles.position) p = box.wrap(p);  // exact no-op for positions inside
  const CellGrid grid(particles, box, cutoff_);
  sort_into_cells(particles, grid);

  // Pass 1 counts (so that no temporary list of all pairs is held), pass 2 fills the
  // slot-major layout, sorts each particle's neighbours and pads with the particle itself.
  PreviousLists previous;
  previous.stride = stride_;
  previous.histories.resize(histories.size());
  if (!histories.empty()) {
    previous.counts.swap(counts_);
    previous.indices.swap(indices_);
    for (std::size_t h = 0; h < histories.size(); ++h) previous.histories[h].swap(*histories[h]);
  }
  count_neighbours(particles, box, grid, rows);
  fill_lists(particles, box, grid, order);
  mark_groups();
  pack_groups();
  carry_histories(previous, histories, order);

  drift_bound_ = 0.0;
  ++builds_;
}

void NeighbourList::set_cutoff(const Particles& particles) {
  const std::size_t n = particles.size();
  const double max_radius = n ? *std::max_element(particles.radius.begin(), particles.radius.end()) : 0.0;
  cutoff_ = 2.0 * max_radius + skin_;
  uniform_radius_ = n > 0 && *std::min_element(particles.radius.begin(), particles.radius.end()) == max_radius;
}

// Counting sort of particles into cells.
void NeighbourList::sort_into_cells(const Particles& particles, const CellGrid& grid) {
  const std::size_t n = particles.size();
  particle_cell_.resize(n);
  cell_start_.assign(grid.cells() + 1, 0);
  for (std::size_t p = 0; p < n; ++p) {
    const auto& x = particles.position[p];
    particle_cell_[p] = static_cast<std::uint32_t>(grid.index(grid.coord(x, 0), grid.coord(x, 1), grid.coord(x, 2)));
    ++cell_start_[particle_cell_[p] + 1];
  }
  std::partial_sum(cell_start_.begin(), cell_start_.end(), cell_start_.begin());
  cell_particles_.resize(n);
  std::vector<std::uint32_t> fill(cell_start_.begin(), cell_start_.end() - 1);
  for (std::size_t p = 0; p < n; ++p) cell_particles_[fill[particle_cell_[p]]++] = static_cast<std::uint32_t>(p);
}

// Visits the listed neighbours of particle a (any order): the particles of the neighbouring
// cells within the sum of radii plus the skin.
template <class Visit>
void NeighbourList::for_each_neighbour(const Particles& particles, const Box& box, const CellGrid& grid,
                                       std::size_t a, Visit&& visit) const {
  const Vec3 xa = particles.position[a];
  const int cx = grid.coord(xa, 0), cy = grid.coord(xa, 1), cz = grid.coord(xa, 2);
  std::array<int, 3> nx{}, ny{}, nz{};
  const int kx = neighbour_cells(cx, grid.ncell[0], box.periodic[0], nx);
  const int ky = neighbour_cells(cy, grid.ncell[1], box.periodic[1], ny);
  const int kz = neighbour_cells(cz, grid.ncell[2], box.periodic[2], nz);
  for (int iz = 0; iz < kz; ++iz)
    for (int iy = 0; iy < ky; ++iy)
      for (int ix = 0; ix < kx; ++ix) {
        const std::size_t c = grid.index(nx[ix], ny[iy], nz[iz]);
        for (std::size_t s = cell_start_[c]; s < cell_start_[c + 1]; ++s) {
          const std::uint32_t b = cell_particles_[s];
          if (b == a) continue;
          const Vec3 xb = particles.position[b];
          const Vec3 d = xa - (xb + box.image_offset(xa, xb));
          const double reach = particles.radius[a] + particles.radius[b] + skin_;
          if (norm2(d) < reach * reach) visit(b);
        }
      }
}

// Pass 1: the neighbours of each particle with a list, and the slots (the largest count).
void NeighbourList::count_neighbours(const Particles& particles, const Box& box, const CellGrid& grid,
                                     std::size_t rows) {
  counts_.assign(rows, 0);
  std::size_t slots = 0;
  for (std::size_t a = 0; a < rows; ++a) {
    std::uint32_t count = 0;
    for_each_neighbour(particles, box, grid, a, [&](std::uint32_t) { ++count; });
    counts_[a] = count;
    slots = std::max<std::size_t>(slots, count);
  }
  slots_ = slots;
  stride_ = rows;
}

// Pass 2: the slot-major lists, each sorted (by index, or by order[neighbour]) and padded with
// the particle itself, and the image axes of each particle's pairs.
void NeighbourList::fill_lists(const Particles& particles, const Box& box, const CellGrid& grid,
                               const std::uint32_t* order) {
  const std::size_t rows = stride_, slots = slots_;
  // 24 entries of padding past the end: the vector kernel reads whole groups of 8 (lanes past
  // a block's end are masked out of the arithmetic but their entries are read), and the
  // entries of the group two ahead, to prefetch their positions.
  indices_.assign(slots * rows + 24, 0);
  image_axes_.assign(rows + 8, 0);
  std::vector<std::uint32_t> mine;
  for (std::size_t a = 0; a < rows; ++a) {
    mine.clear();
    for_each_neighbour(particles, box, grid, a, [&](std::uint32_t b) { mine.push_back(b); });
    for (const std::uint32_t b : mine) {
      // between builds a listed pair's separation changes by at most a skin (half from each side)
      const Vec3 offset = box.image_offset(particles.position[a], particles.position[b]);
      const Vec3 d = particles.position[a] - particles.position[b];
      for (int axis = 0; axis < 3; ++axis) {
        if (box.periodic[axis] && (offset[axis] != 0.0 || std::abs(d[axis]) + skin_ >= 0.5 * box.length(axis))) {
          image_axes_[a] |= static_cast<std::uint8_t>(1u << axis);
        }
      }
    }
    if (order) std::sort(mine.begin(), mine.end(), [order](std::uint32_t x, std::uint32_t y) { return order[x] < order[y]; });
    else std::sort(mine.begin(), mine.end());
    for (std::size_t s = 0; s < slots; ++s)
      indices_[s * rows + a] = s < mine.size() ? mine[s] : static_cast<std::uint32_t>(a);
  }
}

// For each group of eight particles and slot: its window and whether it lists consecutive
// neighbours (see windows() and consecutive_slots()).
void NeighbourList::mark_groups() {
  const std::size_t rows = stride_, slots = slots_;
  const std::size_t groups = (rows + 7) / 8;
  windows_.assign(groups * slots, kNoWindow);
  consecutive_.assign(groups, 0);
  for (std::size_t g = 0; g < groups; ++g) {
    for (std::size_t s = 0; s < slots; ++s) {
      bool consecutive = s < 64 && 8 * g + 8 <= rows;
      for (std::size_t a = 8 * g; consecutive && a < 8 * g + 8; ++a)
        consecutive = s < counts_[a] && indices_[s * rows + a] == indices_[s * rows + 8 * g] + (a - 8 * g);
      if (consecutive) consecutive_[g] |= std::uint64_t{1} << s;
      std::uint32_t lo = UINT32_MAX, hi = 0;
      for (std::size_t a = 8 * g; a < std::min(rows, 8 * g + 8); ++a) {
        if (s >= counts_[a]) continue;
        lo = std::min(lo, indices_[s * rows + a]);
        hi = std::max(hi, indices_[s * rows + a]);
      }
      const long offset = static_cast<long>(lo) - static_cast<long>(8 * g);
      if (lo <= hi && hi - lo < 16 && offset > INT16_MIN && offset <= INT16_MAX) {
        windows_[g * slots + s] = static_cast<std::int16_t>(offset);
      }
    }
  }
}

// The list packed group by group (see packed_indices()); left empty past 32-bit offsets, or when
// not wanted (want_packed).
void NeighbourList::pack_groups() {
  const std::size_t rows = stride_, slots = slots_;
  const std::size_t groups = consecutive_.size();
  packed_.clear();
  packed_start_.clear();
  if (!packed_wanted_) {
    packed_.shrink_to_fit();
    packed_start_.shrink_to_fit();
    return;
  }
  std::size_t packed_entries = 0;
  for (std::size_t g = 0; g < groups; ++g)
    packed_entries += 8 * slots - 7 * static_cast<std::size_t>(std::popcount(consecutive_[g]));
  if (packed_entries < UINT32_MAX) {
    packed_.reserve(packed_entries);
    packed_start_.reserve(groups);
    for (std::size_t g = 0; g < groups; ++g) {
      packed_start_.push_back(static_cast<std::uint32_t>(packed_.size()));
      for (std::size_t s = 0; s < slots; ++s) {
        const std::uint32_t* entries = indices_.data() + s * rows + 8 * g;  // eight: the list is padded
        if ((consecutive_[g] >> s) & 1u) packed_.push_back(entries[0]);
        else packed_.insert(packed_.end(), entries, entries + 8);
      }
    }
  }
}

// One entry of each history per new list entry: a pair listed before keeps its entries, others
// start at zero (all of them when the rows changed or the lists are in global order).
void NeighbourList::carry_histories(const PreviousLists& previous, std::span<std::vector<Vec3>* const> histories,
                                    const std::uint32_t* order) const {
  const std::size_t rows = stride_;
  for (std::vector<Vec3>* history : histories) history->assign(slots_ * rows, Vec3{});
  if (histories.empty() || previous.counts.size() != rows || order) return;
  for (std::size_t a = 0; a < rows; ++a) {
    std::uint32_t o = 0;
    for (std::uint32_t s = 0; s < counts_[a]; ++s) {
      const std::uint32_t b = indices_[s * rows + a];
      while (o < previous.counts[a] && previous.indices[o * previous.stride + a] < b) ++o;
      if (o < previous.counts[a] && previous.indices[o * previous.stride + a] == b)
        for (std::size_t h = 0; h < histories.size(); ++h)
          (*histories[h])[s * rows + a] = previous.histories[h][o * previous.stride + a];
    }
  }
}

}  // namespace granwave
