#include "granwave/packing/packing_file.hpp"

#include <algorithm>
#include <array>
#include <cmath>
#include <fmt/format.h>
#include <numeric>

#include "granwave/core/error.hpp"
#include "granwave/core/lattice.hpp"
#include "granwave/core/version.hpp"
#include "granwave/io/atomic_file.hpp"
#include "granwave/io/config.hpp"
#include "granwave/io/hdf5_util.hpp"

namespace granwave {

namespace {

const char* kPackingFormat = "granwave-packing";

bool close_to(double a, double b, double relative) { return std::abs(a - b) <= relative * std::max(std::abs(a), std::abs(b)); }

std::string where(const Packing& p, std::size_t i) {
  const Vec3& x = p.particles.position[i];
  return fmt::format("particle {} (layer {}, at ({:.6g}, {:.6g}, {:.6g}) m)", i, p.particles.layer[i], x.x, x.y, x.z);
}

}  // namespace

// The packing's content against the case in its `config` attribute, so that a packing whose
// checksum was deleted or recomputed after a change still cannot run with wrong physics. The
// limits (docs/hdf5-layout.md):
//   - attributes: layers, density, layer_spacing = (2 a0 - delta)/sqrt(2) (relative 1e-9) as the
//     case says; box periodic along x and y, along z only for boundary_z = "periodic";
//   - particles: nx*ny in each layer (-1 .. layers for frozen_layers, else 0 .. layers-1), frozen
//     exactly in the boundary layers; radii within [a0 - da, a0 + da] (relative 1e-9 of a0);
//     centres inside the box within a0 (along periodic axes too: the wrapped range);
//   - no two spheres overlap by more than 10 delta + 2 da (a lattice contact has at most
//     delta + 2 da; relaxation reduces it) or have centres closer than half their radii's sum.
Config validate_packing(const Packing& packing, const std::string& config_toml, const std::string& name) {
  const std::string advice =
      fmt::format("the packing was changed after granwave wrote it and would run with wrong physics; {}", h5::remedy(kPackingFormat));
  Config config;
  try {
    config = parse_config(config_toml, name + " (its config attribute)");
  } catch (const Error& e) {
    throw Error(fmt::format("{}: its config attribute is not a valid case ({}); {}", name, e.what(), advice));
  }
  validate_packing(packing, config, name, advice);
  return config;
}

void validate_packing(const Packing& packing, const Config& config, const std::string& name, const std::string& advice) {
  auto refuse = [&](const std::string& what) { throw Error(fmt::format("{}: {}; {}", name, what, advice)); };
  const PackingConfig& c = config.packing;
  const bool random = c.random();
  const SizeDistribution sizes = size_distribution(config);
  const double a0 = c.radius, delta = c.overlap(), da = c.half_width();
  // the radii the case allows, and the largest overlap a packing of it can have: a lattice contact
  // has at most delta + 2 da (10 x that); a random packing's typical overlap times 100
  const double r_lo = random ? sizes.smallest() : a0 - da, r_hi = random ? sizes.largest() : a0 + da;
  if (packing.layers != c.layers)
    refuse(fmt::format("attribute layers = {}, but its case has packing.layers = {}", packing.layers, c.layers));
  if (!close_to(packing.density, c.density, 1e-12))
    refuse(fmt::format("attribute density = {} kg/m^3, but its case has packing.density = {} kg/m^3", packing.density, c.density));
  const double spacing = layer_spacing(config);
  if (!close_to(packing.layer_spacing, spacing, 1e-9))
    refuse(fmt::format("attribute layer_spacing = {} m, but its case gives {} = {} m", packing.layer_spacing,
                       random ? "the slab thickness" : "(2 a0 - delta)/sqrt(2)", spacing));
  const bool periodic_z = c.boundary_z == "periodic", frozen_ends = c.boundary_z == "frozen_layers";
  const Box& box = packing.box;
  if (!box.periodic[0] || !box.periodic[1] || box.periodic[2] != periodic_z)
    refuse(fmt::format("box/periodic = ({}, {}, {}), but its case (boundary_z = \"{}\") is periodic along x and y{}",
                       int(box.periodic[0]), int(box.periodic[1]), int(box.periodic[2]), c.boundary_z,
                       periodic_z ? " and z" : " only"));
  for (int a = 0; a < 3; ++a)
    if (!std::isfinite(box.lo[a]) || !std::isfinite(box.hi[a]) || !(box.hi[a] > box.lo[a]))
      refuse(fmt::format("the box is empty or not finite along axis {} (lo {}, hi {})", "xyz"[a], box.lo[a], box.hi[a]));

  const auto& p = packing.particles;
  const std::size_t n = p.size();
  const int first = frozen_ends ? -1 : 0, last = frozen_ends ? c.layers : c.layers - 1;
  const std::size_t per_layer = static_cast<std::size_t>(c.nx) * static_cast<std::size_t>(c.ny);
  std::vector<std::size_t> count(static_cast<std::size_t>(last - first + 1), 0);
  for (std::size_t i = 0; i < n; ++i) {
    const int layer = p.layer[i];
    if (layer < first || layer > last)
      refuse(fmt::format("{} is in layer {}, but its case has layers {} .. {}", where(packing, i), layer, first, last));
    ++count[static_cast<std::size_t>(layer - first)];
    const bool boundary = layer < 0 || layer >= c.layers;
    if ((p.frozen[i] != 0) != boundary)
      refuse(fmt::format("{} is {}, but in its case (boundary_z = \"{}\") {}", where(packing, i),
                         p.frozen[i] ? "frozen" : "not frozen", c.boundary_z,
                         boundary ? "the boundary layers -1 and packing.layers are frozen" : "the mobile layers are not frozen"));
    if (p.radius[i] < r_lo - 1e-9 * a0 || p.radius[i] > r_hi + 1e-9 * a0)
      refuse(fmt::format("{} has radius {} m, outside the case's {} = [{}, {}] m", where(packing, i), p.radius[i],
                         random ? "size distribution" : "a0 -/+ da", r_lo, r_hi));
    if (random && layer >= 0 && layer < c.layers &&
        !(p.position[i].z >= layer * spacing - 1e-9 * spacing && p.position[i].z < (layer + 1) * spacing + 1e-9 * spacing))
      refuse(fmt::format("{} is in slab {}, but its centre lies outside it ([{}, {}) m)", where(packing, i), layer, layer * spacing,
                         (layer + 1) * spacing));
    for (int a = 0; a < 3; ++a) {
      const double x = p.position[i][a];
      if (x < box.lo[a] - a0 || x > box.hi[a] + a0)
        refuse(fmt::format("{} lies outside the box along {} ({} .. {} m)", where(packing, i), "xyz"[a], box.lo[a], box.hi[a]));
    }
  }
  for (int layer = first; layer <= last; ++layer) {
    const std::size_t k = count[static_cast<std::size_t>(layer - first)];
    if (random) {
      if (k == 0) refuse(fmt::format("slab {} holds no sphere", layer));
      continue;
    }
    if (k != per_layer)
      refuse(fmt::format("layer {} holds {} particles, but its case has nx * ny = {} x {} = {} in every layer ({} in all, "
                         "the file has {})", layer, k, c.nx, c.ny, per_layer, per_layer * count.size(), n));
  }

  // Overlaps, on a grid of cells at least one largest diameter wide.
  const double r_max = n ? *std::max_element(p.radius.begin(), p.radius.end()) : 0.0;
  const double limit = random ? 100.0 * typical_overlap(config) : 10.0 * delta + 2.0 * da;
  std::array<int, 3> cells{};
  std::array<double, 3> lo{}, width{};
  for (int a = 0; a < 3; ++a) {
    lo[a] = box.lo[a] - a0;
    const double extent = box.hi[a] - box.lo[a] + 2.0 * a0;
    cells[a] = std::clamp(static_cast<int>(extent / (2.0 * r_max)), 1, 1 << 10);
    width[a] = extent / cells[a];
  }
  // A huge box (a corrupted one) must not make a huge grid: at most about 8 cells a particle.
  while (static_cast<double>(cells[0]) * cells[1] * cells[2] > 8.0 * static_cast<double>(n) + 27.0) {
    const int a = static_cast<int>(std::max_element(cells.begin(), cells.end()) - cells.begin());
    cells[a] = std::max(1, cells[a] / 2);
    width[a] = (box.hi[a] - box.lo[a] + 2.0 * a0) / cells[a];
  }
  auto cell_of = [&](const Vec3& x, int a) { return std::clamp(static_cast<int>((x[a] - lo[a]) / width[a]), 0, cells[a] - 1); };
  const std::size_t total_cells = static_cast<std::size_t>(cells[0]) * cells[1] * cells[2];
  std::vector<std::size_t> start(total_cells + 1, 0), order(n);
  std::vector<std::size_t> cell(n);
  for (std::size_t i = 0; i < n; ++i) {
    const Vec3& x = p.position[i];
    cell[i] = (static_cast<std::size_t>(cell_of(x, 2)) * cells[1] + cell_of(x, 1)) * cells[0] + cell_of(x, 0);
    ++start[cell[i] + 1];
  }
  std::partial_sum(start.begin(), start.end(), start.begin());
  {
    std::vector<std::size_t> fill(start.begin(), start.end() - 1);
    for (std::size_t i = 0; i < n; ++i) order[fill[cell[i]]++] = i;
  }
  for (std::size_t i = 0; i < n; ++i) {
    const Vec3& xi = p.position[i];
    const int ci[3] = {cell_of(xi, 0), cell_of(xi, 1), cell_of(xi, 2)};
    // the neighbouring cells along each axis (at most 3, each once)
    int near[3][3], count_near[3] = {0, 0, 0};
    for (int a = 0; a < 3; ++a) {
      if (box.periodic[a] && cells[a] <= 3) {  // the edge cells touch through the wrap: all of them
        for (int k = 0; k < cells[a]; ++k) near[a][count_near[a]++] = k;
        continue;
      }
      for (int d = -1; d <= 1; ++d) {
        int k = ci[a] + d;
        if (box.periodic[a]) k = (k % cells[a] + cells[a]) % cells[a];
        else if (k < 0 || k >= cells[a]) continue;
        near[a][count_near[a]++] = k;
      }
    }
    for (int iz = 0; iz < count_near[2]; ++iz)
      for (int iy = 0; iy < count_near[1]; ++iy)
        for (int ix = 0; ix < count_near[0]; ++ix) {
          const int kx = near[0][ix], ky = near[1][iy], kz = near[2][iz];
          const std::size_t c_index = (static_cast<std::size_t>(kz) * cells[1] + ky) * cells[0] + kx;
          for (std::size_t s = start[c_index]; s < start[c_index + 1]; ++s) {
            const std::size_t j = order[s];
            if (j <= i) continue;
            double d2 = 0.0;
            for (int a = 0; a < 3; ++a) {
              double d = p.position[j][a] - xi[a];
              if (box.periodic[a]) d -= box.length(a) * std::round(d / box.length(a));
              d2 += d * d;
            }
            const double sum = p.radius[i] + p.radius[j], dist = std::sqrt(d2);
            if (sum - dist > limit || dist < 0.5 * sum) {
              refuse(fmt::format("{} and {} overlap by {:.4g} m (centres {:.4g} m apart), more than the {:.4g} m "
                                 "{} a packing of its case can have", where(packing, i), where(packing, j),
                                 sum - dist, dist, limit, random ? "(100 x the typical overlap)" : "(10 delta + 2 da)"));
            }
          }
        }
  }
}

void save_packing(const std::filesystem::path& path, const Packing& packing, const PackingInfo& info) {
  h5::write_file_atomically(path, "granwave-packing", [&](H5::H5File& file) {
    h5::attribute(file, "config", info.config_toml);
    h5::attribute(file, "layers", static_cast<std::int64_t>(packing.layers));
    h5::attribute(file, "layer_spacing", packing.layer_spacing);
    h5::attribute(file, "density", packing.density);
    h5::attribute(file, "stiffness", info.stiffness);
    h5::attribute(file, "relaxed", static_cast<std::int64_t>(info.relaxed));
    h5::attribute(file, "relaxation_steps", info.relaxation_steps);
    h5::attribute(file, "residual_ratio", info.residual_ratio);
    h5::attribute(file, "kinetic_ratio", info.kinetic_ratio);
    h5::attribute(file, "coordination_number", info.coordination_number);
    if (info.has_state) {
      h5::attribute(file, "pressure", info.pressure);
      h5::attribute(file, "volume_fraction", info.volume_fraction);
      h5::attribute(file, "coordination_nonrattlers", info.coordination_nonrattlers);
      h5::attribute(file, "rattler_fraction", info.rattler_fraction);
      h5::attribute(file, "rattler_threshold", info.rattler_threshold);
      h5::write(file, "fabric", std::vector<double>(info.fabric.begin(), info.fabric.end()), {3, 3});
    }
    if (info.has_compression) {
      h5::attribute(file, "compression_pressure", info.compression_pressure);
      h5::attribute(file, "compression_volume_fraction", info.compression_volume_fraction);
      h5::attribute(file, "compression_boxes", info.compression_boxes);
      h5::attribute(file, "compression_steps", info.compression_steps);
    }

    const auto& p = packing.particles;
    const hsize_t n = p.size();
    std::vector<double> position(3 * n);
    for (hsize_t i = 0; i < n; ++i)
      for (int a = 0; a < 3; ++a) position[3 * i + a] = p.position[i][a];
    h5::write(file, "position", position, {n, 3});
    h5::write(file, "radius", p.radius, {n});
    h5::write(file, "layer", p.layer, {n});
    h5::write(file, "frozen", p.frozen, {n});
    H5::Group box = file.createGroup("box");
    h5::write(box, "lo", std::vector<double>{packing.box.lo.x, packing.box.lo.y, packing.box.lo.z}, {3});
    h5::write(box, "hi", std::vector<double>{packing.box.hi.x, packing.box.hi.y, packing.box.hi.z}, {3});
    h5::write(box, "periodic", std::vector<std::uint8_t>{packing.box.periodic[0], packing.box.periodic[1], packing.box.periodic[2]}, {3});
  });
}

Packing load_packing(const std::filesystem::path& path, PackingInfo* info) {
  const std::string name = path.string();
  H5::H5File file = h5::open_checked(name, "granwave-packing");
  Packing packing;
  try {
    packing.layers = static_cast<int>(h5::read_int_attribute(file, "layers", name));
    packing.layer_spacing = h5::read_double_attribute(file, "layer_spacing", name);
    packing.density = h5::read_double_attribute(file, "density", name);
    const std::string config_toml = h5::read_string_attribute(file, "config", name);
    if (info) {
      info->config_toml = config_toml;
      info->stiffness = h5::read_double_attribute(file, "stiffness", name);
      info->relaxed = h5::read_int_attribute(file, "relaxed", name) != 0;
      info->relaxation_steps = h5::read_int_attribute(file, "relaxation_steps", name);
      info->residual_ratio = h5::read_double_attribute(file, "residual_ratio", name);
      info->kinetic_ratio = h5::read_double_attribute(file, "kinetic_ratio", name);
      info->coordination_number = h5::read_double_attribute(file, "coordination_number", name);
      info->has_state = h5::has_attribute(file, "pressure");  // (files of earlier builds: no state)
      if (info->has_state) {
        info->pressure = h5::read_double_attribute(file, "pressure", name);
        info->volume_fraction = h5::read_double_attribute(file, "volume_fraction", name);
        info->coordination_nonrattlers = h5::read_double_attribute(file, "coordination_nonrattlers", name);
        info->rattler_fraction = h5::read_double_attribute(file, "rattler_fraction", name);
        info->rattler_threshold = h5::read_int_attribute(file, "rattler_threshold", name);
        const auto fabric = h5::read_doubles(file, "fabric", name);
        if (fabric.data.size() != 9)
          throw Error(fmt::format("{}: fabric holds {} values, not 3 x 3; the file is corrupted; {}", name, fabric.data.size(),
                                  h5::remedy("granwave-packing")));
        std::copy(fabric.data.begin(), fabric.data.end(), info->fabric.begin());
      }
      info->has_compression = h5::has_attribute(file, "compression_pressure");
      if (info->has_compression) {
        info->compression_pressure = h5::read_double_attribute(file, "compression_pressure", name);
        info->compression_volume_fraction = h5::read_double_attribute(file, "compression_volume_fraction", name);
        info->compression_boxes = h5::read_int_attribute(file, "compression_boxes", name);
        info->compression_steps = h5::read_int_attribute(file, "compression_steps", name);
      }
    }
    const auto position = h5::read_doubles(file, "position", name);
    const auto radius = h5::read_doubles(file, "radius", name);
    const auto layer = h5::read_ints(file, "layer", name);
    const auto frozen = h5::read_bytes(file, "frozen", name);
    const std::size_t n = radius.data.size();
    if (position.dims.size() != 2 || position.dims[0] != n || position.dims[1] != 3 || layer.data.size() != n ||
        frozen.data.size() != n) {
      throw Error(fmt::format("{}: the particle arrays disagree in size; the file is corrupted; {}", name, h5::remedy("granwave-packing")));
    }
    H5::Group box = file.openGroup("box");
    const auto lo = h5::read_doubles(box, "lo", name), hi = h5::read_doubles(box, "hi", name);
    const auto periodic = h5::read_bytes(box, "periodic", name);
    if (lo.data.size() != 3 || hi.data.size() != 3 || periodic.data.size() != 3) {
      throw Error(fmt::format("{}: the box is malformed; the file is corrupted; {}", name, h5::remedy("granwave-packing")));
    }
    packing.box.lo = {lo.data[0], lo.data[1], lo.data[2]};
    packing.box.hi = {hi.data[0], hi.data[1], hi.data[2]};
    packing.box.periodic = {periodic.data[0] != 0, periodic.data[1] != 0, periodic.data[2] != 0};
    packing.particles.reserve(n);
    for (std::size_t i = 0; i < n; ++i) {
      if (!(radius.data[i] > 0.0) || !std::isfinite(radius.data[i]))
        throw Error(fmt::format("{}: particle {} has radius {}; the file is corrupted; {}", name, i, radius.data[i], h5::remedy("granwave-packing")));
      for (int a = 0; a < 3; ++a)
        if (!std::isfinite(position.data[3 * i + a]))
          throw Error(fmt::format("{}: particle {} has a non-finite position; the file is corrupted; {}", name, i, h5::remedy("granwave-packing")));
      if (layer.data[i] < -1 || layer.data[i] > packing.layers)
        throw Error(fmt::format("{}: particle {} is in layer {}, outside -1 .. {}; the file is corrupted; {}", name, i, layer.data[i],
                                packing.layers, h5::remedy("granwave-packing")));
      packing.particles.add({position.data[3 * i], position.data[3 * i + 1], position.data[3 * i + 2]}, radius.data[i],
                            packing.density, layer.data[i], frozen.data[i] != 0);
    }
    packing.shared_slabs = validate_packing(packing, config_toml, name).packing.random();
  } catch (const H5::Exception& e) {
    const std::string inner = h5::hdf5_error_detail();
    throw Error(fmt::format("{}: reading the packing failed ({}); the file is truncated or corrupted; {}", name,
                            inner.empty() ? e.getDetailMsg() : inner, h5::remedy("granwave-packing")));
  }
  return packing;
}

}  // namespace granwave
