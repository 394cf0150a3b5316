#pragma once
// From a case's configuration to the objects of the engine: lattice, radii, system.
#include "granwave/core/progress.hpp"
#include "granwave/engine/compression.hpp"
#include "granwave/engine/relaxation.hpp"
#include "granwave/engine/system.hpp"
#include "granwave/io/config.hpp"
#include "granwave/packing/fcc_lattice.hpp"
#include "granwave/probe/layer_probes.hpp"

namespace granwave {

LatticeSpec lattice_spec(const Config& config);
// The lattice with the configured polydispersity, not yet relaxed; for packing.kind = "random",
// the gas compressed to its target (frictionless: the law's normal spring alone) and cut into
// slabs (packing/random_packing.hpp), at static equilibrium. `compression`: where given, the
// compression's report (a lattice: left as it is).
Packing build_packing(const Config& config, Progress* progress = nullptr, CompressionReport* compression = nullptr);
// A system holding the packing's particles and box, with the configured law and skin.
System make_system(Packing packing, const Config& config);
// FIRE's tolerances, step bound and initial step from the case's [relaxation] section.
RelaxationSettings relaxation_settings(const Config& config);
// Mobile layers and the volume of one layer.
LayerGeometry layer_geometry(const Packing& packing);

}  // namespace granwave
