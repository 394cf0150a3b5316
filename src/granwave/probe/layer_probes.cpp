#include "granwave/probe/layer_probes.hpp"

#include "granwave/core/sphere.hpp"
#include "granwave/engine/force_pass.hpp"

#include <algorithm>
#include <cmath>

namespace granwave {

namespace {

bool sampled(const Particles& particles, std::uint32_t p, int layers) {
  return !particles.frozen[p] && particles.layer[p] >= 0 && particles.layer[p] < layers;
}

}  // namespace

Tensor3 mean_layer_stress(const ForceSample& sample) {
  Tensor3 mean{};
  const int layers = sample.geometry.layers;
  for (int l = 0; l < layers; ++l)
    for (int c = 0; c < 9; ++c) mean[c] += sample.layer_stress[9 * l + c];
  for (double& s : mean) s /= layers;
  return mean;
}

double kinetic_energy(const Particles& particles) {
  double kinetic = 0.0;
  const bool rotations = particles.has_rotations();
  for (std::size_t p = 0; p < particles.size(); ++p) {
    if (particles.frozen[p]) continue;
    const double translation = 0.5 * particles.mass[p] * norm2(particles.velocity[p]);
    kinetic += rotations ? translation + 0.5 * particles.inertia(p) * norm2(particles.angular_velocity[p]) : translation;
  }
  return kinetic;
}

void layer_velocity(const Particles& particles, const LayerGeometry& geometry, std::span<double> out) {
  std::fill(out.begin(), out.end(), 0.0);
  std::vector<int> count(geometry.layers, 0);
  for (std::uint32_t p = 0; p < particles.size(); ++p) {
    if (!sampled(particles, p, geometry.layers)) continue;
    const int l = particles.layer[p];
    for (int a = 0; a < 3; ++a) out[3 * l + a] += particles.velocity[p][a];
    ++count[l];
  }
  for (int l = 0; l < geometry.layers; ++l)
    for (int a = 0; a < 3; ++a)
      if (count[l]) out[3 * l + a] /= count[l];
}

Energies energies(const Particles& particles, const ContactList& contacts, const ContactLaw& law) {
  Energies e;
  e.kinetic = kinetic_energy(particles);
  const bool tangential = law.has_tangential() && contacts.history.size() == contacts.size();
  const bool rolling = law.has_rolling() && contacts.rolling_history.size() == contacts.size();
  for (std::size_t k = 0; k < contacts.size(); ++k) {
    if (contacts.overlap[k] <= 0.0) continue;
    const double ri = particles.radius[contacts.i[k]], rj = particles.radius[contacts.j[k]];
    const ContactPair pair{contacts.overlap[k], reduced(ri, rj), 0.0};
    e.elastic += law.normal_energy(pair);
    if (tangential) e.elastic += law.tangential_energy(contacts.history[k], pair);
    if (rolling) e.elastic += law.rolling_energy(contacts.rolling_history[k]);
  }
  return e;
}

std::vector<int> contacts_per_particle(const Particles& particles, const ContactList& contacts) {
  std::vector<int> count(particles.size(), 0);
  for (std::size_t k = 0; k < contacts.size(); ++k) {
    if (contacts.overlap[k] <= 0.0) continue;
    ++count[contacts.i[k]];
    ++count[contacts.j[k]];
  }
  return count;
}

double coordination_number(const Particles& particles, const ContactList& contacts) {
  const auto count = contacts_per_particle(particles, contacts);
  long total = 0, mobile = 0;
  for (std::size_t p = 0; p < particles.size(); ++p) {
    if (particles.frozen[p]) continue;
    total += count[p];
    ++mobile;
  }
  return mobile ? static_cast<double>(total) / mobile : 0.0;
}

double mean_contact_force(const Particles& particles, const ContactList& contacts) {
  double sum = 0.0;
  long n = 0;
  for (std::size_t k = 0; k < contacts.size(); ++k) {
    if (contacts.overlap[k] <= 0.0) continue;
    if (particles.frozen[contacts.i[k]] && particles.frozen[contacts.j[k]]) continue;
    sum += std::abs(dot(contacts.force[k], contacts.normal[k]));
    ++n;
  }
  return n ? sum / n : 0.0;
}

}  // namespace granwave
