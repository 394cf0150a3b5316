#pragma once
// The source: what happens to the excited layer (its mobile spheres) at the start of a wave run,
// along z for a P wave, along x for an S wave, spinning about y for a rotational wave (wave.mode). A kick sets the velocity v0 once. A driven pulse (excite/pulse.hpp) prescribes the layer's velocity
// step by step: while it lasts, the layer's spheres carry an inverse mass of 0 (the integrator
// moves them at their velocity and no force changes it; their spins stay free), and before
// each step their velocity is set to the pulse's at the step's midpoint (the other two components
// to 0: the layer moves along the source's axis only), so that the drift moves
// them by the midpoint rule of the prescribed displacement. At the release step, the first that
// starts after the pulse, they get their inverse mass back, at rest, and move freely from then on.
// The steps before the release must not fuse their closing kick with the next opening one
// (engine/integrator.hpp, next_step_follows): the release step kicks the layer with its force.
#include <cstdint>

#include "granwave/engine/system.hpp"
#include "granwave/excite/pulse.hpp"

namespace granwave {

// Every mobile sphere of `layer` gets the velocity v0 along `axis` (0 x, 1 y, 2 z). Returns the
// kinetic energy given [J].
double kick_layer(Particles& p, int layer, int axis, double v0);
// Every mobile sphere of `layer` gets the spin v0 / r about `axis` (its surface moves at v0: a
// rotational wave, wave.mode = "rotation"). Returns the rotational kinetic energy given [J].
double spin_layer(Particles& p, int layer, int axis, double v0);
// The rotational kinetic energy of `layer`'s mobile spheres all spinning at surface speed `speed` [J].
double layer_spin_energy(const Particles& p, int layer, double speed);

// The kinetic energy of `layer`'s mobile spheres all moving at `speed` [J] (a driven pulse's
// energy scale: it is not the work the drive does).
double layer_kinetic_energy(const Particles& p, int layer, double speed);

class SourceDrive {
 public:
  // The layer is driven along `axis` (0 x, 1 y, 2 z), or with `spin` about it: each sphere's
  // spin is the pulse's velocity over its radius, with an inverse inertia of 0 while driven
  // (its translation stays free).
  SourceDrive(const Pulse& pulse, int layer, int axis, double dt, bool spin = false);

  // Step `step` (from t = (step - 1) dt to step dt) starts while the layer is driven, or is the
  // release step.
  bool acts_before(std::int64_t step) const { return pulse_.driven() && step <= release_step_; }
  // The steps before the release may not fuse their kicks with the next step's.
  bool step_may_fuse(std::int64_t step) const { return !pulse_.driven() || step >= release_step_; }
  std::int64_t release_step() const { return release_step_; }

  // Before step `step` (acts_before(step)): the owned spheres of the layer in `system` get the
  // pulse's velocity at the step's midpoint and an inverse mass of 0, or, at the release step,
  // their inverse mass back and no velocity.
  void before_step(System& system, std::int64_t step) const;

 private:
  Pulse pulse_;
  int layer_;
  int axis_;
  double dt_;
  bool spin_ = false;
  std::int64_t release_step_ = 0;
};

}  // namespace granwave
