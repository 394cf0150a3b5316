#pragma once
// Sphere sizes of a random packing: the distribution of radii and the numbers derived from it (one
// home for the smallest and largest radius, the mean diameter that sets the slab thickness, and
// the mean sphere volume that sets how many spheres fill a box).
//
//   uniform    radii uniform in [a0 (1 - s), a0 (1 + s)]             (a0: radius, s: spread < 1)
//   lognormal  ln r normal with median a0 and standard deviation s, truncated at a0 exp(-/+ 2.5 s)
//              (so that the smallest and largest sphere are bounded; 1.2 % of the mass is cut)
//   table      a sieving curve: diameters d_0 < d_1 < ... and the cumulative mass fraction F_i
//              passing each (F_0 = 0, F_last = 1); within a sieve interval the mass is spread
//              evenly over the diameter, so its number density goes as (dF/dd) / d^3:
//              interval i holds the number weight w_i = (F_i+1 - F_i) / (d_i+1 - d_i) x
//              (d_i^-2 - d_i+1^-2) / 2, and inside it d = (d_i^-2 - v (d_i^-2 - d_i+1^-2))^-1/2
//              for the fraction v of its weight
// Sampling: one uniform u in [0, 1) per sphere from the caller's 64-bit generator (the 53 high
// bits), turned into a radius by the inverse cumulative distribution: the same seed gives the same
// radii on every machine. (The lognormal's inverse is a Newton solve of erf, to 1e-15.)
#include <cstdint>
#include <vector>

namespace granwave {

struct SizeDistribution {
  enum class Kind { Uniform, Lognormal, Table };
  Kind kind = Kind::Uniform;
  double radius = 1e-3;  // a0: the mean (uniform) or median (lognormal) radius [m]
  double spread = 0.0;   // s: relative half width (uniform) or sigma of ln r (lognormal)
  std::vector<double> sieve_diameter;      // table: d_i [m], increasing
  std::vector<double> sieve_passing;       // table: F_i, cumulative mass fraction, 0 .. 1

  double smallest() const;  // [m]
  double largest() const;   // [m]
  // The radius at cumulative number fraction u in [0, 1) [m].
  double radius_at(double u) const;
  // Number means of r and r^3 (quadrature of the truncated distribution, relative 1e-12).
  double mean_radius() const;
  double mean_radius_cubed() const;
  double mean_diameter() const { return 2.0 * mean_radius(); }
  double mean_volume() const;  // 4/3 pi <r^3> [m^3]
};

// A uniform number in [0, 1) from a 64-bit draw (its 53 high bits).
inline double unit_interval(std::uint64_t draw) { return static_cast<double>(draw >> 11) * 0x1.0p-53; }

}  // namespace granwave
