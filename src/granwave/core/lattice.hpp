#pragma once
// The one home of the geometry of granwave's lattice, the FCC packing of square x-y layers
// (packing/fcc_lattice.hpp builds it): spheres of radius a0 whose contacts overlap by delta sit
// at centre distance, the branch length, l = 2 a0 - delta, and the layers lie d = l / sqrt(2)
// apart. Every other file calls these; none writes the formulas out again.
#include <numbers>

namespace granwave {

// l = 2 a0 - delta [m], for a radius a0 and an overlap delta [m].
inline double lattice_branch_length(double radius, double overlap) { return 2.0 * radius - overlap; }
// d = l / sqrt(2) [m].
inline double lattice_layer_spacing(double radius, double overlap) {
  return lattice_branch_length(radius, overlap) / std::numbers::sqrt2;
}

}  // namespace granwave
