#include "granwave/engine/integrator.hpp"

#include <algorithm>
#include <cmath>

namespace granwave {

namespace {

// The bounds a drift checks positions against: the box along periodic axes, none along bounded ones.
double bound_lo(const Box& box, int axis) { return box.periodic[axis] ? box.lo[axis] : -HUGE_VAL; }
double bound_hi(const Box& box, int axis) { return box.periodic[axis] ? box.hi[axis] : HUGE_VAL; }

// v += h F/m (and omega += h T/I), `kicks` times (1, or 2: the previous step's closing kick
// too, as separate passes would add them), then x += dt v, with what the neighbour-list check
// needs (the largest speed, whether a particle left the box along a periodic axis): one pass.
// lanes: if given, the drifted positions are copied there too.
DriftReport kick_drift(Particles& particles, std::size_t n, double h, int kicks, double dt, bool rotations,
                       const NeighbourList& neighbours, const Box& box, LanePositions* lanes) {
  double* __restrict lane_x = lanes ? lanes->x.data() : nullptr;
  double* __restrict lane_y = lanes ? lanes->y.data() : nullptr;
  double* __restrict lane_z = lanes ? lanes->z.data() : nullptr;
  Vec3* __restrict x = particles.position.data();
  Vec3* __restrict v = particles.velocity.data();
  const Vec3* __restrict f = particles.force.data();
  const double* __restrict inv_m = particles.inv_mass.data();
  DriftReport report;
  report.unlisted = neighbours.rows() != n;
  const double lo[3] = {bound_lo(box, 0), bound_lo(box, 1), bound_lo(box, 2)};
  const double hi[3] = {bound_hi(box, 0), bound_hi(box, 1), bound_hi(box, 2)};
  double max_speed2 = 0.0;
  bool outside = false;
#pragma omp parallel for schedule(static) reduction(max : max_speed2) reduction(|| : outside) if (n > 1024)
  for (std::size_t p = 0; p < n; ++p) {
    add_scaled(v[p], h * inv_m[p], f[p]);
    if (kicks == 2) add_scaled(v[p], h * inv_m[p], f[p]);
    add_scaled(x[p], dt, v[p]);
    if (lane_x) lane_x[p] = x[p].x, lane_y[p] = x[p].y, lane_z[p] = x[p].z;
    max_speed2 = std::max(max_speed2, speed2(v[p]));
    outside = outside || x[p].x < lo[0] || x[p].x >= hi[0] || x[p].y < lo[1] || x[p].y >= hi[1] || x[p].z < lo[2] ||
              x[p].z >= hi[2];
  }
  if (rotations) {
    Vec3* __restrict w = particles.angular_velocity.data();
    const Vec3* __restrict t = particles.torque.data();
    const double* __restrict inv_i = particles.inv_inertia.data();
#pragma omp parallel for schedule(static) if (n > 1024)
    for (std::size_t p = 0; p < n; ++p) {
      add_scaled(w[p], h * inv_i[p], t[p]);
      if (kicks == 2) add_scaled(w[p], h * inv_i[p], t[p]);
    }
  }
  report.max_speed2 = max_speed2;
  report.outside = outside;
  return report;
}

// x += dt v, when the kick was done by the previous step's force pass, which also found the
// largest speed (max_speed2). Over the flat x y z arrays, in chunks of eight particles (24
// doubles: the x y z pattern of the box bounds repeats), so that it vectorises.
DriftReport drift(Particles& particles, std::size_t n, double dt, double max_speed2, const NeighbourList& neighbours,
                  const Box& box, LanePositions* lanes) {
  double* __restrict lane_x = lanes ? lanes->x.data() : nullptr;
  double* __restrict lane_y = lanes ? lanes->y.data() : nullptr;
  double* __restrict lane_z = lanes ? lanes->z.data() : nullptr;
  double* __restrict x = &particles.position.data()->x;
  const double* __restrict v = &particles.velocity.data()->x;
  DriftReport report;
  report.unlisted = neighbours.rows() != n;
  report.max_speed2 = max_speed2;
  constexpr std::size_t kChunk = 24;
  double lo[kChunk], hi[kChunk];
  for (std::size_t c = 0; c < kChunk; ++c) {
    lo[c] = bound_lo(box, static_cast<int>(c % 3));
    hi[c] = bound_hi(box, static_cast<int>(c % 3));
  }
  const std::size_t chunks = 3 * n / kChunk;
  int outside = 0;
#pragma omp parallel for schedule(static) reduction(| : outside) if (n > 1024)
  for (std::size_t k = 0; k < chunks; ++k) {
    double* __restrict xc = x + kChunk * k;
    const double* __restrict vc = v + kChunk * k;
    int out = 0;
    double moved[kChunk];
    for (std::size_t c = 0; c < kChunk; ++c) {
      moved[c] = multiply_add(dt, vc[c], xc[c]);
      xc[c] = moved[c];
      out |= static_cast<int>(moved[c] < lo[c]) | static_cast<int>(moved[c] >= hi[c]);
    }
    if (lane_x) {
      for (std::size_t q = 0; q < kChunk / 3; ++q) {
        lane_x[kChunk / 3 * k + q] = moved[3 * q];
        lane_y[kChunk / 3 * k + q] = moved[3 * q + 1];
        lane_z[kChunk / 3 * k + q] = moved[3 * q + 2];
      }
    }
    outside |= out;
  }
  for (std::size_t c = kChunk * chunks; c < 3 * n; ++c) {
    x[c] = multiply_add(dt, v[c], x[c]);
    outside |= static_cast<int>(x[c] < lo[c % kChunk]) | static_cast<int>(x[c] >= hi[c % kChunk]);
  }
  if (lane_x) {
    for (std::size_t p = kChunk / 3 * chunks; p < n; ++p)
      lane_x[p] = x[3 * p], lane_y[p] = x[3 * p + 1], lane_z[p] = x[3 * p + 2];
  }
  report.outside = outside != 0;
  return report;
}

}  // namespace

bool needs_rebuild(System& system, const DriftReport& drift, double dt) {
  // every particle moved dt |v_p| <= dt max|v| in this drift: the bound grows by that
  const bool far = system.neighbours.add_drift(dt * std::sqrt(drift.max_speed2));
  return drift.unlisted || drift.outside || far;
}

DriftReport open_step(System& system, double dt) {
  // the lane copy of the positions, if the force pass keeps one: written along (complete, and
  // so current, when there are no ghosts; a distributed run refreshes the ghosts' part)
  LanePositions* lanes = system.cache.lanes.fits(system.particles.size()) ? &system.cache.lanes : nullptr;
  DriftReport report;
  if (system.stepping.opening_kick_done) {
    system.stepping.opening_kick_done = false;
    report = drift(system.particles, system.owned(), dt, system.stepping.kicked_max_speed2, system.neighbours, system.box, lanes);
  } else {
    const int kicks = system.stepping.closing_kick_pending ? 2 : 1;
    system.stepping.closing_kick_pending = false;
    report = kick_drift(system.particles, system.owned(), 0.5 * dt, kicks, dt, system.law.makes_torques(),
                        system.neighbours, system.box, lanes);
  }
  system.cache.lanes.current = lanes && system.ghosts == 0;
  return report;
}

void close_step(System& system, double dt, ForceSample* sample, bool next_step_follows) {
  if (next_step_follows && compute_forces_kicking_twice(system, 0.5 * dt, sample)) {
    system.stepping.opening_kick_done = true;
    return;
  }
  if (next_step_follows && !sample && system.law.reads_velocities()) {
    // (the kick would be a pass of its own: the next open_step does it)
    compute_forces(system, dt, 0.0, nullptr);
    system.stepping.closing_kick_pending = true;
    return;
  }
  compute_forces(system, dt, 0.5 * dt, sample);
}

void velocity_verlet_step(System& system, double dt, ForceSample* sample, bool next_step_follows) {
  if (needs_rebuild(system, open_step(system, dt), dt)) system.rebuild_neighbours();
  close_step(system, dt, sample, next_step_follows);
}

}  // namespace granwave
