#pragma once
// The one home of a solid sphere's derived physics: volume, mass, moment of inertia, and the
// effective (reduced) quantities of a pair. Every other file calls these; none writes the
// formulas out again.
#include <numbers>

namespace granwave {

inline double sphere_volume(double radius) { return 4.0 / 3.0 * std::numbers::pi * radius * radius * radius; }
// [kg] for a radius [m] and a particle density [kg/m^3] (this order of operations: the numbers
// of every granwave release so far)
inline double sphere_mass(double radius, double density) {
  return density * 4.0 / 3.0 * std::numbers::pi * radius * radius * radius;
}
// Moment of inertia of a solid sphere about a diameter, 2/5 m r^2 [kg m^2].
inline double sphere_inertia(double mass, double radius) { return 0.4 * mass * radius * radius; }
// The effective value of a pair, a b / (a + b): the reduced mass m* of two masses, the
// effective radius R* of two radii (1/R* = 1/R_i + 1/R_j).
inline double reduced(double a, double b) { return a * b / (a + b); }

}  // namespace granwave
