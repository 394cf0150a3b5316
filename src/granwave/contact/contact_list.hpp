#pragma once
// A snapshot of the pairs and what the contact law makes of them, for probes and analysis
// (stress at rest, coordination, the contact network, fabric): pairs (i, j), i < j, within the
// neighbour-list reach, each with the periodic image offset added to x_j, the overlap, centre
// distance, unit normal (from j to i), the force on i (j gets its opposite) and, with a
// tangential law, the spring history and the moment n x f_t. A pair is a contact while
// overlap > 0. It is made by collect_contacts (engine/force_pass.hpp), not during time stepping.
#include <cstdint>
#include <vector>

#include "granwave/core/vec3.hpp"

namespace granwave {

struct ContactList {
  std::vector<std::uint32_t> i, j;
  std::vector<Vec3> image;        // periodic offset added to x_j
  std::vector<double> overlap;    // [m], <= 0: not touching
  std::vector<double> distance;   // centre-to-centre |x_i - x_j| [m]
  std::vector<Vec3> normal;       // unit vector from j to i
  std::vector<Vec3> force;        // force on i [N]
  std::vector<Vec3> history;      // tangential spring history of i against j [m] (tangential law only)
  std::vector<Vec3> rolling_history;  // rolling spring history [m] (rolling law only)

  std::size_t size() const { return i.size(); }

  // Lever arm from the centre of a sphere of radius r to the contact point of pair k: the two
  // arms add up to the centre distance, so the pair's forces act at one point.
  double lever_arm(double r, std::size_t k) const { return r - 0.5 * overlap[k]; }

  // Branch vector from i to j: centre-to-centre, length = distance.
  Vec3 branch(std::size_t k) const { return -distance[k] * normal[k]; }
};

}  // namespace granwave
