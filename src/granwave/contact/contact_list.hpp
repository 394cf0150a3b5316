#pragma once
// The Verlet neighbour list and what the force pass learns about each pair.
//
// Pairs (i, j), i < j, within the cut-off plus a skin, each with the periodic image offset that
// is added to x_j. Per pair, the force pass stores the overlap, the unit normal (from j to i),
// the centre distance, the force on i (j gets its opposite) and, with a tangential spring, the
// spring history and the moment n x f_t. Stress, fabric, coordination and the stiffness tensor are
// sums over this list: nothing recomputes contacts. A pair is a contact while overlap > 0.
//
// Per particle, `incident` lists the pairs it belongs to (CSR: incident_begin[p] ..
// incident_begin[p+1]); an entry is 2*pair + (1 if the particle is j). Forces are gathered
// from it in a fixed order, so the sum is the same whatever the number of threads.
#include <cstdint>
#include <vector>

#include "granwave/core/vec3.hpp"

namespace granwave {

struct ContactList {
  // pairs
  std::vector<std::uint32_t> i, j;
  std::vector<Vec3> image;  // periodic offset added to x_j
  // per pair, written by the force pass
  std::vector<double> overlap;    // [m], <= 0: not touching
  std::vector<double> distance;   // centre-to-centre |x_i - x_j| [m]
  std::vector<Vec3> normal;       // unit vector from j to i
  std::vector<Vec3> force;        // force on i [N]
  std::vector<Vec3> history;      // tangential spring history [m] (tangential law only)
  std::vector<Vec3> moment;       // n x f_t [N] (tangential law only)
  // per particle
  std::vector<std::uint32_t> incident_begin;
  std::vector<std::uint32_t> incident;

  std::size_t size() const { return i.size(); }

  // Lever arm from the centre of a sphere of radius r to the contact point of pair k: the two
  // arms add up to the centre distance, so the pair's forces act at one point.
  double lever_arm(double r, std::size_t k) const { return r - 0.5 * overlap[k]; }

  // Branch vector from i to j: centre-to-centre, length = distance.
  Vec3 branch(std::size_t k) const { return -distance[k] * normal[k]; }
};

}  // namespace granwave
