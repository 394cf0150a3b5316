#include "granwave/study/case_setup.hpp"

#ifdef __GLIBC__
#include <malloc.h>
#endif

#include "granwave/packing/polydispersity.hpp"

namespace granwave {

LatticeSpec lattice_spec(const Config& c) { return lattice_spec(c.packing); }

Packing build_packing(const Config& c) {
  Packing packing = build_fcc_square_layers(lattice_spec(c));
  assign_uniform_radii(packing, c.packing.radius, c.packing.half_width(), static_cast<std::uint64_t>(c.packing.seed));
  return packing;
}

System make_system(Packing packing, const Config& c) {
  System system;
  system.particles = std::move(packing.particles);
  system.box = packing.box;
  system.law = contact_law(c);
  if (!system.law.makes_torques()) {
    const std::size_t freed = 56 * system.particles.size();
    system.particles.drop_rotations();  // nothing exerts a torque
#ifdef __GLIBC__
    // Large packings: give the freed pages back now (and those of the packing file's read
    // buffers), before the neighbour list is allocated; otherwise they stay in the process's
    // peak memory. Small ones keep them: pages handed back are faulted in again later, at a
    // few microseconds each in a virtual machine.
    if (freed > (std::size_t{16} << 20)) malloc_trim(0);
#endif
  }
  system.neighbours = NeighbourList(c.neighbours.skin * c.packing.radius);
  return system;
}

LayerGeometry layer_geometry(const Packing& packing) {
  LayerGeometry g;
  g.layers = packing.layers;
  g.volume = packing.box.length(0) * packing.box.length(1) * packing.layer_spacing;
  return g;
}

}  // namespace granwave
