#include "granwave/packing/random_packing.hpp"

#include <algorithm>
#include <cmath>
#include <fmt/format.h>
#include <numeric>
#include <random>

#include "granwave/core/error.hpp"
#include "granwave/core/size_distribution.hpp"
#include "granwave/io/config.hpp"

namespace granwave {

namespace {

constexpr double kGasVolumeFraction = 0.30;
constexpr int kAttemptsPerSphere = 100'000;

// Cells of at least the largest diameter over a periodic box, holding the placed spheres.
class PlacementGrid {
 public:
  PlacementGrid(const Box& box, double diameter) : box_(box) {
    for (int a = 0; a < 3; ++a) {
      cells_[a] = std::max(1, static_cast<int>(box.length(a) / diameter));
      width_[a] = box.length(a) / cells_[a];
    }
    members_.resize(static_cast<std::size_t>(cells_[0]) * cells_[1] * cells_[2]);
  }

  bool fits(const Vec3& x, double r, const Particles& placed) const {
    const auto c = cell(x);
    for (int dz = -1; dz <= 1; ++dz)
      for (int dy = -1; dy <= 1; ++dy)
        for (int dx = -1; dx <= 1; ++dx) {
          const std::array<int, 3> n{wrap(c[0] + dx, 0), wrap(c[1] + dy, 1), wrap(c[2] + dz, 2)};
          for (const std::size_t j : members_[index(n)]) {
            const Vec3& y = placed.position[j];
            const Vec3 d = x - (y + box_.image_offset(x, y));
            const double sum = r + placed.radius[j];
            if (norm2(d) < sum * sum) return false;
          }
        }
    return true;
  }

  void insert(const Vec3& x, std::size_t j) { members_[index(cell(x))].push_back(j); }

 private:
  std::array<int, 3> cell(const Vec3& x) const {
    std::array<int, 3> c{};
    for (int a = 0; a < 3; ++a) c[a] = std::clamp(static_cast<int>((x[a] - box_.lo[a]) / width_[a]), 0, cells_[a] - 1);
    return c;
  }
  int wrap(int k, int a) const { return (k % cells_[a] + cells_[a]) % cells_[a]; }
  std::size_t index(const std::array<int, 3>& c) const {
    return (static_cast<std::size_t>(c[2]) * cells_[1] + c[1]) * cells_[0] + c[0];
  }

