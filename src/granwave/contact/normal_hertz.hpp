#pragma once
// Hertz normal contact of elastic spheres of one material:
//   F = (4/3) E* sqrt(R*) delta^(3/2) = (4/3) E* a delta,  a = sqrt(R* delta) (contact radius),
//   U = (8/15) E* sqrt(R*) delta^(5/2) = (2/5) F delta,
//   dF/ddelta = 2 E* a,
// with 1/E* = (1 - nu_i^2)/E_i + (1 - nu_j^2)/E_j and 1/R* = 1/R_i + 1/R_j.
// LAMMPS: pair granular `hertz/material E 0 nu`; LIGGGHTS: model hertz (Young's modulus and
// Poisson ratio as material properties).
#include <cmath>

#include "granwave/contact/pair.hpp"

namespace granwave {

struct HertzSpring {
  static constexpr const char* name = "hertz";
  static constexpr bool needs_effective_radius = true;
  double modulus = 0.0;  // E* [Pa]

  // E* of two spheres of one material (Young's modulus E [Pa], Poisson ratio nu).
  static double effective_modulus(double youngs_modulus, double poisson_ratio) {
    return youngs_modulus / (2.0 * (1.0 - poisson_ratio * poisson_ratio));
  }
  static double contact_radius(const ContactPair& c) { return std::sqrt(c.effective_radius * c.overlap); }
  double force(const ContactPair& c) const { return (4.0 / 3.0) * modulus * contact_radius(c) * c.overlap; }
  double energy(const ContactPair& c) const { return 0.4 * force(c) * c.overlap; }
  double tangent_stiffness(const ContactPair& c) const { return 2.0 * modulus * contact_radius(c); }
  // The overlap of a contact that carries the force F: delta = (F / (4/3 E*))^(2/3) / R*^(1/3).
  double overlap_at_force(double force, double effective_radius) const {
    return std::cbrt(std::pow(force / ((4.0 / 3.0) * modulus), 2.0) / effective_radius);
  }
  // The elastic energy of a contact that carries the force F: (2/5) F delta(F).
  double energy_at_force(double force, double effective_radius) const { return 0.4 * force * overlap_at_force(force, effective_radius); }
};

}  // namespace granwave
