#include "granwave/packing/packing_file.hpp"

#include <cmath>
#include <fmt/format.h>

#include "granwave/core/error.hpp"
#include "granwave/core/version.hpp"
#include "granwave/io/atomic_file.hpp"
#include "granwave/io/hdf5_util.hpp"

namespace granwave {

void save_packing(const std::filesystem::path& path, const Packing& packing, const PackingInfo& info) {
  H5::Exception::dontPrint();
  AtomicOutput out(path);
  try {
    H5::H5File file(out.temporary().string(), H5F_ACC_TRUNC);
    h5::attribute(file, "format", std::string("granwave-packing"));
    h5::attribute(file, "format_version", static_cast<std::int64_t>(kResultsFormatVersion));
    h5::attribute(file, "granwave_version", std::string(kVersion));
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
    h5::write_checksum(file);  // last: covers everything above
    file.close();
  } catch (const H5::Exception& e) {
    throw Error(fmt::format("{}: writing the packing failed ({}); is the folder writable and the disk not full?", path.string(), e.getDetailMsg()));
  }
  out.commit();
}

Packing load_packing(const std::filesystem::path& path, PackingInfo* info) {
  const std::string name = path.string();
  H5::H5File file = h5::open_checked(name, "granwave-packing");
  Packing packing;
  try {
    packing.layers = static_cast<int>(h5::read_int_attribute(file, "layers", name));
    packing.layer_spacing = h5::read_double_attribute(file, "layer_spacing", name);
    packing.density = h5::read_double_attribute(file, "density", name);
    if (info) {
      info->config_toml = h5::read_string_attribute(file, "config", name);
      info->stiffness = h5::read_double_attribute(file, "stiffness", name);
      info->relaxed = h5::read_int_attribute(file, "relaxed", name) != 0;
      info->relaxation_steps = h5::read_int_attribute(file, "relaxation_steps", name);
      info->residual_ratio = h5::read_double_attribute(file, "residual_ratio", name);
      info->kinetic_ratio = h5::read_double_attribute(file, "kinetic_ratio", name);
      info->coordination_number = h5::read_double_attribute(file, "coordination_number", name);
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
  } catch (const H5::Exception& e) {
    const std::string inner = h5::hdf5_error_detail();
    throw Error(fmt::format("{}: reading the packing failed ({}); the file is truncated or corrupted; {}", name,
                            inner.empty() ? e.getDetailMsg() : inner, h5::remedy("granwave-packing")));
  }
  return packing;
}

}  // namespace granwave
