#include "granwave/engine/force_pass.hpp"

#include <cmath>

namespace granwave {

namespace {

template <bool Damped, bool Tangential>
void pair_forces(const Particles& particles, const ContactLaw& law, ContactList& contacts, double dt) {
  const std::size_t m = contacts.size();
  const Vec3* __restrict x = particles.position.data();
  const Vec3* __restrict v = particles.velocity.data();
  const Vec3* __restrict w = particles.angular_velocity.data();
  const double* __restrict radius = particles.radius.data();
#pragma omp parallel for schedule(static) if (m > 2048)
  for (std::size_t k = 0; k < m; ++k) {
    const std::uint32_t a = contacts.i[k], b = contacts.j[k];
    const Vec3 d = x[a] - (x[b] + contacts.image[k]);
    const double r2 = norm2(d);
    const double reach = radius[a] + radius[b];
    if (r2 >= reach * reach) {
      contacts.overlap[k] = reach - std::sqrt(r2);
      contacts.force[k] = Vec3{};
      if constexpr (Tangential) {
        contacts.history[k] = Vec3{};
        contacts.moment[k] = Vec3{};
      }
      continue;
    }
    const double r = std::sqrt(r2);
    const Vec3 n = (1.0 / r) * d;
    const double overlap = reach - r;
    double fn = law.normal.force(overlap);
    Vec3 vrel{};
    if constexpr (Damped || Tangential) vrel = v[a] - v[b];
    if constexpr (Damped) fn += law.damping.force(dot(vrel, n));
    Vec3 f = fn * n;
    if constexpr (Tangential) {
      const double arm_a = radius[a] - 0.5 * overlap, arm_b = radius[b] - 0.5 * overlap;
      const Vec3 vc = vrel - cross(arm_a * w[a] + arm_b * w[b], n);
      const Vec3 vt = vc - dot(vc, n) * n;
      const Vec3 ft = law.tangential.update(contacts.history[k], n, dt * vt, fn);
      f += ft;
      contacts.moment[k] = cross(n, ft);
    }
    contacts.overlap[k] = overlap;
    contacts.distance[k] = r;
    contacts.normal[k] = n;
    contacts.force[k] = f;
  }
}

template <bool Tangential>
void gather(Particles& particles, const ContactList& contacts) {
  const std::size_t n = particles.size();
  const std::uint32_t* begin = contacts.incident_begin.data();
  const std::uint32_t* incident = contacts.incident.data();
#pragma omp parallel for schedule(static) if (n > 1024)
  for (std::size_t p = 0; p < n; ++p) {
    Vec3 f{}, t{};
    for (std::uint32_t s = begin[p]; s < begin[p + 1]; ++s) {
      const std::uint32_t e = incident[s];
      const std::uint32_t k = e >> 1;
      if (e & 1u) {
        f -= contacts.force[k];
      } else {
        f += contacts.force[k];
      }
      if constexpr (Tangential) {
        // torque = arm x f_t with arm = -arm_len * n for i and +arm_len * n for j, f_t(j) = -f_t(i):
        // both give -arm_len * (n x f_t(i)).
        t -= contacts.lever_arm(particles.radius[p], k) * contacts.moment[k];
      }
    }
    particles.force[p] = f;
    if constexpr (Tangential) particles.torque[p] = t;
  }
}

}  // namespace

void compute_forces(Particles& particles, const ContactLaw& law, ContactList& contacts, double dt) {
  const bool tangential = law.has_tangential();
  if (tangential && contacts.history.size() != contacts.size()) {
    contacts.history.assign(contacts.size(), Vec3{});
    contacts.moment.assign(contacts.size(), Vec3{});
  }
  if (law.damped()) {
    if (tangential) pair_forces<true, true>(particles, law, contacts, dt);
    else pair_forces<true, false>(particles, law, contacts, dt);
  } else {
    if (tangential) pair_forces<false, true>(particles, law, contacts, dt);
    else pair_forces<false, false>(particles, law, contacts, dt);
  }
  if (tangential) gather<true>(particles, contacts);
  else gather<false>(particles, contacts);
}

}  // namespace granwave
