#pragma once
// A packing: the spheres, the box that holds them and their layers, as every builder in
// packing/ makes it (fcc_lattice.hpp), polydispersity.hpp changes it and packing_file.hpp stores it.
#include "granwave/core/box.hpp"
#include "granwave/core/particles.hpp"

namespace granwave {

struct Packing {
  Particles particles;
  Box box;
  int layers = 0;            // mobile layers, indexed 0 .. layers-1
  double layer_spacing = 0;  // d [m]
  double density = 0;        // particle density [kg/m^3]
  // A random packing's slabs: each sphere's stress is shared among the slabs it overlaps
  // (core/layers.hpp); a lattice's spheres each count in their layer whole.
  bool shared_slabs = false;
};

}  // namespace granwave
