#include "granwave/probe/particle_stress.hpp"

#include <cmath>
#include <fmt/format.h>

#include "granwave/core/error.hpp"

namespace granwave {

namespace {

void check_indices(const Particles& particles, const ContactList& contacts, const char* what) {
  const std::size_t n = particles.size();
  if (contacts.j.size() != contacts.size() || contacts.overlap.size() != contacts.size() ||
      contacts.normal.size() != contacts.size() || contacts.force.size() != contacts.size()) {
    throw Error(fmt::format("{}: the contact snapshot is incomplete (arrays of different lengths); take it with "
                            "collect_contacts",
                            what));
  }
  for (std::size_t k = 0; k < contacts.size(); ++k) {
    if (contacts.i[k] >= n || contacts.j[k] >= n) {
      throw Error(fmt::format("{}: contact {} joins particles {} and {}, but there are only {} particles; the "
                              "snapshot is of another packing (collect_contacts again)",
                              what, k, contacts.i[k], contacts.j[k], n));
    }
  }
}

}  // namespace

double particle_volume_share(const Box& box, double layer_spacing, std::size_t particles_per_layer) {
  if (particles_per_layer == 0) throw Error("particle_volume_share: no particles per layer");
  return box.length(0) * box.length(1) * layer_spacing / static_cast<double>(particles_per_layer);
}

std::vector<std::array<double, 9>> particle_stress(const Particles& particles, const ContactList& contacts,
                                                   double volume_per_particle) {
  if (!(volume_per_particle > 0.0) || !std::isfinite(volume_per_particle)) {
    throw Error(fmt::format("particle_stress: volume_per_particle = {} m^3; give the volume a particle stands for "
                            "(> 0), e.g. particle_volume_share(box, d, nx * ny)",
                            volume_per_particle));
  }
  check_indices(particles, contacts, "particle_stress");
  std::vector<std::array<double, 9>> stress(particles.size(), std::array<double, 9>{});
  for (std::size_t k = 0; k < contacts.size(); ++k) {
    const double overlap = contacts.overlap[k];
    if (overlap <= 0.0) continue;
    const std::uint32_t i = contacts.i[k], j = contacts.j[k];
    const Vec3& n = contacts.normal[k];  // points to i
    const Vec3& f = contacts.force[k];   // on i
    // i: arm_i f n; j: arm_j (-f)(-n) = arm_j f n
    const double arm_i = contacts.lever_arm(particles.radius[i], k);
    const double arm_j = contacts.lever_arm(particles.radius[j], k);
    for (int a = 0; a < 3; ++a)
      for (int b = 0; b < 3; ++b) {
        const double fn = f[a] * n[b];
        stress[i][3 * a + b] += arm_i * fn;
        stress[j][3 * a + b] += arm_j * fn;
      }
  }
  const double inv = 1.0 / volume_per_particle;
  for (auto& s : stress)
    for (double& c : s) c *= inv;
  return stress;
}

std::vector<double> contact_force_sum(const Particles& particles, const ContactList& contacts) {
  check_indices(particles, contacts, "contact_force_sum");
  std::vector<double> sum(particles.size(), 0.0);
  for (std::size_t k = 0; k < contacts.size(); ++k) {
    if (contacts.overlap[k] <= 0.0) continue;
    const double fn = std::abs(dot(contacts.force[k], contacts.normal[k]));
    sum[contacts.i[k]] += fn;
    sum[contacts.j[k]] += fn;
  }
  return sum;
}

}  // namespace granwave
