#pragma once
// Velocity Verlet for translation and rotation (symplectic, time-reversible, second order):
//   v += dt/2 F/m;  x += dt v;  [neighbour check, force pass];  v += dt/2 F/m   (same for omega).
// Frozen particles (inverse mass 0) keep their velocity: they stay put, or move at a
// prescribed velocity.
#include "granwave/engine/system.hpp"

namespace granwave {

// One step. The forces in `system` must be those of the current positions (prepare_forces).
void velocity_verlet_step(System& system, double dt);

// Half kick (v += h F/m, omega += h T/I) and drift (x += dt v), exposed for the relaxation.
void kick(Particles& particles, double h, bool rotations);
void drift(Particles& particles, double dt);

}  // namespace granwave
