#pragma once
// Random dense packings (packing.kind = "random"), made in two steps around the compression of
// engine/compression.hpp:
//
//   random_gas      N spheres (random_packing_size, io/config.hpp) with radii drawn from the case's
//                   size distribution (core/size_distribution.hpp; generator mt19937_64 seeded by
//                   packing.seed), placed by random sequential addition without overlap, largest
//                   first, in a box periodic along x, y and z at a volume fraction of 0.30 (its
//                   sides in the proportions of random_packing_size's box). All mobile, layer 0.
//   cut_into_slabs  the compressed packing made a wave packing: z bounded, the centres shifted so
//                   that the mobile region starts at z = 0; a sphere whose centre lies in
//                   [k t, (k + 1) t) (t: layer_spacing, the slab thickness) is in slab k for
//                   k = 0 .. layers - 1 (its stress is shared among the slabs it overlaps:
//                   Packing::shared_slabs, core/layers.hpp); those below 0 (a frozen slab of at least 2 d_max) are in
//                   layer -1 and those above (at least 2 d_max, more where the box allows) in layer
//                   `layers`, both frozen. A contact reaches at most d_max, so no mobile sphere
//                   touches anything across the cut z boundary: the mobile spheres stay in the
//                   static equilibrium the compression left them in. The spheres are ordered by
//                   layer, in a layer by rows of width t along y, in a row by x (row_order).
//
//   tile_across     (packing.copies > 1) the compressed box, periodic along x and y, repeated
//                   copies x copies times across them: each copy's spheres touch the next copy's
//                   as they touched their own periodic images, so the tiling is as static as the
//                   box. Copy-major order (copy (0, 0) first).
#include <cstddef>
#include <cstdint>
#include <span>
#include <vector>

#include "granwave/core/vec3.hpp"
#include "granwave/packing/packing.hpp"

namespace granwave {

struct Config;

Packing random_gas(const Config& config);
Packing tile_across(Packing compressed, int copies);
// Throws Error when the compressed box is too short for `layers` slabs and the two frozen slabs.
Packing cut_into_slabs(Packing compressed, const Config& config);

// The storage order of a random packing's spheres (indices into position and layer): by layer,
// in a layer by rows of width t along y counted from y0, in a row by `count` (most first) when
// given, then by x. Spheres near in space are then near in memory (the force pass's neighbours
// stay in cache, its blocks of consecutive spheres are patches of a slab), and with the neighbour
// counts of the force pass's list its groups of eight spheres have like counts (each lane goes
// through as many slots as the eight's largest count). cut_into_slabs orders without counts;
// relax_case, once the relaxation has listed the neighbours, with them.
std::vector<std::size_t> row_order(std::span<const Vec3> position, std::span<const std::int32_t> layer, double y0, double t,
                                   const std::uint32_t* count = nullptr);

}  // namespace granwave
