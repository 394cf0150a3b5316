#include "granwave/engine/integrator.hpp"

#include <algorithm>
#include <cmath>

namespace granwave {

namespace {

// v += h F/m (and omega += h T/I), then x += dt v, with what the neighbour-list check needs
// (the largest speed, whether a particle left the box along a periodic axis): one pass.
DriftReport kick_drift(Particles& particles, std::size_t n, double h, double dt, bool rotations,
                       const NeighbourList& neighbours, const Box& box) {
  Vec3* __restrict x = particles.position.data();
  Vec3* __restrict v = particles.velocity.data();
  const Vec3* __restrict f = particles.force.data();
  const double* __restrict inv_m = particles.inv_mass.data();
  DriftReport report;
  report.unlisted = neighbours.rows() != n;
  const double lo[3] = {box.periodic[0] ? box.lo.x : -HUGE_VAL, box.periodic[1] ? box.lo.y : -HUGE_VAL,
                        box.periodic[2] ? box.lo.z : -HUGE_VAL};
  const double hi[3] = {box.periodic[0] ? box.hi.x : HUGE_VAL, box.periodic[1] ? box.hi.y : HUGE_VAL,
                        box.periodic[2] ? box.hi.z : HUGE_VAL};
  double speed2 = 0.0;
  bool outside = false;
#pragma omp parallel for schedule(static) reduction(max : speed2) reduction(|| : outside) if (n > 1024)
  for (std::size_t p = 0; p < n; ++p) {
    v[p] += (h * inv_m[p]) * f[p];
    x[p] += dt * v[p];
    speed2 = std::max(speed2, norm2(v[p]));
    outside = outside || x[p].x < lo[0] || x[p].x >= hi[0] || x[p].y < lo[1] || x[p].y >= hi[1] || x[p].z < lo[2] ||
              x[p].z >= hi[2];
  }
  if (rotations) {
    Vec3* __restrict w = particles.angular_velocity.data();
    const Vec3* __restrict t = particles.torque.data();
    const double* __restrict inv_i = particles.inv_inertia.data();
#pragma omp parallel for schedule(static) if (n > 1024)
    for (std::size_t p = 0; p < n; ++p) w[p] += (h * inv_i[p]) * t[p];
  }
  report.max_speed2 = speed2;
  report.outside = outside;
  return report;
}

}  // namespace

bool needs_rebuild(System& system, const DriftReport& drift, double dt) {
  // every particle moved dt |v_p| <= dt max|v| in this drift: the bound grows by that
  const bool far = system.neighbours.add_drift(dt * std::sqrt(drift.max_speed2));
  return drift.unlisted || drift.outside || far;
}

DriftReport open_step(System& system, double dt) {
  return kick_drift(system.particles, system.owned(), 0.5 * dt, dt, system.law.has_tangential(), system.neighbours,
                    system.box);
}

void close_step(System& system, double dt, ForceSample* sample) { compute_forces(system, dt, 0.5 * dt, sample); }

void velocity_verlet_step(System& system, double dt, ForceSample* sample) {
  if (needs_rebuild(system, open_step(system, dt), dt)) system.rebuild_neighbours();
  close_step(system, dt, sample);
}

}  // namespace granwave
