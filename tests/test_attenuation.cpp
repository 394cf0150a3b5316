// Attenuation, cut-off frequency and band peaks of the main pulse, on a synthetic plane wave whose
// spectrum decays as exp(-alpha(f) z) with a known alpha(f).
#include <gtest/gtest.h>

#include <cmath>
#include <numbers>
#include <vector>

#include "granwave/analysis/attenuation.hpp"
#include "granwave/core/error.hpp"

using namespace granwave::analysis;

namespace {

constexpr double kPi = std::numbers::pi;

// s(t, z) = sum_f 2 G(f) exp(-alpha(f) z) cos(2 pi f (t - t0 - z / v)) df: a Gaussian band around
// 12 kHz that travels at v without dispersion and loses alpha(f) = alpha0 f / f0 per metre.
struct DecayingWave {
  double v = 200.0, t0 = 200e-6, d = 1.4135e-3, dt = 1e-6;
  double alpha0 = 3.0, f0 = 10e3;  // [1/m] at [Hz]
  double fc = 12e3, width = 6e3;   // the band [Hz]
  std::size_t entries = 200, samples = 1800;

  double alpha(double f) const { return alpha0 * f / f0; }
  double band(double f) const { return std::exp(-0.5 * (f - fc) * (f - fc) / (width * width)); }
  std::vector<double> trace(std::size_t n) const {
    const double z = static_cast<double>(n) * d, df = 100.0;
    std::vector<double> s(samples, 0.0);
    for (double f = df; f < 60e3; f += df) {
      const double a = 2.0 * band(f) * std::exp(-alpha(f) * z) * df;
      for (std::size_t i = 0; i < samples; ++i) s[i] += a * std::cos(2.0 * kPi * f * (static_cast<double>(i) * dt - t0 - z / v));
    }
    return s;
  }
};

}  // namespace

TEST(Attenuation, APlaneWaveThatDecaysAsExpOfMinusAlphaZGivesBackItsAlphaWithinOnePercent) {
  const DecayingWave w;
  std::vector<std::vector<double>> s(w.entries);
  std::vector<double> time(w.samples), z(w.entries), arrival(w.entries), cut(w.entries, 1.0);
  for (std::size_t i = 0; i < w.samples; ++i) time[i] = static_cast<double>(i) * w.dt;
  for (std::size_t n = 0; n < w.entries; ++n) {
    z[n] = static_cast<double>(n) * w.d;
    arrival[n] = w.t0 + z[n] / w.v;
  }
  for (std::size_t n = 40; n < 160; ++n) s[n] = w.trace(n);  // the entries the fit and the checks read
  for (std::size_t n = 0; n < w.entries; ++n)
    if (s[n].empty()) arrival[n] = std::nan("");  // no pulse: no spectrum
  const Attenuation a = attenuation(
      time, [&](std::size_t n) { return std::span<const double>(s[n]); }, z, arrival, cut, 50, 151, w.v);
  EXPECT_EQ(a.used, 101u);
  int checked = 0;
  for (std::size_t k = 0; k < a.frequencies; ++k) {
    const double f = a.frequency[k];
    if (f < 4e3 || f > 22e3) continue;  // where the band holds the pulse (> 1e-2 of its peak)
    EXPECT_NEAR(a.alpha[k], w.alpha(f), 0.01 * w.alpha(f)) << f << " Hz";
    EXPECT_NEAR(a.q[k], kPi * f / (a.alpha[k] * w.v), 1e-12 * a.q[k]);
    ++checked;
  }
  EXPECT_GT(checked, 30);  // bins 488 Hz apart (a 300 us window padded to 2048 samples)
  EXPECT_NEAR(a.alpha_at(10e3), w.alpha(10e3), 0.01 * w.alpha(10e3));

  // cut-off at entry 100: A(f) = G(f) exp(-alpha(f) z) falls 20 dB below its largest value at f <= 5 kHz
  const double zc = z[100];
  auto level = [&](double f) { return w.band(f) * std::exp(-w.alpha(f) * zc); };
  double reference = 0.0;
  for (std::size_t k = 0; k < a.frequencies && a.frequency[k] <= 5e3; ++k) reference = std::max(reference, level(a.frequency[k]));
  double lo = 5e3, hi = 60e3;  // bisection for level(f) = reference / 10
  for (int i = 0; i < 60; ++i) (level(0.5 * (lo + hi)) > 0.1 * reference ? lo : hi) = 0.5 * (lo + hi);
  EXPECT_NEAR(a.cutoff_frequency[100], lo, 50.0);
  // the band's peak: the maximum of G(f) exp(-alpha0 f z / f0), at fc - width^2 alpha0 z / f0
  EXPECT_NEAR(a.band_peak[100 * 2 + 0], w.fc - w.width * w.width * w.alpha0 * zc / w.f0, 50.0);
  EXPECT_TRUE(std::isnan(a.band_peak[100 * 2 + 1]));  // nothing peaks inside 25-45 kHz: the flank of the band
  EXPECT_TRUE(std::isnan(a.cutoff_frequency[10]));    // no pulse there
}

TEST(Attenuation, AWindowOfTooFewSamplesGivesNoSpectraAndSaysWhy) {
  const std::vector<double> t = {0.0, 1e-4, 2e-4, 3e-4, 4e-4}, one = {0.0}, lobe = {2e-4};
  auto signal = [&](std::size_t) { return std::span<const double>(t); };
  const Attenuation a = attenuation(t, signal, one, lobe, one, 0, 1, 200.0);  // 300 us: 3 samples of 100 us
  EXPECT_EQ(a.entries, 0u);
  EXPECT_NE(a.why_not.find("attenuation_window"), std::string::npos) << a.why_not;
  EXPECT_TRUE(std::isnan(a.alpha_at(10e3)));
}

TEST(Attenuation, SettingsOutOfRangeNameTheSetting) {
  const std::vector<double> t = {0.0, 1e-6, 2e-6}, one = {0.0};
  auto signal = [&](std::size_t) { return std::span<const double>(t); };
  AttenuationSettings bad;
  bad.taper = 0.7;
  try {
    attenuation(t, signal, one, one, one, 0, 1, 200.0, bad);
    FAIL() << "accepted taper 0.7";
  } catch (const granwave::Error& e) {
    EXPECT_NE(std::string(e.what()).find("attenuation_taper"), std::string::npos) << e.what();
  }
}
