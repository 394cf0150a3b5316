#pragma once
// The one home of a solid sphere's derived physics: volume, mass, moment of inertia, and the
// effective (reduced) quantities of a pair. Every other file calls these; none writes the
// formulas out again.
#include <cmath>
#include <numbers>

namespace granwave {

inline double sphere_volume(double radius) { return 4.0 / 3.0 * std::numbers::pi * radius * radius * radius; }
// [kg] for a radius [m] and a particle density [kg/m^3] (this order of operations: the numbers
// of every granwave release so far)
inline double sphere_mass(double radius, double density) {
  return density * 4.0 / 3.0 * std::numbers::pi * radius * radius * radius;
}
// The same mass with the cube taken by std::pow, as the analysis's theory (study/analyse_case.cpp)
// and the config's time scales have always computed it. It differs from sphere_mass in the last
// bit for most radii (a0 = 1 mm, 2000 kg/m^3: 8.3775804095727828e-06 kg against ...811e-06 kg),
// so it stays apart until a release may change those numbers; then both become sphere_mass.
inline double sphere_mass_by_pow(double radius, double density) {
  return density * 4.0 / 3.0 * std::numbers::pi * std::pow(radius, 3);
}
// Moment of inertia of a solid sphere about a diameter, 2/5 m r^2 [kg m^2].
inline double sphere_inertia(double mass, double radius) { return 0.4 * mass * radius * radius; }
// The effective value of a pair, a b / (a + b): the reduced mass m* of two masses, the
// effective radius R* of two radii (1/R* = 1/R_i + 1/R_j).
inline double reduced(double a, double b) { return a * b / (a + b); }

}  // namespace granwave
