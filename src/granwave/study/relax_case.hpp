#pragma once
// Build the packing of a case and relax it to static equilibrium (FIRE, fixed box).
#include "granwave/core/progress.hpp"
#include "granwave/engine/relaxation.hpp"
#include "granwave/io/config.hpp"
#include "granwave/packing/packing_file.hpp"
#include "granwave/probe/layer_probes.hpp"

namespace granwave {

struct RelaxedCase {
  Packing packing;          // relaxed positions, at rest
  PackingInfo info;         // what the packing file records
  RelaxationReport report;
  Tensor3 stress{};         // equilibrium stress of the mobile layers [Pa]
};

// Throws Error if the relaxation does not meet its stop criterion within max_steps.
RelaxedCase relax_case(const Config& config, Progress& progress);
// The same from a given packing of the case (one imported from another program): FIRE from its
// positions. A packing already at equilibrium (within the tolerances) is returned unmoved.
RelaxedCase relax_packing(Packing packing, const Config& config, Progress& progress);

}  // namespace granwave
