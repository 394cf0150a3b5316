#include "granwave/analysis/lobe_tracker.hpp"

#include <algorithm>
#include <cmath>
#include <fmt/format.h>

#include "granwave/analysis/arrival_picks.hpp"
#include "granwave/analysis/parabola.hpp"
#include "granwave/core/error.hpp"

namespace granwave::analysis {

namespace {

// The samples [lo, hi) of an entry's gate.
struct Gate {
  std::size_t lo = 0, hi = 0;
};

Gate gate_of(std::span<const double> time, double earliest, double t_reflect) {
  const auto lo = std::lower_bound(time.begin(), time.end(), earliest) - time.begin();
  const auto hi = std::lower_bound(time.begin(), time.end(), t_reflect) - time.begin();
  return {static_cast<std::size_t>(lo), static_cast<std::size_t>(std::max(lo, hi))};
}

bool lobe_top(std::span<const double> s, const Gate& g, std::size_t i) {
  return i > g.lo && i + 1 < g.hi && s[i] > s[i - 1] && s[i] >= s[i + 1];
}

// The arrival predicted at distance d from the tracked (distance, time) pairs, the last ones
// nearest the entry: a least-squares line through the last (up to) 5.
double predict(const std::vector<double>& dist, const std::vector<double>& when, double d, double v_guess) {
  const std::size_t n = dist.size(), k = std::min<std::size_t>(n, 5);
  if (k == 1) return when[0] + std::abs(d - dist[0]) / v_guess * (d >= dist[0] ? 1.0 : -1.0);
  double dm = 0.0, tm = 0.0;
  for (std::size_t i = n - k; i < n; ++i) dm += dist[i], tm += when[i];
  dm /= static_cast<double>(k);
  tm /= static_cast<double>(k);
  double sdd = 0.0, sdt = 0.0;
  for (std::size_t i = n - k; i < n; ++i) sdd += (dist[i] - dm) * (dist[i] - dm), sdt += (dist[i] - dm) * (when[i] - tm);
  const double slope = sdd > 0.0 ? sdt / sdd : 1.0 / v_guess;
  return tm + slope * (d - dm);
}

void check_settings(const TrackSettings& s, double v_guess) {
  auto fraction = [](double v, const char* name) {
    if (!(v > 0.0 && v <= 1.0)) throw Error(fmt::format("analysis: {} = {} must be in (0, 1]", name, v));
  };
  fraction(s.min_height_ratio, "track_min_height_ratio");
  fraction(s.threshold_fraction, "lobe_threshold_fraction");
  fraction(s.front_fraction, "front_fraction");
  if (!(s.tolerance_steps > 0.0) || !std::isfinite(s.tolerance_steps))
    throw Error(fmt::format("analysis: track_tolerance_steps = {} must be a finite value > 0", s.tolerance_steps));
  if (!(s.gate_margin >= 1.0) || !std::isfinite(s.gate_margin))
    throw Error(fmt::format("analysis: gate_margin = {} must be >= 1 (it scales the fastest theory speed up)", s.gate_margin));
  if (s.max_gap < 1) throw Error(fmt::format("analysis: track_max_gap = {} must be >= 1", s.max_gap));
  if (s.reference_entry < 0) throw Error(fmt::format("analysis: reference_layer = {} must be >= 0", s.reference_entry));
  if (!(v_guess > 0.0) || !std::isfinite(v_guess))
    throw Error(fmt::format("analysis: the speed guess of the lobe tracker ({} m/s) must be > 0", v_guess));
}

}  // namespace

TrackedPicks track_main_lobe(std::span<const double> time, const std::function<std::span<const double>(std::size_t)>& signal,
                             std::span<const double> distance, std::span<const double> earliest,
                             std::span<const double> t_reflect, std::span<const double> noise_floor, double v_guess,
                             const TrackSettings& settings) {
  check_settings(settings, v_guess);
  const std::size_t ne = distance.size(), nt = time.size();
  if (earliest.size() != ne || t_reflect.size() != ne || noise_floor.size() != ne) {
    throw Error(fmt::format("track_main_lobe: {} distances but {} gate starts, {} cut-offs and {} noise floors; give one "
                            "of each per entry", ne, earliest.size(), t_reflect.size(), noise_floor.size()));
  }
  TrackedPicks out;
  out.lobe_time.assign(ne, TrackedPicks::nan);
  out.lobe_height.assign(ne, TrackedPicks::nan);
  out.lobe_status.assign(ne, PickStatus::not_reached);
  out.threshold_time.assign(ne, TrackedPicks::nan);
  if (ne == 0 || nt < 3) {
    out.not_reached = ne;
    return out;
  }
  const double dt = (time[nt - 1] - time[0]) / static_cast<double>(nt - 1);

  std::vector<Gate> gates(ne);
  std::vector<std::size_t> top(ne, 0);  // sample of each tracked lobe top
  for (std::size_t e = 0; e < ne; ++e) {
    const std::span<const double> s = signal(e);
    if (s.size() != nt) throw Error(fmt::format("track_main_lobe: entry {} has {} samples for {} times", e, s.size(), nt));
    gates[e] = gate_of(time, earliest[e], t_reflect[e]);
    const Gate& g = gates[e];
    bool reached = false;
    for (std::size_t i = g.lo; i < g.hi && !reached; ++i) reached = s[i] > noise_floor[e];
    if (!reached) {
      ++out.not_reached;
      continue;
    }
    out.lobe_status[e] = PickStatus::lost;  // until the track finds it
  }

  // the reference: the largest lobe top inside its gate
  const std::size_t r = std::min<std::size_t>(static_cast<std::size_t>(settings.reference_entry), ne - 1);
  out.reference = r;
  auto take = [&](std::size_t e, std::size_t i) {
    const std::span<const double> s = signal(e);
    const Vertex v = parabola_vertex(time[i - 1], s[i - 1], time[i], s[i], time[i + 1], s[i + 1]);
    out.lobe_time[e] = v.x;
    out.lobe_height[e] = v.y;
    out.lobe_status[e] = PickStatus::found;
    top[e] = i;
  };
  {
    const std::span<const double> s = signal(r);
    const Gate& g = gates[r];
    std::size_t best = 0;
    for (std::size_t i = g.lo; i < g.hi; ++i)
      if (lobe_top(s, g, i) && s[i] > noise_floor[r] && (best == 0 || s[i] > s[best])) best = i;
    if (best == 0) {
      // nothing to follow: every reached entry is lost
      for (std::size_t e = 0; e < ne; ++e) out.lost += out.lobe_status[e] == PickStatus::lost;
      return out;
    }
    take(r, best);
    out.tracked = true;
  }

  // follow it outwards, then inwards
  for (const int direction : {+1, -1}) {
    std::vector<double> dist = {distance[r]}, when = {out.lobe_time[r]};
    double height = out.lobe_height[r];
    int gap = 0;
    for (long e = static_cast<long>(r) + direction; e >= 0 && e < static_cast<long>(ne) && gap < settings.max_gap; e += direction) {
      const std::size_t k = static_cast<std::size_t>(e);
      if (out.lobe_status[k] == PickStatus::not_reached) {
        ++gap;
        continue;
      }
      const double predicted = predict(dist, when, distance[k], v_guess);
      const double tolerance = std::max(settings.tolerance_steps * std::abs(predicted - when.back()), 2.0 * dt);
      const std::span<const double> s = signal(k);
      const Gate& g = gates[k];
      std::size_t best = 0;
      double best_miss = 0.0;
      for (std::size_t i = g.lo; i < g.hi; ++i) {
        if (!lobe_top(s, g, i) || s[i] <= noise_floor[k] || s[i] < settings.min_height_ratio * height) continue;
        const double miss = std::abs(time[i] - predicted);
        if (miss <= tolerance && (best == 0 || miss < best_miss)) best = i, best_miss = miss;
      }
      if (best == 0) {
        ++gap;
        continue;
      }
      gap = 0;
      take(k, best);
      dist.push_back(distance[k]);
      when.push_back(out.lobe_time[k]);
      height = out.lobe_height[k];
    }
  }

  // the threshold pick on each tracked lobe's rising flank
  for (std::size_t e = 0; e < ne; ++e) {
    if (out.lobe_status[e] == PickStatus::lost) ++out.lost;
    if (out.lobe_status[e] != PickStatus::found) continue;
    out.threshold_time[e] = rising_crossing(time, signal(e), top[e], settings.threshold_fraction * out.lobe_height[e], gates[e].lo);
  }
  return out;
}

double front_pick(std::span<const double> time, std::span<const double> s, std::ptrdiff_t first_top, double height,
                  std::size_t gate_first, const TrackSettings& settings) {
  if (first_top < 0 || static_cast<std::size_t>(first_top) >= s.size() || !(height > 0.0)) return TrackedPicks::nan;
  return rising_crossing(time, s, static_cast<std::size_t>(first_top), settings.front_fraction * height, gate_first);
}

}  // namespace granwave::analysis
