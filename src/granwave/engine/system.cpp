#include "granwave/engine/system.hpp"

#include "granwave/engine/force_pass.hpp"

namespace granwave {

void prepare_forces(System& system, double dt) {
  system.neighbours.build(system.particles, system.box, system.contacts);
  compute_forces(system.particles, system.law, system.contacts, dt);
}

}  // namespace granwave
