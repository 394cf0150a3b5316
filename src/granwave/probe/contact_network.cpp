#include "granwave/probe/contact_network.hpp"

namespace granwave {

ContactNetwork extract_contact_network(const System& system, double volume) {
  ContactNetwork network;
  const auto& p = system.particles;
  const auto& c = system.contacts;
  network.stiffness = system.law.normal.stiffness;
  network.volume = volume;
  for (std::size_t i = 0; i < p.size(); ++i)
    if (!p.frozen[i]) network.mass += p.mass[i];
  for (std::size_t k = 0; k < c.size(); ++k) {
    if (c.overlap[k] <= 0.0) continue;
    const int mobile = (p.frozen[c.i[k]] ? 0 : 1) + (p.frozen[c.j[k]] ? 0 : 1);
    if (mobile == 0) continue;
    network.branch.push_back(c.branch(k));
    network.weight.push_back(mobile == 2 ? 1.0 : 0.5);
  }
  return network;
}

}  // namespace granwave
