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
//                   layer, in a layer by rows of width t along y, in a row by x.
//
//   tile_across     (packing.copies > 1) the compressed box, periodic along x and y, repeated
//                   copies x copies times across them: each copy's spheres touch the next copy's
//                   as they touched their own periodic images, so the tiling is as static as the
//                   box. Copy-major order (copy (0, 0) first).
#include "granwave/packing/packing.hpp"

namespace granwave {

struct Config;

Packing random_gas(const Config& config);
Packing tile_across(Packing compressed, int copies);
// Throws Error when the compressed box is too short for `layers` slabs and the two frozen slabs.
Packing cut_into_slabs(Packing compressed, const Config& config);

}  // namespace granwave
