#pragma once
// Polydispersity: radii drawn uniformly from [a0 - da, a0 + da] by a seeded generator, every
// sphere (boundary layers too), the lattice positions left as they are. Masses and moments of
// inertia follow the new radii. Deterministic across platforms: the generator is mt19937_64 and
// the uniform variate is built from its bits here, not by the standard library's distribution.
#include <cstdint>

#include "granwave/packing/packing.hpp"

namespace granwave {

void assign_uniform_radii(Packing& packing, double mean_radius, double half_width, std::uint64_t seed);

}  // namespace granwave
