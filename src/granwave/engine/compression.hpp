#pragma once
// Isotropic compression of a packing in a box periodic along x, y and z, to a target pressure or
// volume fraction: the protocol that makes a random packing (packing/random_packing.hpp).
//
// Protocol (frictionless: the system's law should be its normal spring alone):
//   1. up to jamming: the box and every centre are scaled by one factor about the box's lower
//      corner, to the next volume fraction (phi + 0.02, + 0.005 above 0.6), and FIRE
//      (relaxation.hpp) relaxes the packing at that box. Below jamming FIRE stops once the mean
//      contact force falls under 1e-4 of the target's (the packing is unjammed, p = 0);
//   2. to a target pressure: from the first jammed box, FIRE with the box as one more degree of
//      freedom (a barostat at each check: while p is more than half the tolerance off p_t, the
//      box is scaled by exp(0.1 (p - p_t) / 3B), B the affine bulk modulus of the present
//      contacts), until the residual, the kinetic energy and |p / p_t - 1| all meet their
//      tolerances. The packing finds its own jammed state at p_t: no search over phi, whose
//      p(phi) jumps wherever a decompressed packing loses rigidity;
//      to a target volume fraction: the steps of 1. up to it, then the final relaxation;
//   3. FIRE's initial step comes from the stiffest present contact (the Hertz stiffness grows
//      with the overlap, and a compression step makes overlaps larger than the target's).
// The pressure is the Love-Weber (virial) pressure of the whole periodic box,
// p = (1/3V) sum_c f_n l_c, compression positive. Below about 1e-5 of the contact stiffness
// over the radius, the rounding of the overlaps (2^-52 of the box side) sets a floor on the
// residual near 1e-9 (the error says so).
#include <cstdint>
#include <functional>

#include "granwave/engine/relaxation.hpp"
#include "granwave/engine/system.hpp"

namespace granwave {

struct CompressionSettings {
  double target_pressure = 0.0;         // [Pa] (> 0: compress to it)
  double target_volume_fraction = 0.0;  // (> 0: compress to it instead)
  double pressure_tolerance = 5e-4;     // |p / p_t - 1| at the end
  double force_scale = 0.0;             // [N] a mean contact force of the target state (sets the unjammed test)
  double bulk_modulus_scale = 0.0;      // [Pa] the affine bulk modulus of the target state, estimated (the barostat's floor)
  RelaxationSettings relaxation;        // the final relaxation's tolerances and step; time_step: at force_scale's overlap
  int max_evaluations = 300;
};

struct CompressionReport {
  bool converged = false;
  int evaluations = 0;             // boxes relaxed
  std::int64_t fire_steps = 0;     // in all
  double pressure = 0.0;           // [Pa] at the end
  double volume_fraction = 0.0;    // at the end
  RelaxationReport final_relaxation;
};

// Sum of the spheres' volumes over the box volume (overlaps not subtracted).
double volume_fraction(const System& system);
// p = (1/3V) sum over listed pairs in contact of f_n(overlap) x centre distance [Pa] (the normal
// spring alone; the neighbour list must be current).
double virial_pressure(const System& system);
// Scales the box and every centre by `factor` about the box's lower corner.
void scale_box(System& system, double factor);

// Throws Error if the box is not periodic along all three axes. progress(evaluation, phi, p).
CompressionReport compress_isotropic(System& system, const CompressionSettings& settings,
                                     const std::function<void(int, double, double)>& progress = {});

}  // namespace granwave
