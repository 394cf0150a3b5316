#pragma once
// Travel speed from arrival picks: least-squares line through (t_n, z_n) over a range of layers,
// and a detector for steps in the arrival-time sequence.
//
// Input, one entry per layer, ordered by distance from the source (entry 0 = the source layer):
// position z_n [m] (distance from the source, or any coordinate growing along the path) and arrival
// time t_n [s]; t_n = NaN marks a layer whose pick was not found, which is skipped. The fit uses the
// entries n in [first, last) (negative values count from the end, as in Python: last = -10 stops 10
// entries before the end), so that it leaves out the layers nearest the source (near-field, not yet
// a developed front) and those nearest the far boundary (window cut by the reflection).
//
// Fit: z = speed * t + intercept, ordinary least squares with t as the abscissa. speed = dz/dt
// [m/s]; speed_error its standard error, sqrt(sum r^2 / (n - 2) / sum (t - mean t)^2) [m/s].
// Residuals are reported both in position, r_z = z - (speed t + intercept) [m], and in time,
// r_t = t - (z - intercept)/speed = -r_z/speed [s] (how early/late the pick is against the line).
//
// Step detector: a pick that jumps from one lobe of the front to the next moves the arrival time
// by a lobe period, several times the layer-to-layer travel time. With the used entries
// n_0 < n_1 < ..., the successive differences g_i = (t_{i+1} - t_i)/(n_{i+1} - n_i) have a
// median m (the travel time per layer); step_i = (t_{i+1} - t_i) - m (n_{i+1} - n_i) is the
// excess, and a step is reported at entry n_{i+1} when |step_i| > jump_factor |m|. A lobe jump
// over a few layers shows as a pair of steps of opposite sign.
#include <cstddef>
#include <limits>
#include <span>
#include <vector>

namespace granwave::analysis {

struct SpeedFitSettings {
  long first = 10;           // first entry used (entries nearer the source are left out)
  long last = -10;           // one past the last entry used; < 0 counts from the end
  double jump_factor = 3.0;  // step when |excess arrival-time difference| > jump_factor x median
};

struct ArrivalStep {
  std::size_t entry = 0;  // first entry after the step
  double size = 0.0;      // excess time difference [s]: > 0 the picks jump later (next lobe)
};

struct SpeedFit {
  static constexpr double nan = std::numeric_limits<double>::quiet_NaN();

  bool ok = false;                   // at least 3 used entries with distinct times
  std::size_t first = 0, last = 0;   // the entry range [first, last) after resolving negatives
  std::size_t used = 0;              // entries in the range with a finite time
  double speed = nan;                // dz/dt [m/s]
  double speed_error = nan;          // standard error of the slope [m/s]
  double intercept = nan;            // z at t = 0 [m]
  double rms_residual_position = nan;    // [m]
  double max_residual_position = nan;    // largest |r_z| [m]
  double max_residual_time = nan;        // the same residual in time, |r_z| / speed [s]
  std::size_t max_residual_entry = 0;    // where it is
  std::vector<double> residual_time;     // r_t per entry [s]; NaN outside the range or unused

  double median_step = nan;          // median arrival-time difference per entry [s]
  std::vector<ArrivalStep> steps;    // every step found, in order
  bool step_detected = false;
  std::size_t step_entry = 0;        // the largest step: first entry after it
  double step_size = nan;            // and its excess [s]
};

// Throws granwave::Error if position and time differ in length or jump_factor <= 0.
SpeedFit fit_speed(std::span<const double> position, std::span<const double> time, const SpeedFitSettings& settings = {});

}  // namespace granwave::analysis
