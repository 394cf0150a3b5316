#pragma once
// Layers along z: the unit in which wave signals are recorded.
namespace granwave {

struct LayerGeometry {
  int layers = 0;         // mobile layers 0 .. layers-1
  double volume = 0.0;    // volume of one layer, Lx * Ly * d [m^3]
};

}  // namespace granwave
