// The main-lobe tracker, the front and the gates, on pulse trains built by hand: a dispersive
// train whose small first lobe grows until the first-peak rule jumps to it, a wave that does not
// reach the far layers before the record ends, and noise ahead of the gate.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdint>
#include <vector>

#include "granwave/analysis/arrival_picks.hpp"
#include "granwave/analysis/lobe_tracker.hpp"
#include "granwave/analysis/speed_fit.hpp"
#include "granwave/core/error.hpp"

using namespace granwave::analysis;

namespace {

double gauss(double x, double sigma) { return std::exp(-0.5 * x * x / (sigma * sigma)); }

// Layer n at z_n = n d. Two compressive lobes with a tension lobe between them: the first
// (height first(z)) travels at v_first, the main one (height 1) at v_main and starts 40 us
// behind. Optional uniform noise (a fixed linear congruential sequence).
struct Train {
  double d = 1.4135e-3, dt = 1e-6, sigma = 4e-6;
  double v_first = 219.0, v_main = 210.0;
  double first_near = 0.2, first_far = 0.9;  // first-lobe height at entry 0 and at the last entry
  double noise = 0.0;
  std::size_t entries = 200, samples = 1500;

  std::vector<double> time() const {
    std::vector<double> t(samples);
    for (std::size_t i = 0; i < samples; ++i) t[i] = static_cast<double>(i) * dt;
    return t;
  }
  double first_height(std::size_t n) const {
    return first_near + (first_far - first_near) * static_cast<double>(n) / static_cast<double>(entries - 1);
  }
  std::vector<std::vector<double>> signals() const {
    std::vector<std::vector<double>> s(entries, std::vector<double>(samples));
    std::uint64_t state = 7;
    for (std::size_t n = 0; n < entries; ++n) {
      const double z = static_cast<double>(n) * d;
      const double t1 = 20e-6 + z / v_first, t2 = 60e-6 + z / v_main;
      for (std::size_t i = 0; i < samples; ++i) {
        const double t = static_cast<double>(i) * dt;
        state = state * 6364136223846793005ULL + 1442695040888963407ULL;
        const double u = static_cast<double>(state >> 11) * 0x1.0p-53 * 2.0 - 1.0;
        s[n][i] = first_height(n) * gauss(t - t1, sigma) - 0.5 * gauss(t - 0.5 * (t1 + t2), sigma) +
                  gauss(t - t2, sigma) + noise * u;
      }
    }
    return s;
  }
};

struct Inputs {
  std::vector<double> distance, earliest, cut, floor;
};

Inputs inputs_of(const Train& tr, double v_max, double record_end, double floor) {
  Inputs in;
  for (std::size_t n = 0; n < tr.entries; ++n) {
    in.distance.push_back(static_cast<double>(n) * tr.d);
    in.earliest.push_back(in.distance.back() / (1.05 * v_max));
    in.cut.push_back(record_end);
    in.floor.push_back(floor);
  }
  return in;
}

}  // namespace

TEST(LobeTracking, TheTrackerFollowsTheMainLobeWhereTheFirstPeakRuleJumpsToTheGrowingFirstLobe) {
  const Train tr;
  const auto t = tr.time();
  const auto s = tr.signals();
  const Inputs in = inputs_of(tr, tr.v_first, 1.0, 1e-3);
  const TrackedPicks picks = track_main_lobe(
      t, [&](std::size_t n) { return std::span<const double>(s[n]); }, in.distance, in.earliest, in.cut, in.floor, 200.0);
  ASSERT_TRUE(picks.tracked);
  EXPECT_EQ(picks.reference, 50u);
  EXPECT_EQ(picks.not_reached, 0u);
  EXPECT_EQ(picks.lost, 0u);
  // every entry on the main lobe, to a fraction of a sample
  for (std::size_t n = 0; n < tr.entries; ++n) {
    ASSERT_EQ(picks.lobe_status[n], PickStatus::found) << "entry " << n;
    EXPECT_NEAR(picks.lobe_time[n], 60e-6 + in.distance[n] / tr.v_main, 0.1 * tr.dt) << "entry " << n;
  }
  SpeedFitSettings window{50, 151, 3.0};
  const SpeedFit lobe = fit_speed(in.distance, picks.lobe_time, window);
  ASSERT_TRUE(lobe.ok);
  EXPECT_EQ(lobe.used, 101u);
  EXPECT_LT(std::abs(lobe.speed - tr.v_main) / tr.v_main, 1e-3);
  EXPECT_FALSE(lobe.step_detected);

  // the first-peak rule on the same layers takes the first lobe once it passes half the main
  // one, and its fit reports the jump
  std::vector<double> first_peak(tr.entries);
  for (std::size_t n = 0; n < tr.entries; ++n) first_peak[n] = pick_arrival(t, s[n], 1.0).peak_time;
  std::size_t jump = 0;  // first_height(n) >= 0.5 from here (entry 86)
  while (tr.first_height(jump) < 0.5) ++jump;
  ASSERT_GT(jump, 60u);
  const SpeedFit old = fit_speed(in.distance, first_peak, SpeedFitSettings{10, 190, 3.0});
  ASSERT_TRUE(old.ok);
  EXPECT_TRUE(old.step_detected);
  EXPECT_NEAR(static_cast<double>(old.step_entry), static_cast<double>(jump), 1.0);
  EXPECT_LT(old.step_size, -30e-6);  // earlier by about the lobes' separation
}

