#pragma once
// Normal viscous damping: a dashpot along the normal, force on i  -eta v_n,
// v_n = (v_i - v_j) . n, the separation rate (> 0 while the spheres move apart).
//   NoDamping            eta = 0
//   ConstantViscous      eta = gamma_n, one constant [kg/s] (LAMMPS `damping velocity`)
//   RestitutionViscous   eta = alpha sqrt(m* dF/ddelta): for the linear spring a constant damping
//                        ratio (LAMMPS `damping mass_velocity` up to the factor), for Hertz the
//                        Tsuji form eta ~ delta^(1/4) (LAMMPS `damping tsuji`); alpha follows
//                        from the coefficient of restitution e (contact/restitution.hpp) so that
//                        a head-on collision rebounds with e, whatever its speed.
#include <cmath>

namespace granwave {

struct NoDamping {
  static constexpr const char* name = "none";
  static constexpr bool active = false;
  static constexpr bool needs_effective_mass = false;
  double coefficient(double, double) const { return 0.0; }
};

struct ConstantViscous {
  static constexpr const char* name = "viscous";
  static constexpr bool active = true;
  static constexpr bool needs_effective_mass = false;
  double gamma = 0.0;  // gamma_n [kg/s]
  // eta for a pair of effective mass m* whose normal tangent stiffness is k_n
  double coefficient(double /*effective_mass*/, double /*normal_stiffness*/) const { return gamma; }
};

struct RestitutionViscous {
  static constexpr const char* name = "restitution";
  static constexpr bool active = true;
  static constexpr bool needs_effective_mass = true;
  double alpha = 0.0;  // eta / sqrt(m* k_n), from the restitution coefficient
  double coefficient(double effective_mass, double normal_stiffness) const {
    return alpha * std::sqrt(effective_mass * normal_stiffness);
  }
};

// The dashpot's normal force on i for a separation rate v_n [m/s].
inline double dashpot_force(double eta, double separation_rate) { return -eta * separation_rate; }

}  // namespace granwave
