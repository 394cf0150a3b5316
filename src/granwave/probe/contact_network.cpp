#include "granwave/probe/contact_network.hpp"

#include "granwave/core/sphere.hpp"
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
  const ContactLaw& law = system.law;
  const bool uniform = std::holds_alternative<LinearSpring>(law.normal) && !law.has_tangential();
  if (uniform) network.stiffness = std::get<LinearSpring>(law.normal).stiffness;
  network.volume = volume;
  network.frozen.resize(p.size());
  for (std::size_t i = 0; i < p.size(); ++i) {
    if (!p.frozen[i]) network.mass += p.mass[i];
    network.frozen[i] = p.frozen[i] ? 1 : 0;
  }
  for_each_contact(system, [&](std::uint32_t a, std::uint32_t b, const Vec3& branch) {
    const int mobile = (p.frozen[a] ? 0 : 1) + (p.frozen[b] ? 0 : 1);
    if (mobile == 0) return;
    network.branch.push_back(branch);
    network.weight.push_back(mobile == 2 ? 1.0 : 0.5);
    const double overlap = p.radius[a] + p.radius[b] - norm(branch);
    const ContactPair pair{overlap, reduced(p.radius[a], p.radius[b]), reduced(p.mass[a], p.mass[b])};
    if (!uniform) {
      network.normal_stiffness.push_back(law.normal_stiffness(pair));
      network.tangential_stiffness.push_back(law.tangential_stiffness(pair));
    }
    network.first.push_back(a);
    network.second.push_back(b);
    network.force.push_back(law.normal_force(pair));
    network.arm_first.push_back(p.radius[a] - 0.5 * overlap);
    network.arm_second.push_back(p.radius[b] - 0.5 * overlap);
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