  Box box_;
  std::array<int, 3> cells_{};
  std::array<double, 3> width_{};
  std::vector<std::vector<std::size_t>> members_;
};

}  // namespace

Packing random_gas(const Config& config) {
  const RandomPackingSize size = random_packing_size(config);
  const SizeDistribution distribution = size_distribution(config);
  const std::size_t n = static_cast<std::size_t>(size.count);
  std::mt19937_64 generator(static_cast<std::uint64_t>(config.packing.seed));
  std::vector<double> radius(n);
  for (auto& r : radius) r = distribution.radius_at(unit_interval(generator()));

  // the sized box (at phi = 0.64 for the mean volume), grown to the gas's volume fraction
  double volume = 0.0;
  for (const double r : radius) volume += 4.0 / 3.0 * std::numbers::pi * r * r * r;
  const double scale = std::cbrt(volume / (kGasVolumeFraction * size.lx * size.ly * size.lz));
  Packing packing;
  packing.density = config.packing.density;
  packing.layers = config.packing.layers;
  packing.layer_spacing = layer_spacing(config);
  packing.box.lo = {0.0, 0.0, 0.0};
  packing.box.hi = {scale * size.lx, scale * size.ly, scale * size.lz};
  packing.box.periodic = {true, true, true};

  // largest first (ties by index), each at the first of its random trials that overlaps nothing
  std::vector<std::size_t> order(n);
  std::iota(order.begin(), order.end(), std::size_t{0});
  std::stable_sort(order.begin(), order.end(), [&](std::size_t a, std::size_t b) { return radius[a] > radius[b]; });
  Particles placed;
  placed.reserve(n);
  std::vector<Vec3> position(n);
  PlacementGrid grid(packing.box, 2.0 * distribution.largest());
  for (std::size_t k = 0; k < n; ++k) {
    const std::size_t i = order[k];
    int attempt = 0;
    Vec3 x{};
    do {
      if (++attempt > kAttemptsPerSphere)
        throw Error(fmt::format("random packing: sphere {} of {} (radius {:.4g} m) found no free place in {} trials at a volume "
                                "fraction of {}; this size distribution is too wide to place as a gas (lower packing.radius_spread)",
                                k + 1, n, radius[i], kAttemptsPerSphere, kGasVolumeFraction));
      for (int a = 0; a < 3; ++a) x[a] = packing.box.lo[a] + unit_interval(generator()) * packing.box.length(a);
    } while (!grid.fits(x, radius[i], placed));
    grid.insert(x, placed.size());
    placed.add(x, radius[i], config.packing.density, 0, false);
    position[i] = x;
  }
  // stored in the order the radii were drawn
  auto& p = packing.particles;
  p.reserve(n);
  for (std::size_t i = 0; i < n; ++i) p.add(position[i], radius[i], config.packing.density, 0, false);
  return packing;
}

Packing tile_across(Packing compressed, int copies) {
  if (copies <= 1) return compressed;
  Packing out;
  out.density = compressed.density;
  out.layers = compressed.layers;
  out.layer_spacing = compressed.layer_spacing;
  out.shared_slabs = compressed.shared_slabs;
  out.box = compressed.box;
  const Box& box = compressed.box;
  const Particles& in = compressed.particles;
  const double lx = box.length(0), ly = box.length(1);
  out.box.hi[0] = box.lo[0] + copies * lx;
  out.box.hi[1] = box.lo[1] + copies * ly;
  out.particles.reserve(in.size() * static_cast<std::size_t>(copies) * static_cast<std::size_t>(copies));
  for (int cy = 0; cy < copies; ++cy)
    for (int cx = 0; cx < copies; ++cx)
      for (std::size_t i = 0; i < in.size(); ++i) {
        const Vec3 x = box.wrap(in.position[i]);
        out.particles.add({x[0] + cx * lx, x[1] + cy * ly, x[2]}, in.radius[i], compressed.density, in.layer[i], in.frozen[i] != 0);
      }
  return out;
}

Packing cut_into_slabs(Packing compressed, const Config& config) {
  const RandomPackingSize size = random_packing_size(config);
  const double t = layer_spacing(config);
  const int layers = config.packing.layers;
  Box& box = compressed.box;
  const double height = box.length(2), frozen = size.frozen_thickness;
  if (height < layers * t + 2.0 * frozen)
    throw Error(fmt::format("random packing: the compressed box is {:.4g} m high, less than packing.layers x slab thickness + two frozen "
                            "slabs of 2 d_max = {:.4g} m (compressed beyond a volume fraction of 0.74?); lower packing.target_pressure",
                            height, layers * t + 2.0 * frozen));
  const double z0 = box.lo[2] + frozen;  // the mobile region starts here
  Particles& in = compressed.particles;
  std::vector<std::int32_t> layer(in.size());
  for (std::size_t i = 0; i < in.size(); ++i) {
    Vec3 x = box.wrap(in.position[i]);
    x[2] -= z0;
    in.position[i] = x;
    layer[i] = x[2] < 0.0 ? -1 : std::min(layers, static_cast<int>(std::floor(x[2] / t)));
  }
  const std::vector<std::size_t> order = row_order(in.position, layer, box.lo[1], t);

  Packing out;
  out.density = compressed.density;
  out.layers = layers;
  out.layer_spacing = t;
  out.shared_slabs = true;
  out.box.lo = {box.lo[0], box.lo[1], -frozen};
  out.box.hi = {box.hi[0], box.hi[1], height - frozen};
  out.box.periodic = {true, true, false};
  out.particles.reserve(in.size());
  for (const std::size_t i : order) {
    const bool boundary = layer[i] < 0 || layer[i] >= layers;
    out.particles.add(in.position[i], in.radius[i], compressed.density, layer[i], boundary);
  }
  for (int k = 0; k < layers; ++k)
    if (std::find(layer.begin(), layer.end(), k) == layer.end())
      throw Error(fmt::format("random packing: slab {} holds no sphere; use a thicker probe.slab_thickness (0: the mean diameter)", k));
  return out;
}

std::vector<std::size_t> row_order(std::span<const Vec3> position, std::span<const std::int32_t> layer, double y0, double t,
                                   const std::uint32_t* count) {
  const std::size_t n = position.size();
  std::vector<std::int64_t> row(n);
  for (std::size_t i = 0; i < n; ++i) row[i] = static_cast<std::int64_t>(std::floor((position[i][1] - y0) / t));
  std::vector<std::size_t> order(n);
  std::iota(order.begin(), order.end(), std::size_t{0});
  std::stable_sort(order.begin(), order.end(), [&](std::size_t a, std::size_t b) {
    if (layer[a] != layer[b]) return layer[a] < layer[b];
    if (row[a] != row[b]) return row[a] < row[b];
    if (count && count[a] != count[b]) return count[a] > count[b];
    return position[a][0] < position[b][0];
  });
  return order;
}

}  // namespace granwave
