// The analysis room's arrival picks and speed fits on signals built by hand: the prominence
// rule against a signal made to defeat it, the noise floor, the reflection cut-off, an onset
// inside the peak's own sample; the median step, the slope's standard error and the sign of the
// time residuals against closed forms.
#include <gtest/gtest.h>

#include <cmath>
#include <vector>

#include "granwave/analysis/arrival_picks.hpp"
#include "granwave/analysis/speed_fit.hpp"

using namespace granwave::analysis;

namespace {

std::vector<double> sample_times(std::size_t n, double dt) {
  std::vector<double> t(n);
  for (std::size_t i = 0; i < n; ++i) t[i] = static_cast<double>(i) * dt;
  return t;
}

}  // namespace

TEST(AnalysisPicks, AShoulderThatDipsLessThanTheProminenceIsNotTheFirstPeak) {
  // Rises to a shoulder of 0.7 (above half the maximum), dips by 0.05 (half the prominence of
  // 0.1 x 1.0), rises to the real top 1.0 at sample 30, then falls away: the first peak is the
  // top. Deepen the dip to 0.2 and the shoulder becomes the first peak.
  const double dt = 1e-6;
  const auto t = sample_times(60, dt);
  for (double dip : {0.05, 0.2}) {
    std::vector<double> s(60, 0.0);
    for (std::size_t i = 0; i < 60; ++i) {
      const double x = static_cast<double>(i);
      if (i <= 10) s[i] = 0.07 * x;                             // to the shoulder 0.7 at 10
      else if (i <= 15) s[i] = 0.7 - dip * (x - 10) / 5;        // the dip, down to 0.7 - dip at 15
      else if (i <= 30) s[i] = 0.7 - dip + (0.3 + dip) * (x - 15) / 15;  // up to 1.0 at 30
      else s[i] = std::max(0.0, 1.0 - 0.05 * (x - 30));        // falling
    }
    const ArrivalPick p = pick_arrival(t, s, 1.0);
    ASSERT_TRUE(p.peak_found) << "dip " << dip;
    EXPECT_EQ(p.peak_index, dip < 0.1 ? 30 : 10) << "dip " << dip;
  }
}

TEST(AnalysisPicks, TheNoiseFloorIsAFractionOfTheLargestMagnitudeEvenWhenThatIsATension) {
  // A deep tension trough (-10) after a small compression lobe (1) and, before both, a bump of
  // 0.005: below the floor 1e-3 x 10 = 0.01, so it is no precursor; the lobe is.
  const double dt = 1e-6;
  const auto t = sample_times(200, dt);
  std::vector<double> s(200, 0.0);
  for (std::size_t i = 0; i < 200; ++i) {
    const double x = static_cast<double>(i);
    s[i] = 0.005 * std::exp(-0.5 * std::pow((x - 30) / 3, 2)) + 1.0 * std::exp(-0.5 * std::pow((x - 80) / 5, 2)) -
           10.0 * std::exp(-0.5 * std::pow((x - 130) / 5, 2));
  }
  const ArrivalPick p = pick_arrival(t, s, 1.0);
  EXPECT_DOUBLE_EQ(p.max_abs, 10.0 * std::exp(0.0));
  EXPECT_NEAR(p.max_compression, 1.0, 1e-12);
  EXPECT_NEAR(p.noise_floor, 0.01, 1e-12);
  ASSERT_TRUE(p.precursor_found);
  EXPECT_EQ(p.precursor_index, 80) << "the 0.005 bump lies below the floor";
}

TEST(AnalysisPicks, ASampleAtExactlyTheReflectionTimeIsLeftOut) {
  const double dt = 1e-6;
  const auto t = sample_times(100, dt);
  std::vector<double> s(100, 0.0);
  for (std::size_t i = 0; i < 100; ++i) s[i] = std::exp(-0.5 * std::pow((static_cast<double>(i) - 40) / 4, 2));
  EXPECT_EQ(pick_arrival(t, s, t[60]).samples, 60u);  // t < t_reflect: samples 0 .. 59
  EXPECT_EQ(pick_arrival(t, s, t[60] + 0.5 * dt).samples, 61u);
  // A lobe whose confirming drop would come only at t_reflect is cut off: the top at sample 40
  // (height 1) has dropped by 0.1 first at sample 42 (0.8825); with t_reflect = t[42] that
  // sample is not looked at.
  EXPECT_FALSE(pick_arrival(t, s, t[42]).peak_found);
  EXPECT_TRUE(pick_arrival(t, s, t[43]).peak_found);
}

