#include "granwave/probe/contact_network.hpp"

#include "granwave/engine/pair_walk.hpp"

namespace granwave {

namespace {

// Calls visit(a, b, branch a -> b) for every touching pair a < b of the neighbour list.
template <class Visit>
void for_each_contact(const System& system, Visit&& visit) {
  for_each_listed_pair(system, [&](const ListedPair& pair) {
    if (pair.overlap <= 0.0) return;
    visit(pair.a, pair.b, -1.0 * pair.separation);
  });
}

}  // namespace

ContactNetwork extract_contact_network(const System& system, double volume) {
  ContactNetwork network;
  const auto& p = system.particles;
  network.stiffness = system.law.normal.stiffness;
  network.volume = volume;
  for (std::size_t i = 0; i < p.size(); ++i)
    if (!p.frozen[i]) network.mass += p.mass[i];
  for_each_contact(system, [&](std::uint32_t a, std::uint32_t b, const Vec3& branch) {
    const int mobile = (p.frozen[a] ? 0 : 1) + (p.frozen[b] ? 0 : 1);
    if (mobile == 0) return;
    network.branch.push_back(branch);
    network.weight.push_back(mobile == 2 ? 1.0 : 0.5);
  });
  return network;
}

double coordination_number(const System& system) {
  const auto& p = system.particles;
  long total = 0, mobile = 0;
  for_each_contact(system, [&](std::uint32_t a, std::uint32_t b, const Vec3&) {
    total += (p.frozen[a] ? 0 : 1) + (p.frozen[b] ? 0 : 1);
  });
  for (std::size_t i = 0; i < p.size(); ++i) mobile += p.frozen[i] ? 0 : 1;
  return mobile ? static_cast<double>(total) / mobile : 0.0;
}

}  // namespace granwave
