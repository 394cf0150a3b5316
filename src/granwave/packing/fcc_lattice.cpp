#include "granwave/packing/fcc_lattice.hpp"

#include <fmt/format.h>

#include "granwave/core/error.hpp"

namespace granwave {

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

  const bool boundary = !spec.periodic_z && spec.frozen_ends;
  const int first = boundary ? -1 : 0;
  const int last = boundary ? spec.nz : spec.nz - 1;
  const std::size_t count = static_cast<std::size_t>(spec.nx) * spec.ny * (last - first + 1);
  auto& particles = packing.particles;
  particles.reserve(count);
  for (int k = first; k <= last; ++k) {
    const double shift = ((k % 2 + 2) % 2) * 0.5 * l;
    const bool frozen = k < 0 || k >= spec.nz;
    for (int iy = 0; iy < spec.ny; ++iy) {
      for (int ix = 0; ix < spec.nx; ++ix) {
        const Vec3 p{(ix + 0.25) * l + shift, (iy + 0.25) * l + shift, (k + 0.5) * d};
        particles.add(p, spec.radius, spec.density, k, frozen);
      }
    }
  }

  Box& box = packing.box;
  box.lo = {0.0, 0.0, spec.periodic_z ? 0.0 : (first - 0.5) * d};
  box.hi = {spec.nx * l, spec.ny * l, spec.periodic_z ? spec.nz * d : (last + 1.5) * d};
  box.periodic = {true, true, spec.periodic_z};
  return packing;
}

}  // namespace granwave
