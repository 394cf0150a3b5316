#include "granwave/engine/integrator.hpp"

namespace granwave {

namespace {

// v += h F/m (and omega += h T/I), then x += dt v: one pass over the particles.
void kick_drift(Particles& particles, double h, double dt, bool rotations) {
  const std::size_t n = particles.size();
  Vec3* __restrict x = particles.position.data();
  Vec3* __restrict v = particles.velocity.data();
  const Vec3* __restrict f = particles.force.data();
  const double* __restrict inv_m = particles.inv_mass.data();
#pragma omp parallel for schedule(static) if (n > 1024)
  for (std::size_t p = 0; p < n; ++p) {
    v[p] += (h * inv_m[p]) * f[p];
    x[p] += dt * v[p];
  }
  if (rotations) {
    Vec3* __restrict w = particles.angular_velocity.data();
    const Vec3* __restrict t = particles.torque.data();
    const double* __restrict inv_i = particles.inv_inertia.data();
#pragma omp parallel for schedule(static) if (n > 1024)
    for (std::size_t p = 0; p < n; ++p) w[p] += (h * inv_i[p]) * t[p];
  }
}

}  // namespace

void velocity_verlet_step(System& system, double dt, ForceSample* sample) {
  kick_drift(system.particles, 0.5 * dt, dt, system.law.has_tangential());
  if (system.neighbours.needs_rebuild(system.particles, system.box)) {
    system.neighbours.build(system.particles, system.box,
                            system.law.has_tangential() ? &system.tangential_history : nullptr);
  }
  compute_forces(system, dt, 0.5 * dt, sample);
}

}  // namespace granwave
