#pragma once
// FCC packings built from square x-y layers stacked along z.
//
// In a layer, spheres sit on a square grid of spacing l; each next layer is shifted by (l/2, l/2)
// and lies d = l/sqrt(2) higher, so that every sphere touches 4 neighbours in its own layer and
// 4 in each neighbouring layer (coordination 12) at centre distance l. With l = 2 a0 - delta
// every contact of the monodisperse packing overlaps by exactly delta.
//
// Along z the packing is bounded by one frozen layer at each end (layers -1 and nz): they are
// part of the lattice, hold the pre-compression, and are not counted among the nz layers. With
// periodic_z (tests only; nz must be even) there are no boundary layers.
#include <cstdint>

#include "granwave/core/lattice.hpp"
#include "granwave/packing/packing.hpp"

namespace granwave {

struct PackingConfig;

struct LatticeSpec {
  int nx = 4, ny = 4, nz = 200;  // spheres per layer along x, y; number of layers
  double radius = 1e-3;          // a0 [m]
  double overlap = 1e-6;         // delta [m]
  double density = 2000.0;       // particle density [kg/m^3]
  bool periodic_z = false;       // true: periodic along z, no boundary layers
  bool frozen_ends = true;       // false: no boundary layers (free ends; the packing expands)

  double spacing() const { return lattice_branch_length(radius, overlap); }        // l
  double layer_spacing() const { return lattice_layer_spacing(radius, overlap); }  // d = l / sqrt(2)
  bool boundary_layers() const { return !periodic_z && frozen_ends; }  // layers -1 and nz, frozen
  int first_layer() const { return boundary_layers() ? -1 : 0; }
  int last_layer() const { return boundary_layers() ? nz : nz - 1; }
  // The height of layer k's centres in the ideal lattice, (k + 1/2) d [m].
  double layer_height(int k) const { return (k + 0.5) * layer_spacing(); }
};

// The lattice of a case's [packing] section (boundary_z: periodic, frozen_layers or free).
LatticeSpec lattice_spec(const PackingConfig& packing);

// The box of the lattice: periodic along x and y (nx l by ny l); along z half a layer spacing
// beyond the first and last layer, or nz d and periodic with periodic_z.
Box fcc_square_layers_box(const LatticeSpec& spec);

// The lattice at its ideal positions, every sphere of radius a0, all at rest.
Packing build_fcc_square_layers(const LatticeSpec& spec);

}  // namespace granwave
