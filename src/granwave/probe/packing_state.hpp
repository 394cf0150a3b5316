#pragma once
// What a static packing is, from its contact network: the numbers packing.h5 and `granwave info`
// report for any packing (the lattice, a relaxed polydisperse one, an imported one).
//
//   coordination            Z = 2 N_c / N over the mobile particles, rattlers included (contacts
//                           with the frozen boundary count for their mobile side)
//   rattlers                mobile particles held by too few contacts to be part of the force
//                           network: removed one round after another, each round taking every
//                           particle left with fewer than `rattler_threshold` contacts among the
//                           particles not yet removed (frozen ones are never removed): d + 1 = 4
//                           frictionless, 2 with a tangential or rolling spring
//   coordination_nonrattlers Z over the remaining mobile particles, their contacts among themselves
//                           and with the boundary (-> 6, isostatic, for frictionless packings as
//                           the pressure falls)
//   volume_fraction         phi = (mobile spheres' volume) / V, V = Lx Ly layers d; overlaps are
//                           not subtracted
//   stress, pressure        Love-Weber, sigma_ab = (1/V) sum_c w_c F_c l_c n_a n_b (compression
//                           positive; w_c as in the contact network: 1/2 at the boundary), from the
//                           normal forces; p = trace / 3 [Pa]
//   fabric                  F_ab = sum_c w_c n_a n_b / sum_c w_c (trace 1; 1/3 of the unit tensor
//                           for an isotropic network)
#include <array>
#include <cstddef>

#include "granwave/probe/contact_network.hpp"

namespace granwave {

struct PackingState {
  std::size_t mobile = 0;      // mobile particles
  std::size_t rattlers = 0;    // of those, rattlers
  int rattler_threshold = 4;   // contacts a particle needs to stay in the network
  double coordination = 0.0;
  double coordination_nonrattlers = 0.0;
  double rattler_fraction = 0.0;  // rattlers / mobile
  double volume_fraction = 0.0;
  double pressure = 0.0;                 // [Pa]
  std::array<double, 9> stress{};        // [Pa], row-major
  std::array<double, 9> fabric{};        // row-major
};

// `density`: the particles' material density [kg/m^3] (the network holds their mass);
// `frictional`: the law has a tangential or rolling spring. Throws granwave::Error when the network
// has no connectivity (a results file of an earlier release) or no volume.
PackingState packing_state(const ContactNetwork& network, double density, bool frictional);

}  // namespace granwave
