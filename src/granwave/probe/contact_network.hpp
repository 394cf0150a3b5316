#pragma once
// The contact network of a packing, as plain arrays for the continuum theory (analysis/):
// one entry per contact with positive overlap that touches a mobile particle.
//   weight = 1 when both particles are mobile, 1/2 for a contact with a frozen boundary
//   particle (the formula sums over mobile particles p and their contacts c, so such a contact
//   is counted from one side only).
#include <cstdint>
#include <vector>

#include "granwave/core/vec3.hpp"
#include "granwave/engine/system.hpp"

namespace granwave {

struct ContactNetwork {
  std::vector<Vec3> branch;     // centre-to-centre vector [m]
  std::vector<double> weight;   // 1 or 1/2 (see above)
  double stiffness = 0.0;       // k [N/m]: the normal stiffness of every contact, where uniform
  // Per contact, where the law's stiffness depends on the pair or a tangential spring acts
  // (empty otherwise: `stiffness` for all, no tangential spring): the tangent stiffnesses
  // dF_n/ddelta and k_t of each contact's present overlap [N/m].
  std::vector<double> normal_stiffness, tangential_stiffness;
  // Connectivity, for the relaxed moduli (analysis/relaxed_moduli.hpp): per contact its two
  // particles (indices into the packing; branch = x_second - x_first, minimum image), its normal
  // force F > 0 [N] and the distances from each centre to the contact point, r - overlap / 2 [m];
  // per particle of the packing, 1 where frozen. Empty for results files of earlier releases.
  std::vector<std::uint32_t> first, second;
  std::vector<double> force, arm_first, arm_second;
  std::vector<std::uint8_t> frozen;
  double volume = 0.0;          // volume the mobile particles fill, Lx * Ly * layers * d [m^3]
  double mass = 0.0;            // total mass of the mobile particles [kg]
};

// From the neighbour list and the present positions (no contact snapshot needed).
ContactNetwork extract_contact_network(const System& system, double volume);

// Mean number of contacts (overlap > 0) per mobile particle, over all mobile particles
// (rattlers included), from the neighbour list: no contact snapshot needed.
double coordination_number(const System& system);

// (The mean contact force from the neighbour list: engine/pair_walk.hpp.)

}  // namespace granwave
