#include "granwave/probe/contact_network.hpp"

#include "granwave/core/sphere.hpp"

#include <cmath>

namespace granwave {

namespace {

// Calls visit(a, b, branch a -> b) for every touching pair a < b of the neighbour list.
template <class Visit>
void for_each_contact(const System& system, Visit&& visit) {
  const auto& p = system.particles;
  const auto& nl = system.neighbours;
  for (std::uint32_t a = 0; a < nl.counts().size(); ++a) {
    for (std::uint32_t slot = 0; slot < nl.count(a); ++slot) {
      const std::uint32_t b = nl.indices()[slot * nl.stride() + a];
      if (b < a) continue;
      const Vec3 d = p.position[a] - (p.position[b] + system.box.image_offset(p.position[a], p.position[b]));
      if (norm(d) >= p.radius[a] + p.radius[b]) continue;
      visit(a, b, -1.0 * d);
    }
  }
}

}  // namespace

ContactNetwork extract_contact_network(const System& system, double volume) {
  ContactNetwork network;
  const auto& p = system.particles;
  const ContactLaw& law = system.law;
  const bool uniform = std::holds_alternative<LinearSpring>(law.normal) && !law.has_tangential();
  if (uniform) network.stiffness = std::get<LinearSpring>(law.normal).stiffness;
  network.volume = volume;
  for (std::size_t i = 0; i < p.size(); ++i)
    if (!p.frozen[i]) network.mass += p.mass[i];
  for_each_contact(system, [&](std::uint32_t a, std::uint32_t b, const Vec3& branch) {
    const int mobile = (p.frozen[a] ? 0 : 1) + (p.frozen[b] ? 0 : 1);
    if (mobile == 0) return;
    network.branch.push_back(branch);
    network.weight.push_back(mobile == 2 ? 1.0 : 0.5);
    if (!uniform) {
      const ContactPair pair{p.radius[a] + p.radius[b] - norm(branch), reduced(p.radius[a], p.radius[b]),
                             reduced(p.mass[a], p.mass[b])};
      network.normal_stiffness.push_back(law.normal_stiffness(pair));
      network.tangential_stiffness.push_back(law.tangential_stiffness(pair));
    }
  });
  return network;
}

double mean_contact_force(const System& system) {
  const auto& p = system.particles;
  const ContactLaw& law = system.law;
  const bool tangential = law.has_tangential() && system.tangential_history.size() == system.neighbours.entries();
  double sum = 0.0;
  long n = 0;
  // the same pairs, order and arithmetic as collect_contacts + mean_contact_force(particles, contacts)
  for (std::uint32_t a = 0; a < system.neighbours.counts().size(); ++a) {
    for (std::uint32_t slot = 0; slot < system.neighbours.count(a); ++slot) {
      const std::size_t e = slot * system.neighbours.stride() + a;
      const std::uint32_t b = system.neighbours.indices()[e];
      if (b < a) continue;
      const Vec3 d = p.position[a] - (p.position[b] + system.box.image_offset(p.position[a], p.position[b]));
      const double r = norm(d);
      const double overlap = p.radius[a] + p.radius[b] - r;
      if (overlap <= 0.0 || (p.frozen[a] && p.frozen[b])) continue;
      const Vec3 normal = (1.0 / r) * d;
      ContactPair pair;
      pair.overlap = overlap;
      pair.effective_radius = reduced(p.radius[a], p.radius[b]);
      pair.effective_mass = reduced(p.mass[a], p.mass[b]);
      double fn = law.normal_force(pair);
      if (law.damped()) fn += dashpot_force(law.damping_coefficient(pair), dot(p.velocity[a] - p.velocity[b], normal));
      Vec3 f = fn * normal;
      if (tangential) f += -law.tangential_stiffness(pair) * system.tangential_history[e];
      sum += std::abs(dot(f, normal));
      ++n;
    }
  }
  return n ? sum / n : 0.0;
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
