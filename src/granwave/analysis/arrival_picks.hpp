#pragma once
// Arrival picks of one layer's stress signal.
//
// Input: the sample times t[nt] [s] (ascending) and the stress perturbation
// s[nt] = sigma_zz(t) - sigma_zz(rest) [Pa], compression positive. Only the samples with
// t < t_reflect are looked at: t_reflect is the earliest time a reflection from a boundary could
// reach the layer (study/analyse_case.hpp estimates it), so every pick belongs to the direct wave.
//
// A single-layer kick on the discrete lattice makes a dispersive, Airy-like front: an
// exponentially rising foot, then lobes of alternating sign whose height first grows (the
// stress is a difference of displacements, and the frozen wall next to the source adds an
// inverted image) and later decays. Three picks are made on it:
//
//  * first peak: the first lobe top whose height reaches peak_fraction x the largest compression
//    (max s) the layer records before t_reflect. A "lobe top" is a local maximum that is followed
//    by a drop of at least prominence_fraction x that largest compression before the signal rises
//    above it again; so ripple on a flank (a wiggle that does not drop that far) is neither taken
//    for a peak nor allowed to hide the real top of the lobe, and a lobe cut off by t_reflect
//    (the drop never comes) is not taken either. A lobe smaller than peak_fraction (the small
//    first lobe, a precursor) is skipped. The time and height come from the parabola through the
//    top sample and its two neighbours.
//  * threshold pick: the first time s reaches threshold_fraction x the first peak's (refined)
//    height, searched from the first sample up to the first peak, with linear interpolation
//    between the two samples that straddle the level. It is the onset of the front, so it stays
//    put when the first-peak pick moves from one lobe to the next.
//  * precursor: the first local maximum above the noise floor that is followed by a drop of at
//    least the noise floor (same rule as for the first peak, with the floor as both level and
//    prominence), parabola-refined. On the lattice it is the top of the first, small lobe, whose
//    travel speed is the front speed. noise floor = max(noise_fraction x max|s|, noise_floor),
//    both before t_reflect.
//
// A pick that is not found has found = false and NaN time and height.
#include <cstddef>
#include <limits>
#include <span>

namespace granwave::analysis {

struct PickSettings {
  double peak_fraction = 0.5;        // first peak: height >= this x max compression before t_reflect
  double prominence_fraction = 0.1;  // a lobe top must be followed by a drop of this x max compression
  double threshold_fraction = 0.1;   // threshold pick: level = this x first-peak height
  double noise_fraction = 1e-3;      // noise floor relative to max |s| before t_reflect
  double noise_floor = 0.0;          // absolute noise floor [Pa]; the larger of the two is used
};

struct ArrivalPick {
  static constexpr double nan = std::numeric_limits<double>::quiet_NaN();

  bool peak_found = false;
  double peak_time = nan;       // [s]
  double peak_height = nan;     // [Pa]
  std::ptrdiff_t peak_index = -1;  // sample of the lobe top

  bool threshold_found = false;
  double threshold_time = nan;  // [s]

  bool precursor_found = false;
  double precursor_time = nan;    // [s]
  double precursor_height = nan;  // [Pa]
  std::ptrdiff_t precursor_index = -1;

  double max_compression = nan;  // max s before t_reflect [Pa]
  double max_abs = nan;          // max |s| before t_reflect [Pa]
  double noise_floor = nan;      // floor used for the precursor [Pa]
  std::size_t samples = 0;       // samples with t < t_reflect
};

// The last upward crossing of `level` before sample `top`, searching back to sample `first` at
// the earliest: the time where the line between the two samples that straddle the level meets
// it. NaN if s is at or above the level from `first` to `top`, or below it at `top`.
double rising_crossing(std::span<const double> time, std::span<const double> s, std::size_t top, double level,
                       std::size_t first);

// The gate: a pick earlier than `earliest` (the earliest time anything can reach the layer) or,
// for the peak and precursor, not above the layer's noise floor, is a pick of noise: it becomes
// "not found" (NaN). A threshold pick goes with its peak. Returns the number of picks removed.
int gate_pick(ArrivalPick& pick, double earliest);

// Throws granwave::Error if time and s differ in length, or t_reflect or a setting is not finite
// or out of range (fractions in (0, 1], noise_floor >= 0).
ArrivalPick pick_arrival(std::span<const double> time, std::span<const double> s, double t_reflect,
                         const PickSettings& settings = {});

}  // namespace granwave::analysis