TEST(AnalysisPicks, AnOnsetWithinTheSampleOfThePeakIsInterpolatedBeforeThePeak) {
  // Zero up to sample 9, the top (1) at sample 10, then falling: the 10% level is crossed
  // between samples 9 and 10, the last interval before the peak.
  const double dt = 1e-6;
  const auto t = sample_times(30, dt);
  std::vector<double> s(30, 0.0);
  s[10] = 1.0;
  for (std::size_t i = 11; i < 30; ++i) s[i] = std::max(0.0, 0.5 - 0.1 * static_cast<double>(i - 11));
  const ArrivalPick p = pick_arrival(t, s, 1.0);
  ASSERT_TRUE(p.peak_found);
  EXPECT_EQ(p.peak_index, 10);
  ASSERT_TRUE(p.threshold_found);
  const double level = 0.1 * p.peak_height;
  EXPECT_NEAR(p.threshold_time, t[9] + level * dt, 1e-18);
}

TEST(AnalysisSpeedFit, TheMedianStepOfAnEvenCountIsTheMeanOfTheTwoMiddleOnes) {
  const std::vector<double> z{0.0, 1.0, 2.0, 3.0, 4.0};
  const std::vector<double> t{0.0, 1e-6, 3e-6, 6e-6, 16e-6};  // steps 1, 2, 3, 10 us
  SpeedFitSettings all;
  all.first = 0;
  all.last = 5;
  all.jump_factor = 100.0;
  const SpeedFit fit = fit_speed(z, t, all);
  ASSERT_TRUE(fit.ok);
  EXPECT_NEAR(fit.median_step, 2.5e-6, 1e-18);
}

TEST(AnalysisSpeedFit, TheSpeedErrorIsTheStandardErrorOfTheLeastSquaresSlope) {
  // z = v t + noise at four points; s_v = sqrt(sum r^2 / (n - 2) / sum (t - mean t)^2).
  const std::vector<double> t{0.0, 1e-5, 2e-5, 3e-5};
  const std::vector<double> z{0.0, 1.1e-3, 1.9e-3, 3.2e-3};
  SpeedFitSettings all;
  all.first = 0;
  all.last = 4;
  const SpeedFit fit = fit_speed(z, t, all);
  ASSERT_TRUE(fit.ok);
  // The closed form, summed here: v = Stz / Stt, b = mean z - v mean t (v = 104 m/s, b = -10 um).
  double tm = 0.0, zm = 0.0;
  for (int i = 0; i < 4; ++i) tm += t[i] / 4, zm += z[i] / 4;
  double stt = 0.0, stz = 0.0;
  for (int i = 0; i < 4; ++i) stt += (t[i] - tm) * (t[i] - tm), stz += (t[i] - tm) * (z[i] - zm);
  const double v = stz / stt, b = zm - v * tm;
  ASSERT_NEAR(v, 104.0, 1e-9);
  double ss = 0.0;
  for (int i = 0; i < 4; ++i) ss += std::pow(z[i] - (v * t[i] + b), 2);
  EXPECT_NEAR(fit.speed, v, 1e-9);
  EXPECT_NEAR(fit.intercept, b, 1e-15);
  EXPECT_NEAR(fit.speed_error, std::sqrt(ss / 2.0 / stt), 1e-9);  // n - 2 = 2 degrees of freedom
  EXPECT_NEAR(fit.rms_residual_position, std::sqrt(ss / 4.0), 1e-15);
}

TEST(AnalysisSpeedFit, ALatePickHasAPositiveTimeResidual) {
  std::vector<double> z(20), t(20);
  for (std::size_t i = 0; i < 20; ++i) z[i] = 1e-3 * static_cast<double>(i), t[i] = z[i] / 200.0;
  t[12] += 2e-6;  // late
  SpeedFitSettings all;
  all.first = 0;
  all.last = 20;
  const SpeedFit fit = fit_speed(z, t, all);
  ASSERT_TRUE(fit.ok);
  EXPECT_GT(fit.residual_time[12], 1e-6);
  EXPECT_EQ(fit.max_residual_entry, 12u);
  for (std::size_t i = 0; i < 20; ++i) {
    const double rz = z[i] - (fit.speed * t[i] + fit.intercept);
    EXPECT_NEAR(fit.residual_time[i], -rz / fit.speed, 1e-18) << "entry " << i;
  }
}
