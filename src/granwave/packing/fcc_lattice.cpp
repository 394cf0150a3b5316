#include "granwave/packing/fcc_lattice.hpp"

#include <fmt/format.h>

#include "granwave/core/error.hpp"
#include "granwave/io/config.hpp"

namespace granwave {

LatticeSpec lattice_spec(const PackingConfig& c) {
  LatticeSpec s;
  s.nx = c.nx;
  s.ny = c.ny;
  s.nz = c.layers;
  s.radius = c.radius;
  s.overlap = c.overlap();
  s.density = c.density;
  s.periodic_z = c.boundary_z == "periodic";
  s.frozen_ends = c.boundary_z == "frozen_layers";
  return s;
}

Box fcc_square_layers_box(const LatticeSpec& spec) {
  const double l = spec.spacing(), d = spec.layer_spacing();
  Box box;
  box.lo = {0.0, 0.0, spec.periodic_z ? 0.0 : (spec.first_layer() - 0.5) * d};
  box.hi = {spec.nx * l, spec.ny * l, spec.periodic_z ? spec.nz * d : (spec.last_layer() + 1.5) * d};
  box.periodic = {true, true, spec.periodic_z};
  return box;
}

Packing build_fcc_square_layers(const LatticeSpec& spec) {
  if (spec.periodic_z && spec.nz % 2 != 0) {
    throw Error(fmt::format("packing.layers = {}: a packing periodic along z needs an even number of "
                            "layers (the FCC stacking repeats every two layers)", spec.nz));
  }
  const double l = spec.spacing();
  const double d = spec.layer_spacing();
  Packing packing;
  packing.layers = spec.nz;
  packing.layer_spacing = d;
  packing.density = spec.density;

  const int first = spec.first_layer();
  const int last = spec.last_layer();
  const std::size_t count = static_cast<std::size_t>(spec.nx) * spec.ny * (last - first + 1);
  auto& particles = packing.particles;
  particles.reserve(count);
  for (int k = first; k <= last; ++k) {
    const double shift = ((k % 2 + 2) % 2) * 0.5 * l;
    const bool frozen = k < 0 || k >= spec.nz;
    for (int iy = 0; iy < spec.ny; ++iy) {
      for (int ix = 0; ix < spec.nx; ++ix) {
        const Vec3 p{(ix + 0.25) * l + shift, (iy + 0.25) * l + shift, spec.layer_height(k)};
        particles.add(p, spec.radius, spec.density, k, frozen);
      }
    }
  }

  packing.box = fcc_square_layers_box(spec);
  return packing;
}

}  // namespace granwave
