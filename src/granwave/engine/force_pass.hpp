#pragma once
// The force pass: every particle sums the forces of its neighbours (full list, canonical
// order) and, when asked, applies the closing half kick of velocity Verlet at once (fused).
// At sampling steps it also sums, per layer, the Love-Weber stress (compression positive) and
// the elastic energy, from the same pair evaluations: recording costs no extra pass over pairs.
#include <vector>

#include "granwave/core/layers.hpp"
#include "granwave/engine/system.hpp"

namespace granwave {

struct ForceSample {
  LayerGeometry geometry;            // which layers, and the volume of one
  std::vector<double> layer_stress;  // [layers][9] row-major [Pa], written by the pass
  std::vector<double> layer_elastic;  // [layers + 2]: per layer -1 .. layers (boundary layers at the ends) [J]
  double elastic_energy = 0.0;       // normal + tangential springs [J]: the sum of layer_elastic in order
  std::vector<double> block_values;  // scratch: per block 9 stress sums + energy
};

// dt: the step over which the tangential history advances. half_kick: if > 0, v += half_kick
// F/m (and omega) right after each particle's force is known. sample: if given, also fill it.
void compute_forces(System& system, double dt, double half_kick = 0.0, ForceSample* sample = nullptr);

// For laws whose forces do not depend on velocities: the force pass with this step's closing
// half kick and the next step's opening half kick (v += half_kick F/m, twice: the same
// arithmetic as the two kicks apart), without storing F (force is left stale). Returns false
// and does nothing for other laws.
bool compute_forces_kicking_twice(System& system, double half_kick, ForceSample* sample = nullptr);

// Fills system.contacts from the present positions and neighbour list (serial; for probes).
void collect_contacts(System& system);

}  // namespace granwave
