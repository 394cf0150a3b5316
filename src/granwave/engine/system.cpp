#include "granwave/engine/system.hpp"

#include "granwave/engine/force_pass.hpp"

namespace granwave {

void prepare_forces(System& system, double dt, ForceSample* sample, bool snapshot) {
  system.rebuild_neighbours();
  compute_forces(system, dt, 0.0, sample);
  if (snapshot) collect_contacts(system);
}

}  // namespace granwave