TEST(LobeTracking, LayersTheWaveDoesNotReachBeforeTheRecordEndsAreNotReachedNotFound) {
  // The record ends at 600 us: the main lobe reaches entry n at 60 us + n d / 210 m/s, so from
  // entry 81 on it is not in the record; the first lobe leaves it after entry ~90. The layers
  // beyond hold only noise (1e-3), below the floor (5e-3).
  Train tr;
  tr.noise = 1e-3;
  tr.samples = 600;
  const auto t = tr.time();
  const auto s = tr.signals();
  const Inputs in = inputs_of(tr, tr.v_first, 1.0, 5e-3);
  const TrackedPicks picks = track_main_lobe(
      t, [&](std::size_t n) { return std::span<const double>(s[n]); }, in.distance, in.earliest, in.cut, in.floor, 200.0);
  ASSERT_TRUE(picks.tracked);
  std::size_t not_reached = 0, found = 0;
  for (std::size_t n = 0; n < tr.entries; ++n) {
    const double main_top = 60e-6 + in.distance[n] / tr.v_main;
    found += picks.lobe_status[n] == PickStatus::found;
    if (main_top + 1.5 * tr.dt < t.back()) {  // the top sample and the one after it are recorded
      EXPECT_EQ(picks.lobe_status[n], PickStatus::found) << "entry " << n;
      EXPECT_NEAR(picks.lobe_time[n], main_top, 0.1 * tr.dt) << "entry " << n;
    } else if (main_top > t.back()) {
      EXPECT_NE(picks.lobe_status[n], PickStatus::found) << "entry " << n;
      EXPECT_TRUE(std::isnan(picks.lobe_time[n])) << "entry " << n;
      EXPECT_TRUE(std::isnan(picks.threshold_time[n])) << "entry " << n;
    }
    const double first_foot = 20e-6 + in.distance[n] / tr.v_first - 4.0 * tr.sigma;
    if (first_foot > t.back()) {
      EXPECT_EQ(picks.lobe_status[n], PickStatus::not_reached) << "entry " << n;
      ++not_reached;
    }
  }
  EXPECT_GT(not_reached, 90u);
  EXPECT_GE(picks.not_reached, not_reached);
  EXPECT_GE(found, 80u);
  EXPECT_EQ(picks.not_reached + picks.lost + found, tr.entries);

  // the first-peak rule on a noise-only layer "finds" a bump of the noise; the gate takes it out
  ArrivalPick noise_only = pick_arrival(t, s[150], 1.0);
  ASSERT_TRUE(noise_only.peak_found);
  noise_only.noise_floor = 5e-3;
  EXPECT_GE(gate_pick(noise_only, in.earliest[150]), 1);
  EXPECT_FALSE(noise_only.peak_found);
  EXPECT_TRUE(std::isnan(noise_only.peak_time));
}

TEST(LobeTracking, APickEarlierThanTheFastestWaveCanArriveIsGatedOut) {
  // A bump at 20 us on a layer 100 mm from the source: 218 m/s needs 459 us to get there.
  const std::size_t nt = 800;
  std::vector<double> t(nt), s(nt, 0.0);
  for (std::size_t i = 0; i < nt; ++i) {
    t[i] = 1e-6 * static_cast<double>(i);
    s[i] = 0.3 * gauss(t[i] - 20e-6, 4e-6) + gauss(t[i] - 500e-6, 4e-6);
  }
  ArrivalPick p = pick_arrival(t, s, 1.0);
  ASSERT_TRUE(p.precursor_found);
  EXPECT_NEAR(p.precursor_time, 20e-6, 0.1e-6);
  const double earliest = 0.1 / (1.05 * 218.0);
  EXPECT_GE(gate_pick(p, earliest), 1);
  EXPECT_FALSE(p.precursor_found);
  EXPECT_TRUE(p.peak_found);  // the real lobe at 500 us stays
  EXPECT_NEAR(p.peak_time, 500e-6, 0.1e-6);
  // the front: the onset of the first lobe inside the gate; a lobe whose flank starts before
  // the gate has none
  const auto gate_first = static_cast<std::size_t>(std::ceil(earliest / 1e-6));
  const double front = front_pick(t, s, p.peak_index, p.peak_height, gate_first);
  EXPECT_NEAR(front, 500e-6 - 4e-6 * std::sqrt(2.0 * std::log(10.0)), 0.05e-6);
  EXPECT_TRUE(std::isnan(front_pick(t, s, p.peak_index, p.peak_height, p.peak_index - 2)));
}

TEST(LobeTracking, TrackerSettingsOutOfRangeNameTheSetting) {
  const std::vector<double> t = {0.0, 1e-6, 2e-6}, s = {0.0, 1.0, 0.0}, one = {0.0}, cut = {1.0}, floor = {0.1};
  auto signal = [&](std::size_t) { return std::span<const double>(s); };
  auto message = [&](TrackSettings settings, double v_guess) {
    try {
      track_main_lobe(t, signal, one, one, cut, floor, v_guess, settings);
    } catch (const granwave::Error& e) {
      return std::string(e.what());
    }
    return std::string();
  };
  TrackSettings bad;
  bad.gate_margin = 0.9;
  EXPECT_NE(message(bad, 200.0).find("gate_margin"), std::string::npos);
  bad = {};
  bad.max_gap = 0;
  EXPECT_NE(message(bad, 200.0).find("track_max_gap"), std::string::npos);
  bad = {};
  bad.front_fraction = 1.5;
  EXPECT_NE(message(bad, 200.0).find("front_fraction"), std::string::npos);
  EXPECT_NE(message({}, 0.0).find("speed guess"), std::string::npos);
  EXPECT_EQ(message({}, 200.0), "");
}
