#include "granwave/analysis/arrival_picks.hpp"

#include <algorithm>
#include <cmath>
#include <fmt/format.h>

#include "granwave/analysis/parabola.hpp"
#include "granwave/core/error.hpp"

namespace granwave::analysis {

namespace {

// First sample i in [1, n-2] that is a local maximum with s[i] >= level and is followed, before s
// exceeds s[i], by a sample <= s[i] - prominence. -1 if none is confirmed within the n samples.
std::ptrdiff_t first_lobe_top(std::span<const double> s, std::size_t n, double level, double prominence) {
  std::size_t i = 1;
  while (i + 1 < n) {
    if (s[i] > s[i - 1] && s[i] >= s[i + 1] && s[i] >= level) {
      std::size_t j = i + 1;
      for (; j < n; ++j) {
        if (s[j] > s[i]) break;                       // a higher point of the same lobe follows
        if (s[j] <= s[i] - prominence) return static_cast<std::ptrdiff_t>(i);  // confirmed
      }
      if (j == n) return -1;  // neither rose nor dropped before the end: cut off, unconfirmed
      i = j;                  // continue from the higher sample
      continue;
    }
    ++i;
  }
  return -1;
}

Vertex refine(std::span<const double> t, std::span<const double> s, std::size_t i) {
  return parabola_vertex(t[i - 1], s[i - 1], t[i], s[i], t[i + 1], s[i + 1]);
}

void check_fraction(double v, const char* name) {
  if (!(v > 0.0 && v <= 1.0)) throw Error(fmt::format("pick settings: {} = {} must be in (0, 1]", name, v));
}

}  // namespace

ArrivalPick pick_arrival(std::span<const double> time, std::span<const double> s, double t_reflect,
                         const PickSettings& settings) {
  if (time.size() != s.size()) {
    throw Error(fmt::format("pick_arrival: {} times but {} stress samples; give one stress value per time", time.size(), s.size()));
  }
  if (std::isnan(t_reflect)) throw Error("pick_arrival: t_reflect is NaN; give the cut-off time in seconds (or +inf)");
  check_fraction(settings.peak_fraction, "peak_fraction");
  check_fraction(settings.prominence_fraction, "prominence_fraction");
  check_fraction(settings.threshold_fraction, "threshold_fraction");
  check_fraction(settings.noise_fraction, "noise_fraction");
  if (!(settings.noise_floor >= 0.0) || !std::isfinite(settings.noise_floor)) {
    throw Error(fmt::format("pick settings: noise_floor = {} must be a finite value >= 0 [Pa]", settings.noise_floor));
  }

  ArrivalPick pick;
  const std::size_t n = static_cast<std::size_t>(std::lower_bound(time.begin(), time.end(), t_reflect) - time.begin());
  pick.samples = n;
  if (n == 0) return pick;
  double smax = s[0], amax = std::abs(s[0]);
  for (std::size_t i = 1; i < n; ++i) smax = std::max(smax, s[i]), amax = std::max(amax, std::abs(s[i]));
  pick.max_compression = smax;
  pick.max_abs = amax;
  pick.noise_floor = std::max(settings.noise_fraction * amax, settings.noise_floor);
  if (n < 3) return pick;

  // Precursor: first confirmed local maximum above the noise floor.
  if (pick.noise_floor > 0.0) {
    const std::ptrdiff_t i = first_lobe_top(s, n, pick.noise_floor, pick.noise_floor);
    if (i > 0) {
      const Vertex v = refine(time, s, static_cast<std::size_t>(i));
      pick.precursor_found = true;
      pick.precursor_index = i;
      pick.precursor_time = v.x;
      pick.precursor_height = v.y;
    }
  }

  if (!(smax > 0.0)) return pick;  // no compression at all
  const std::ptrdiff_t ip = first_lobe_top(s, n, settings.peak_fraction * smax, settings.prominence_fraction * smax);
  if (ip < 0) return pick;
  const Vertex v = refine(time, s, static_cast<std::size_t>(ip));
  pick.peak_found = true;
  pick.peak_index = ip;
  pick.peak_time = v.x;
  pick.peak_height = v.y;

  // Threshold: first upward crossing of the level, from the start up to the first peak.
  const double level = settings.threshold_fraction * v.y;
  if (s[0] >= level) return pick;  // above the level from the first sample: no onset to pick
  for (std::size_t j = 1; j <= static_cast<std::size_t>(ip); ++j) {
    if (s[j] >= level) {
      const double f = (level - s[j - 1]) / (s[j] - s[j - 1]);
      pick.threshold_found = true;
      pick.threshold_time = time[j - 1] + f * (time[j] - time[j - 1]);
      break;
    }
  }
  return pick;
}

double rising_crossing(std::span<const double> time, std::span<const double> s, std::size_t top, double level,
                       std::size_t first) {
  if (top >= s.size() || top >= time.size() || !(s[top] >= level)) return ArrivalPick::nan;
  std::size_t j = top;
  while (j > first && s[j - 1] >= level) --j;
  if (j <= first) return ArrivalPick::nan;  // the flank starts before `first`
  const double f = (level - s[j - 1]) / (s[j] - s[j - 1]);
  return time[j - 1] + f * (time[j] - time[j - 1]);
}

int gate_pick(ArrivalPick& pick, double earliest) {
  int removed = 0;
  const double floor = std::isfinite(pick.noise_floor) ? pick.noise_floor : 0.0;
  if (pick.peak_found && (pick.peak_time < earliest || !(pick.peak_height > floor))) {
    pick.peak_found = false, pick.peak_time = pick.peak_height = ArrivalPick::nan, pick.peak_index = -1;
    ++removed;
  }
  if (pick.threshold_found && (!pick.peak_found || pick.threshold_time < earliest)) {
    pick.threshold_found = false, pick.threshold_time = ArrivalPick::nan;
    ++removed;
  }
  if (pick.precursor_found && (pick.precursor_time < earliest || !(pick.precursor_height > floor))) {
    pick.precursor_found = false, pick.precursor_time = pick.precursor_height = ArrivalPick::nan, pick.precursor_index = -1;
    ++removed;
  }
  return removed;
}

}  // namespace granwave::analysis
