#pragma once
// Layers along z: the unit in which wave signals are recorded.
//
// Layer (slab) k spans k d <= z < (k + 1) d. A lattice's spheres each belong to their layer
// whole. In a random packing (slab_thickness > 0) a sphere that crosses a slab boundary gives
// each slab it overlaps its share of its Love-Weber stress sum: the fraction of its volume inside
// the slab, from the spherical cap below a plane at height u r above the centre,
//   V_below(u) / V = (u + 1)^2 (2 - u) / 4,   -1 <= u <= 1,
// so the shares of a sphere inside the recorded slabs add up to 1.
#include <algorithm>

namespace granwave {

struct LayerGeometry {
  int layers = 0;         // mobile layers 0 .. layers-1
  double volume = 0.0;    // volume of one layer, Lx * Ly * d [m^3]
  double slab_thickness = 0.0;  // d when stresses are shared among the slabs a sphere overlaps; 0: each sphere in its layer
};

// The slabs on either side of a sphere's own that its share may reach: a sphere of radius
// r <= 2 d centred in its slab overlaps at most the two next slabs on each side (a random
// packing's slabs are at least a quarter of the largest diameter thick, io/config.cpp). (A
// centre that the wave moves out of its slab by u could reach one slab further, by a cap of
// relative volume ~ (u / r)^2, ~1e-18: left out.)
inline constexpr int kShareReach = 2;
inline constexpr int kShareSlots = 2 * kShareReach + 1;

// The fraction of a sphere's volume below the plane at height u r above its centre.
inline double volume_fraction_below(double u) {
  u = std::clamp(u, -1.0, 1.0);
  return 0.25 * (u + 1.0) * (u + 1.0) * (2.0 - u);
}

// shares[j], j = 0 .. kShareSlots-1: the fraction of the sphere (centre height z, radius r) in
// slab layer + j - kShareReach, slabs of thickness d.
inline void slab_shares(double z, double r, int layer, double d, double* shares) {
  double below = volume_fraction_below(((layer - kShareReach) * d - z) / r);
  for (int j = 0; j < kShareSlots; ++j) {
    const double top = volume_fraction_below(((layer - kShareReach + j + 1) * d - z) / r);
    shares[j] = top - below;
    below = top;
  }
}

}  // namespace granwave
