#pragma once
// The reference study (README.md, "What the main job produces" and "The model"): four packings
// of 4 x 4 x 200 spheres, a0 = 1 mm, density 2000 kg/m^3, delta/a0 = 1e-3, k = 1e5 N/m,
// v0 = 1e-3 m/s, differing only in their polydispersity da/delta = 0, 1/2, 1, 2. configs/*.toml
// hold the same cases (a test keeps them equal).
#include <vector>

#include "granwave/io/config.hpp"

namespace granwave {

std::vector<Config> reference_cases();

}  // namespace granwave
