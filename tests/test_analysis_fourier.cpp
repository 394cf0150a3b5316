// The analysis room's Fourier tools against closed forms: the symmetric Hann window's values
// and sums, the amplitude of a line at the Nyquist frequency, and the dispersion ridge of a
// travelling wave on top of a stronger static pattern (f = 0 is not a ridge).
#include <gtest/gtest.h>

#include <cmath>
#include <numbers>
#include <vector>

#include "granwave/analysis/dispersion.hpp"
#include "granwave/analysis/spectra.hpp"
#include "granwave/analysis/window.hpp"

using namespace granwave::analysis;

TEST(AnalysisSpectra, TheHannWindowIsZeroAtBothEndsOneInTheMiddleWithTheStatedSums) {
  const std::vector<double> w = hann_window(5);
  const std::vector<double> expected{0.0, 0.5, 1.0, 0.5, 0.0};
  ASSERT_EQ(w.size(), 5u);
  for (std::size_t i = 0; i < 5; ++i) EXPECT_NEAR(w[i], expected[i], 1e-15) << "sample " << i;
  for (std::size_t n : {16u, 101u, 1000u}) {
    const std::vector<double> v = hann_window(n);
    double sum = 0.0, sum2 = 0.0;
    for (double x : v) sum += x, sum2 += x * x;
    EXPECT_NEAR(v.back(), 0.0, 1e-15) << n;
    EXPECT_NEAR(sum, (n - 1) / 2.0, 1e-9) << n;  // coherent gain
    EXPECT_NEAR(sum2, 3.0 * (n - 1) / 8.0, 1e-9) << n;  // power sum
  }
  EXPECT_EQ(hann_window(1), std::vector<double>{1.0});
  EXPECT_TRUE(hann_window(0).empty());
}

TEST(AnalysisSpectra, ALineAtTheNyquistFrequencyShowsItsAmplitude) {
  // s_n = a (-1)^n: all of it in the Nyquist bin of an even length, which is one-sided already.
  const std::size_t nt = 64, nl = 2;
  const double dt = 1e-6, a = 3.0;
  std::vector<double> sig(nt * nl, 0.0);
  for (std::size_t n = 0; n < nt; ++n) sig[n * nl] = (n % 2 == 0 ? a : -a), sig[n * nl + 1] = 1.5;
  const LayerSpectra s = layer_spectra(sig, nt, nl, dt);
  ASSERT_EQ(s.frequencies, nt / 2 + 1);
  EXPECT_DOUBLE_EQ(s.frequency.back(), 0.5 / dt);
  EXPECT_NEAR(s.amplitude_at(nt / 2, 0), a, 1e-12);
  // and a constant shows its value at f = 0 (also one-sided already)
  EXPECT_NEAR(s.amplitude_at(0, 1), 1.5, 1e-12);
}

TEST(AnalysisDispersion, TheRidgeOfAWaveOverAStrongerStaticPatternIsAtTheWavesFrequency) {
  // cos(q0 z - 2 pi f0 t) + 10 cos(q0 z): the static part puts amplitude 5 at f = 0 in the q0
  // column, the wave 1 at f0. The ridge looks at f > 0 only. (Rectangular and unpadded in time,
  // so that the static part stays in the f = 0 bin: no main lobe leaks into f > 0.)
  const std::size_t nt = 400, nl = 64;
  const double dt = 1e-6, d = 1.4135e-3, pi = std::numbers::pi;
  const double q0 = 2 * pi * 7 / (nl * d), f0 = 20.0 / (nt * dt);
  std::vector<double> sig(nt * nl);
  for (std::size_t n = 0; n < nt; ++n)
    for (std::size_t j = 0; j < nl; ++j) sig[n * nl + j] = std::cos(q0 * j * d - 2 * pi * f0 * n * dt) + 10.0 * std::cos(q0 * j * d);
  DispersionSettings plain;
  plain.time_padding = 1;
  plain.time_window = false;
  const DispersionMap map = dispersion_map(sig, nt, nl, dt, d, plain);
  const std::size_t m = nl / 2 + 7;  // the +q0 column
  ASSERT_NEAR(map.wavenumber[m], q0, 1e-9 * q0);
  EXPECT_NEAR(map.at(0, m), 5.0, 1e-9);
  const Ridge ridge = extract_ridge(map);
  ASSERT_TRUE(ridge.valid[m]);
  // (the neighbours of the top bin hold rounding noise only, which the log-parabola may follow
  // by a little: a twentieth of a bin allowed)
  EXPECT_NEAR(ridge.frequency[m], f0, 0.05 * map.frequency[1]);
  EXPECT_NEAR(ridge.amplitude[m], 1.0, 1e-3);
}

TEST(AnalysisDispersion, TheRidgeOfAnOffBinWaveIsRefinedTowardsTheStrongerNeighbour) {
  // f0 between two padded bins (at 81.3 of 1600): the refined ridge lies within a tenth of a
  // bin of f0, on the correct side of the top bin.
  const std::size_t nt = 400, nl = 32;
  const double dt = 1e-6, d = 1.4135e-3, pi = std::numbers::pi;
  const double q0 = 2 * pi * 3 / (nl * d), f0 = 20.325 / (nt * dt);
  std::vector<double> sig(nt * nl);
  for (std::size_t n = 0; n < nt; ++n)
    for (std::size_t j = 0; j < nl; ++j) sig[n * nl + j] = std::cos(q0 * j * d - 2 * pi * f0 * n * dt);
  const DispersionMap map = dispersion_map(sig, nt, nl, dt, d);
  const std::size_t m = nl / 2 + 3;
  const Ridge ridge = extract_ridge(map);
  const double bin = map.frequency[1];
  ASSERT_TRUE(ridge.valid[m]);
  EXPECT_NEAR(ridge.frequency[m], f0, 0.1 * bin);
  EXPECT_GT(ridge.frequency[m], 81.0 * bin) << "above the top bin, towards bin 82";
}
