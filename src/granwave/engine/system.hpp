#pragma once
// The state that evolves together during a run: the spheres, the box, the contact law and the
// contact list with the neighbour search that maintains it. A plain aggregate: the functions
// that act on it (integrator, relaxation, probes) live in their own files.
#include "granwave/contact/contact_law.hpp"
#include "granwave/contact/contact_list.hpp"
#include "granwave/core/box.hpp"
#include "granwave/core/particles.hpp"
#include "granwave/engine/neighbour_list.hpp"

namespace granwave {

struct System {
  Particles particles;
  Box box;
  ContactLaw law;
  ContactList contacts;
  NeighbourList neighbours{0.0};
};

// Builds the neighbour list and computes the forces of the present configuration.
void prepare_forces(System& system, double dt);

}  // namespace granwave
