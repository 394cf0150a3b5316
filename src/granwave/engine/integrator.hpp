#pragma once
// Velocity Verlet for translation and rotation (symplectic, time-reversible, second order):
//   v += dt/2 F/m;  x += dt v;  [neighbour check];  force pass with the closing v += dt/2 F/m
// fused into it (same for omega). Frozen particles (inverse mass 0) keep their velocity: they
// stay put, or move at a prescribed velocity.
#include "granwave/engine/force_pass.hpp"
#include "granwave/engine/system.hpp"

namespace granwave {

// One step. The forces in `system` must be those of the current positions (prepare_forces).
// With `sample`, the force pass of the new positions also records the layer stress and the
// elastic energy into it.
// next_step_follows: the caller steps again at once and reads nothing of the state in
// between. For laws whose forces do not depend on velocities the force pass then also does the
// next step's opening kick (the same numbers: v += dt/2 F/m twice) and does not store F, which
// saves a pass over velocities and forces; velocity then holds v(n + 1/2) and force is stale
// until a step without next_step_follows (system.opening_kick_done says which). For laws that
// read velocities, a step without a sample leaves its closing kick to the next step's opening
// pass instead (system.closing_kick_pending): the same numbers, one pass fewer.
void velocity_verlet_step(System& system, double dt, ForceSample* sample = nullptr, bool next_step_follows = false);

// The two halves of a step, for a distributed run that exchanges particles in between:
// open_step kicks and drifts the owned particles and reports what the neighbour-list check
// needs (a distributed run first takes the maxima over all ranks); needs_rebuild adds this
// drift to the list's displacement bound and says whether the list must be rebuilt;
// close_step is the force pass with the closing kick.
struct DriftReport {
  double max_speed2 = 0.0;  // largest |v|^2 after the kick [m^2/s^2]
  bool outside = false;     // some particle left the box along a periodic axis
  bool unlisted = false;    // the list is not for these particles (never built, or resized)
};
DriftReport open_step(System& system, double dt);
bool needs_rebuild(System& system, const DriftReport& drift, double dt);
void close_step(System& system, double dt, ForceSample* sample = nullptr, bool next_step_follows = false);

}  // namespace granwave
