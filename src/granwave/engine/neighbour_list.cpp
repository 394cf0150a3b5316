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

}  // namespace

void NeighbourList::build_carrying(Particles& particles, const Box& box, std::span<std::vector<Vec3>* const> histories, std::size_t rows,
                          const std::uint32_t* order) {
  const std::size_t n = particles.size();
  rows = std::min(rows, n);
  const double max_radius = n ? *std::max_element(particles.radius.begin(), particles.radius.end()) : 0.0;
  cutoff_ = 2.0 * max_radius + skin_;
  uniform_radius_ = n > 0 && *std::min_element(particles.radius.begin(), particles.radius.end()) == max_radius;

  for (int axis = 0; axis < 3; ++axis) {
    if (box.periodic[axis] && box.length(axis) <= 2.0 * cutoff_) {
      throw Error(fmt::format(
          "box: the periodic length along {} ({:.6g} m) must exceed twice the contact cut-off "
          "({:.6g} m = 2 x largest diameter + skin) so that every pair has one nearest image; "
          "use more particles across that axis or a smaller neighbour skin",
          "xyz"[axis], box.length(axis), 2.0 * cutoff_));
    }
  }

  for (auto& p : particles.position) p = box.wrap(p);  // exact no-op for positions inside

  // Grid extent: the box along periodic axes, the particles' bounding box along bounded ones.
  std::array<double, 3> lo{}, len{};
  std::array<int, 3> ncell{};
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
      len[axis] = std::max(mx - mn, cutoff_);
    }
    ncell[axis] = std::max(1, static_cast<int>(std::floor(len[axis] / cutoff_)));
  }
  const std::size_t total_cells = static_cast<std::size_t>(ncell[0]) * ncell[1] * ncell[2];
  auto cell_coord = [&](const Vec3& p, int axis) {
    const int c = static_cast<int>(std::floor((p[axis] - lo[axis]) / len[axis] * ncell[axis]));
    return std::clamp(c, 0, ncell[axis] - 1);
  };
  auto cell_index = [&](int cx, int cy, int cz) {
    return (static_cast<std::size_t>(cz) * ncell[1] + cy) * ncell[0] + cx;
  };

  // Counting sort of particles into cells.
  particle_cell_.resize(n);
  cell_start_.assign(total_cells + 1, 0);
  for (std::size_t p = 0; p < n; ++p) {
    const auto& x = particles.position[p];
    particle_cell_[p] = static_cast<std::uint32_t>(cell_index(cell_coord(x, 0), cell_coord(x, 1), cell_coord(x, 2)));
    ++cell_start_[particle_cell_[p] + 1];
  }
  std::partial_sum(cell_start_.begin(), cell_start_.end(), cell_start_.begin());
  cell_particles_.resize(n);
  {
    std::vector<std::uint32_t> fill(cell_start_.begin(), cell_start_.end() - 1);
    for (std::size_t p = 0; p < n; ++p) cell_particles_[fill[particle_cell_[p]]++] = static_cast<std::uint32_t>(p);
  }

  // Visits the listed neighbours of particle a (any order).
  auto for_each_neighbour = [&](std::size_t a, auto&& visit) {
    const Vec3 xa = particles.position[a];
    const int cx = cell_coord(xa, 0), cy = cell_coord(xa, 1), cz = cell_coord(xa, 2);
    std::array<int, 3> nx{}, ny{}, nz{};
    const int kx = neighbour_cells(cx, ncell[0], box.periodic[0], nx);
    const int ky = neighbour_cells(cy, ncell[1], box.periodic[1], ny);
    const int kz = neighbour_cells(cz, ncell[2], box.periodic[2], nz);
    for (int iz = 0; iz < kz; ++iz)
      for (int iy = 0; iy < ky; ++iy)
        for (int ix = 0; ix < kx; ++ix) {
          const std::size_t c = cell_index(nx[ix], ny[iy], nz[iz]);
          for (std::size_t s = cell_start_[c]; s < cell_start_[c + 1]; ++s) {
            const std::uint32_t b = cell_particles_[s];
            if (b == a) continue;
            const Vec3 xb = particles.position[b];
            const Vec3 d = xa - (xb + box.image_offset(xa, xb));
            const double reach = particles.radius[a] + particles.radius[b] + skin_;
            if (norm2(d) < reach * reach) visit(b);
          }
        }
  };

  // Pass 1 counts (so that no temporary list of all pairs is held), pass 2 fills the
  // slot-major layout, sorts each particle's neighbours and pads with the particle itself.
  std::vector<std::uint32_t> old_counts, old_indices;
  std::vector<std::vector<Vec3>> old_history(histories.size());
  const std::size_t old_stride = stride_;
  if (!histories.empty()) {
    old_counts.swap(counts_);
    old_indices.swap(indices_);
    for (std::size_t h = 0; h < histories.size(); ++h) old_history[h].swap(*histories[h]);
  }
  counts_.assign(rows, 0);
  std::size_t slots = 0;
  for (std::size_t a = 0; a < rows; ++a) {
    std::uint32_t count = 0;
    for_each_neighbour(a, [&](std::uint32_t) { ++count; });
    counts_[a] = count;
    slots = std::max<std::size_t>(slots, count);
  }
  slots_ = slots;
  stride_ = rows;
  // 24 entries of padding past the end: the vector kernel reads whole groups of 8 (lanes past
  // a block's end are masked out of the arithmetic but their entries are read), and the
  // entries of the group two ahead, to prefetch their positions.
  indices_.assign(slots * rows + 24, 0);
  image_axes_.assign(rows + 8, 0);
  std::vector<std::uint32_t> mine;
  for (std::size_t a = 0; a < rows; ++a) {
    mine.clear();
    for_each_neighbour(a, [&](std::uint32_t b) { mine.push_back(b); });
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

  packed_.clear();
  packed_start_.clear();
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

  for (std::vector<Vec3>* history : histories) history->assign(slots * rows, Vec3{});
  if (!histories.empty() && old_counts.size() == rows && !order) {
    for (std::size_t a = 0; a < rows; ++a) {
      std::uint32_t o = 0;
      for (std::uint32_t s = 0; s < counts_[a]; ++s) {
        const std::uint32_t b = indices_[s * rows + a];
        while (o < old_counts[a] && old_indices[o * old_stride + a] < b) ++o;
        if (o < old_counts[a] && old_indices[o * old_stride + a] == b)
          for (std::size_t h = 0; h < histories.size(); ++h) (*histories[h])[s * rows + a] = old_history[h][o * old_stride + a];
      }
    }
  }

  drift_bound_ = 0.0;
  ++builds_;
}

}  // namespace granwave
