#pragma once
// The pairs of the neighbour list outside the force pass: one walk for every reader that needs
// them one by one (the contact snapshot, the contact network, the mean contact force), so that
// all of them see the same pairs in the same order with the same arithmetic.
//
// Each listed pair is visited once, from its lower index a (b > a), in list order: a ascending,
// then a's neighbours by slot. The contact force is the snapshot's: normal spring and damping
// along the normal, and, when the tangential history is current, the tangential spring -k_t xi.
#include <cstddef>
#include <cstdint>

#include "granwave/core/sphere.hpp"
#include "granwave/core/vec3.hpp"
#include "granwave/engine/system.hpp"

namespace granwave {

struct ListedPair {
  std::uint32_t a = 0, b = 0;  // a < b
  std::size_t entry = 0;       // slot * stride + a: its neighbour-list (and tangential-history) entry
  Vec3 image{};                // periodic image offset of b as seen from a [m]
  Vec3 separation{};           // x_a - (x_b + image), from b to a [m]
  double distance = 0.0;       // |separation| [m]
  double overlap = 0.0;        // r_a + r_b - distance [m]; > 0: in contact
  Vec3 normal{};               // separation / distance, from b to a
};

// Calls visit(const ListedPair&) for every listed pair, touching or not.
template <class Visit>
void for_each_listed_pair(const System& system, Visit&& visit) {
  const auto& p = system.particles;
  const auto& list = system.neighbours;
  const auto& neighbour = list.indices();
  const std::size_t stride = list.stride();
  for (std::uint32_t a = 0; a < list.counts().size(); ++a) {
    for (std::uint32_t slot = 0; slot < list.count(a); ++slot) {
      ListedPair pair;
      pair.entry = slot * stride + a;
      pair.b = neighbour[pair.entry];
      if (pair.b < a) continue;
      pair.a = a;
      pair.image = system.box.image_offset(p.position[a], p.position[pair.b]);
      pair.separation = p.position[a] - (p.position[pair.b] + pair.image);
      pair.distance = norm(pair.separation);
      pair.overlap = p.radius[a] + p.radius[pair.b] - pair.distance;
      pair.normal = (1.0 / pair.distance) * pair.separation;
      visit(pair);
    }
  }
}

// Whether the contact force includes the tangential spring: a tangential law whose history
// matches the present neighbour list.
inline bool tangential_history_current(const System& system) {
  return system.law.has_tangential() && system.tangential_history.size() == system.neighbours.entries();
}

// The contact force on a from b of a pair in contact (overlap > 0) [N], as the snapshot records
// it; `tangential`: tangential_history_current(system).
inline Vec3 contact_force(const System& system, const ListedPair& pair, bool tangential) {
  const ContactLaw& law = system.law;
  const auto& p = system.particles;
  ContactPair contact;
  contact.overlap = pair.overlap;
  contact.effective_radius = reduced(p.radius[pair.a], p.radius[pair.b]);
  contact.effective_mass = reduced(p.mass[pair.a], p.mass[pair.b]);
  double fn = law.normal_force(contact);
  if (law.damped())
    fn += dashpot_force(law.damping_coefficient(contact), dot(p.velocity[pair.a] - p.velocity[pair.b], pair.normal));
  Vec3 f = fn * pair.normal;
  if (tangential) f += -law.tangential_stiffness(contact) * system.tangential_history[pair.entry];
  return f;
}

// Mean magnitude of the normal force over the contacts that touch a mobile particle [N], from
// the neighbour list (the same number as mean_contact_force of a contact snapshot,
// probe/layer_probes.hpp, without the snapshot's memory).
double mean_contact_force(const System& system);

}  // namespace granwave
