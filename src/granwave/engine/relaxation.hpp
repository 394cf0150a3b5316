#pragma once
// Relaxation to static equilibrium at fixed box with FIRE (Bitzek et al., PRL 97, 170201, 2006):
// molecular dynamics whose velocities are steered along the force while the power F.v stays
// positive, and stopped, with a shorter step, when it turns negative.
//
// Stop criterion (both must hold, checked every `check_interval` steps):
//   residual:  max_p |F_p| <= force_tolerance * <|f_c|>          (<|f_c|>: mean contact force,
//                                                                 engine/pair_walk.hpp)
//   kinetic:   E_kin / N_mobile <= kinetic_tolerance * <|f_c|>^2 / (2 k)  (the elastic energy of a
//              mean contact)
#include <cstdint>
#include <functional>

#include "granwave/engine/system.hpp"

namespace granwave {

struct RelaxationSettings {
  double force_tolerance = 1e-9;
  double kinetic_tolerance = 1e-12;
  std::int64_t max_steps = 2'000'000;
  double time_step = 0.0;       // initial step [s]; the step grows up to 10x this
  int check_interval = 10;
  // > 0: also stop (unjammed) once the mean contact force falls below this [N]: a packing below
  // jamming, whose overlaps FIRE would otherwise take to zero one by one.
  double unjammed_force = 0.0;
  // Where set: called at every check, before the stop test. It may change the box and the
  // positions (a barostat: engine/compression.hpp), and returns whether it did (the forces are
  // then computed anew) and, in *satisfied, whether its own condition holds: the relaxation
  // stops only when it does.
  std::function<bool(System&, bool* satisfied)> at_check;
};

struct RelaxationReport {
  bool converged = false;
  std::int64_t steps = 0;
  double residual_ratio = 0.0;  // max |F| / <|f_c|> at the end
  double kinetic_ratio = 0.0;   // (E_kin / N) / (<|f_c|>^2 / 2k) at the end
  double mean_contact_force = 0.0;
  bool unjammed = false;        // stopped by unjammed_force
};

// Largest net force on a mobile particle [N]: the residual of the stop criterion.
double max_residual_force(const Particles& particles);

// progress(step, residual_ratio) is called at each check; it may be empty.
RelaxationReport relax_fire(System& system, const RelaxationSettings& settings,
                            const std::function<void(std::int64_t, double)>& progress = {});

}  // namespace granwave
