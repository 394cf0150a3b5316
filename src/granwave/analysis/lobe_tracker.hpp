#pragma once
// Arrival picks that follow one lobe of the front from layer to layer, and gates that keep every
// pick inside the times a wave can be at a layer.
//
// Why: the first-peak rule (arrival_picks.hpp) takes, at each layer on its own, the first lobe
// above half the largest compression. On the lattice the small first lobe grows with distance, so
// that rule takes the first lobe near the source and the main lobe farther on (a jump of a lobe
// period, +44 us in the monodisperse reference case), and falls back when the reflection cut-off
// removes the main lobe. A speed fitted across such a jump is not the speed of anything.
//
// Input, one entry per layer ordered by distance from the source (entry 0 = the source layer):
// the sample times t[nt] [s] (ascending); signal(entry) -> the entry's s[nt] = sigma_zz - rest
// [Pa], compression positive; distance [m]; the gate [earliest, t_reflect) of each entry; and the
// absolute noise floor of each entry [Pa].
//
// Gate: earliest = distance / (gate_margin x v_max), v_max the fastest theory speed; nothing
// can arrive earlier. t_reflect: the reflection cut-off (study/analyse_case.hpp). An entry whose
// gate holds no sample above its noise floor is "not reached": NaN times, counted.
//
// Main lobe (tracked):
//  1. At the reference entry (default 50 from the source, or the last entry if fewer) the largest
//     compressive lobe top inside the gate: the largest sample s[i] that is a local maximum
//     (s[i] > s[i-1], s[i] >= s[i+1]) with both neighbours inside the gate, above the noise floor.
//  2. From there outwards (entries r+1, r+2, ...) and inwards (r-1, ..., 0), each entry's
//     predicted time is the line through the last (up to) 5 tracked arrivals against distance
//     (through the reference arrival with the speed v_guess while there is only one). The pick is
//     the lobe top (local maximum inside the gate, at least min_height_ratio x the height of the
//     entry tracked before it, above the noise floor) nearest that time, if it lies within
//     tolerance = max(tolerance_steps x the predicted travel time from the previous tracked entry,
//     2 sample intervals); else the entry is "lost" (NaN) and the prediction goes on from the
//     tracked ones. After max_gap lost entries in a row the track ends: the entries beyond are lost.
//  3. Time and height come from the parabola through the top sample and its neighbours.
// Threshold: on the tracked lobe's rising flank, the last upward crossing of threshold_fraction x
// the lobe's height before its top (rising_crossing, arrival_picks.hpp); NaN if the flank starts
// before the gate.
// Front (front_pick): the onset of the first lobe, the last upward crossing of front_fraction x
// the first lobe's height before its top, the first lobe being the precursor pick (arrival_picks.hpp:
// the first lobe top above the noise); NaN if that flank starts before the gate. A level crossing
// of a fixed small level would not do: the lattice's exponentially small foot runs ahead of every
// wave (at 1 % of the largest compression the monodisperse case crosses before the gate at every
// layer from 50 to 150), and the crossing speed would depend on the level.
#include <cstddef>
#include <functional>
#include <limits>
#include <span>
#include <vector>

namespace granwave::analysis {

struct TrackSettings {
  long reference_entry = 50;       // entries from the source
  double tolerance_steps = 2.0;    // search half-width in travel times between tracked entries
  double min_height_ratio = 0.5;   // a candidate top >= this x the height tracked before it
  int max_gap = 3;                 // lost entries in a row that end the track
  double threshold_fraction = 0.1; // threshold pick: level = this x the tracked lobe's height
  double gate_margin = 1.05;       // earliest = distance / (gate_margin x v_max)
  double front_fraction = 0.1;     // front: onset at this x the first lobe's height
};

enum class PickStatus : unsigned char { found = 0, not_reached = 1, lost = 2 };

struct TrackedPicks {
  static constexpr double nan = std::numeric_limits<double>::quiet_NaN();

  std::size_t reference = 0;       // the reference entry used
  bool tracked = false;            // a lobe was found at the reference
  std::vector<double> lobe_time, lobe_height;   // [entries] [s], [Pa]; NaN where not found
  std::vector<PickStatus> lobe_status;
  std::vector<double> threshold_time;           // [entries] [s]
  std::size_t not_reached = 0;     // entries whose gate holds nothing above the noise
  std::size_t lost = 0;            // entries reached whose lobe was not found
};

// signal(e) returns entry e's samples (nt of them). Throws granwave::Error for inconsistent sizes
// or settings out of range (tolerance_steps > 0; min_height_ratio, threshold_fraction and
// front_fraction in (0, 1]; gate_margin >= 1, max_gap >= 1, v_guess > 0).
TrackedPicks track_main_lobe(std::span<const double> time, const std::function<std::span<const double>(std::size_t)>& signal,
                             std::span<const double> distance, std::span<const double> earliest,
                             std::span<const double> t_reflect, std::span<const double> noise_floor, double v_guess,
                             const TrackSettings& settings = {});

// The front of one layer: the onset of its first lobe (above), given the sample of the lobe's top
// and its height, and the gate's first sample. NaN for no lobe (first_top < 0).
double front_pick(std::span<const double> time, std::span<const double> s, std::ptrdiff_t first_top, double height,
                  std::size_t gate_first, const TrackSettings& settings = {});

}  // namespace granwave::analysis
