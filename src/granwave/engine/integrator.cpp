#include "granwave/engine/integrator.hpp"

#include "granwave/engine/force_pass.hpp"

namespace granwave {

void kick(Particles& particles, double h, bool rotations) {
  const std::size_t n = particles.size();
  Vec3* __restrict v = particles.velocity.data();
  const Vec3* __restrict f = particles.force.data();
  const double* __restrict inv_m = particles.inv_mass.data();
#pragma omp parallel for schedule(static) if (n > 1024)
  for (std::size_t p = 0; p < n; ++p) v[p] += (h * inv_m[p]) * f[p];
  if (rotations) {
    Vec3* __restrict w = particles.angular_velocity.data();
    const Vec3* __restrict t = particles.torque.data();
    const double* __restrict inv_i = particles.inv_inertia.data();
#pragma omp parallel for schedule(static) if (n > 1024)
    for (std::size_t p = 0; p < n; ++p) w[p] += (h * inv_i[p]) * t[p];
  }
}

void drift(Particles& particles, double dt) {
  const std::size_t n = particles.size();
  Vec3* __restrict x = particles.position.data();
  const Vec3* __restrict v = particles.velocity.data();
#pragma omp parallel for schedule(static) if (n > 1024)
  for (std::size_t p = 0; p < n; ++p) x[p] += dt * v[p];
}

void velocity_verlet_step(System& system, double dt) {
  const bool rotations = system.law.has_tangential();
  kick(system.particles, 0.5 * dt, rotations);
  drift(system.particles, dt);
  if (system.neighbours.needs_rebuild(system.particles, system.box)) {
    system.neighbours.build(system.particles, system.box, system.contacts);
  }
  compute_forces(system.particles, system.law, system.contacts, dt);
  kick(system.particles, 0.5 * dt, rotations);
}

}  // namespace granwave
