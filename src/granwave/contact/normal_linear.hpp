#pragma once
// Linear normal spring (the reference law):  F = k delta,  U = k delta^2 / 2,  dF/ddelta = k.
// LAMMPS: pair granular `hooke k 0` / gran/hooke; LIGGGHTS: model hooke with constant k_n.
#include "granwave/contact/pair.hpp"

namespace granwave {

struct LinearSpring {
  static constexpr const char* name = "linear";
  static constexpr bool needs_effective_radius = false;
  double stiffness = 0.0;  // k [N/m]

  double force(const ContactPair& c) const { return stiffness * c.overlap; }
  double energy(const ContactPair& c) const { return 0.5 * stiffness * c.overlap * c.overlap; }
  double tangent_stiffness(const ContactPair&) const { return stiffness; }
  // The overlap of a contact that carries the force F, and its elastic energy (a scale for relaxation).
  double overlap_at_force(double force, double /*effective_radius*/) const { return force / stiffness; }
  double energy_at_force(double force, double /*effective_radius*/) const { return 0.5 * force * force / stiffness; }
};

}  // namespace granwave
