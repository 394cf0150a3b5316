// The analysis room: arrival picks, speed fits, the stiffness tensor, spectra, the dispersion
// map, and the whole analysis of a short in-process wave run.
#include <gtest/gtest.h>

#include "test_random.hpp"
#include <unistd.h>

#include <cmath>
#include <cstdint>
#include <filesystem>
#include <numbers>
#include <string>
#include <vector>

#include "granwave/analysis/arrival_picks.hpp"
#include "granwave/analysis/dispersion.hpp"
#include "granwave/analysis/spectra.hpp"
#include "granwave/analysis/speed_fit.hpp"
#include "granwave/analysis/stiffness_tensor.hpp"
#include "granwave/core/error.hpp"
#include "granwave/core/lattice.hpp"
#include "granwave/core/progress.hpp"
#include "granwave/core/sphere.hpp"
#include "granwave/engine/system.hpp"
#include "granwave/io/analysis_file.hpp"
#include "granwave/io/config.hpp"
#include "granwave/io/hdf5_util.hpp"
#include "granwave/io/results_file.hpp"
#include "granwave/packing/fcc_lattice.hpp"
#include "granwave/probe/contact_network.hpp"
#include "granwave/study/analyse_case.hpp"
#include "granwave/study/case_setup.hpp"
#include "granwave/study/relax_case.hpp"
#include "granwave/study/wave_experiment.hpp"

#ifdef GRANWAVE_HAVE_OPENMP
#include <omp.h>
#endif

namespace fs = std::filesystem;
using namespace granwave;
using namespace granwave::analysis;

namespace {

constexpr double kPi = std::numbers::pi;

// Deterministic uniform noise in [-1, 1] (splitmix64), the same on every platform.
struct Noise {
  std::uint64_t state;
  double operator()() {
    return 2.0 * test::splitmix_unit(state) - 1.0;
  }
};

double gauss(double x, double sigma) { return std::exp(-0.5 * x * x / (sigma * sigma)); }

// A synthetic front: a small precursor, then lobes of alternating sign (an Airy-like train),
// arriving at layer n at t = z_n / speed + t0. `first_lobe` scales the first positive lobe.
struct SyntheticFront {
  double speed = 218.4;        // [m/s]
  double spacing = 1.4135e-3;  // d [m]
  double dt = 1e-6;            // [s]
  double t0 = 40e-6;           // arrival offset of the first lobe [s]
  double sigma = 4e-6;         // lobe width [s]
  double lobe_period = 16e-6;  // spacing of successive lobes [s]
  double precursor = 0.05;     // precursor height, 6 sigma ahead of the first lobe
  double noise = 2e-4;         // uniform noise amplitude

  double shape(double tau, double first_lobe) const {
    const double lobes[] = {first_lobe, -0.8, 0.9, -0.7, 0.5, -0.3};
    double s = precursor * gauss(tau + 6.0 * sigma, sigma);
    for (int k = 0; k < 6; ++k) s += lobes[k] * gauss(tau - k * lobe_period, sigma);
    return s;
  }
};

struct Traces {
  std::vector<double> time;
  std::vector<std::vector<double>> layer;  // [nl][nt]
  std::vector<double> z;
};

Traces make_traces(const SyntheticFront& f, std::size_t nl, std::size_t nt, const std::vector<double>& first_lobe) {
  Traces tr;
  Noise noise{12345};
  tr.time.resize(nt);
  for (std::size_t n = 0; n < nt; ++n) tr.time[n] = static_cast<double>(n) * f.dt;
  tr.layer.assign(nl, std::vector<double>(nt));
  tr.z.resize(nl);
  for (std::size_t l = 0; l < nl; ++l) {
    tr.z[l] = static_cast<double>(l) * f.spacing;
    const double arrival = tr.z[l] / f.speed + f.t0;
    for (std::size_t n = 0; n < nt; ++n) tr.layer[l][n] = f.shape(tr.time[n] - arrival, first_lobe[l]) + f.noise * noise();
  }
  return tr;
}

fs::path scratch_folder(const std::string& name) {
  const fs::path p = fs::temp_directory_path() / ("granwave-test-analysis-" + name + "-" + std::to_string(::getpid()));
  fs::remove_all(p);
  fs::create_directories(p);
  return p;
}

// The contact network of a configured packing at its present positions.
ContactNetwork network_of(const Packing& packing, const Config& config) {
  System system = make_system(packing, config);
  prepare_forces(system, 1e-7);
  const double volume = packing.box.length(0) * packing.box.length(1) * packing.layers * packing.layer_spacing;
  return extract_contact_network(system, volume);
}

}  // namespace

// ---------------------------------------------------------------- arrival picks and speed fits

TEST(analysis, PicksOfASyntheticFrontGiveItsSpeed) {
  const SyntheticFront f;
  const std::size_t nl = 200, nt = 1500;
  const Traces tr = make_traces(f, nl, nt, std::vector<double>(nl, 1.0));
  std::vector<double> peak(nl), threshold(nl), precursor(nl);
  for (std::size_t l = 0; l < nl; ++l) {
    const ArrivalPick p = pick_arrival(tr.time, tr.layer[l], 1.0);
    ASSERT_TRUE(p.peak_found && p.threshold_found && p.precursor_found) << "layer " << l;
    // The precursor (5%) is neither the first peak nor the 10% onset.
    const double arrival = tr.z[l] / f.speed + f.t0;
    EXPECT_NEAR(p.peak_time, arrival, 0.1 * f.dt) << "layer " << l;
    EXPECT_NEAR(p.precursor_time, arrival - 6.0 * f.sigma, 0.2 * f.dt) << "layer " << l;
    EXPECT_LT(p.threshold_time, arrival - 1.5 * f.sigma);
    EXPECT_GT(p.threshold_time, arrival - 3.0 * f.sigma);
    peak[l] = p.peak_time, threshold[l] = p.threshold_time, precursor[l] = p.precursor_time;
  }
  for (const auto* t : {&peak, &threshold, &precursor}) {
    const SpeedFit fit = fit_speed(tr.z, *t);
    ASSERT_TRUE(fit.ok);
    EXPECT_EQ(fit.first, 10u);
    EXPECT_EQ(fit.last, 190u);
    EXPECT_EQ(fit.used, 180u);
    EXPECT_NEAR(fit.speed / f.speed, 1.0, 1e-3);
    EXPECT_LT(fit.speed_error / f.speed, 1e-4);
    EXPECT_FALSE(fit.step_detected) << "no lobe jump in a clean train";
    EXPECT_LT(fit.max_residual_time, 0.2 * f.dt);
  }
}

TEST(analysis, LobeJumpOfTheFirstPeakIsDetected) {
  // In layers 80..83 the first lobe is too small (0.4 < 0.5 x 0.9): the first-peak pick moves to
  // the next positive lobe, two lobe periods later, and comes back at layer 84.
  const SyntheticFront f;
  const std::size_t nl = 200, nt = 1500;
  std::vector<double> first(nl, 1.0);
  for (std::size_t l = 80; l < 84; ++l) first[l] = 0.4;
  const Traces tr = make_traces(f, nl, nt, first);
  std::vector<double> peak(nl), threshold(nl);
  for (std::size_t l = 0; l < nl; ++l) {
    const ArrivalPick p = pick_arrival(tr.time, tr.layer[l], 1.0);
    peak[l] = p.peak_time;
    threshold[l] = p.threshold_time;
  }
  EXPECT_NEAR(peak[81] - (tr.z[81] / f.speed + f.t0), 2.0 * f.lobe_period, 0.2 * f.dt);

  const SpeedFit fit = fit_speed(tr.z, peak);
  ASSERT_TRUE(fit.ok);
  ASSERT_TRUE(fit.step_detected);
  ASSERT_EQ(fit.steps.size(), 2u);
  EXPECT_EQ(fit.steps[0].entry, 80u);
  EXPECT_NEAR(fit.steps[0].size, 2.0 * f.lobe_period, 0.5 * f.dt);
  EXPECT_EQ(fit.steps[1].entry, 84u);
  EXPECT_NEAR(fit.steps[1].size, -2.0 * f.lobe_period, 0.5 * f.dt);
  EXPECT_NEAR(std::abs(fit.step_size), 2.0 * f.lobe_period, 0.5 * f.dt);
  EXPECT_NEAR(fit.median_step, f.spacing / f.speed, 0.05 * f.dt);
  // The largest residual is at one of the jumped layers.
  EXPECT_GE(fit.max_residual_entry, 80u);
  EXPECT_LT(fit.max_residual_entry, 84u);

  // The threshold pick is the onset of the front: it does not jump.
  const SpeedFit onset = fit_speed(tr.z, threshold);
  EXPECT_FALSE(onset.step_detected);
  EXPECT_NEAR(onset.speed / f.speed, 1.0, 1e-3);
}

TEST(analysis, RippleNeitherFakesNorHidesTheFirstPeak) {
  // One wide lobe (top at t_top) with ripple: on the rising flank, strong enough to make local
  // maxima above half the height, and on the top itself.
  const double dt = 1e-6, t_top = 300.4e-6, sigma = 25e-6;
  std::vector<double> t(800), s(800);
  for (std::size_t n = 0; n < t.size(); ++n) {
    t[n] = n * dt;
    const double x = t[n] - t_top;
    s[n] = gauss(x, sigma);
    if (x > -1.5 * sigma && x < -0.6 * sigma) s[n] += 0.03 * std::sin(2.0 * kPi * x / (5 * dt));  // flank ripple
    if (std::abs(x) < 0.3 * sigma) s[n] += 0.004 * std::sin(2.0 * kPi * x / (3 * dt));          // ripple on the top
    if (x > 3.5 * sigma) s[n] -= 0.8 * gauss(x - 4.5 * sigma, sigma);                            // next lobe
  }
  const ArrivalPick p = pick_arrival(t, s, 1.0);
  ASSERT_TRUE(p.peak_found);
  EXPECT_NEAR(p.peak_time, t_top, 3.0 * dt);  // not on the flank (>= 15 us earlier)
  EXPECT_NEAR(p.peak_height, 1.0, 0.01);
  // The ripple on the flank is a "lobe" of the precursor rule only if its drop reaches the floor.
  PickSettings high_floor;
  high_floor.noise_floor = 0.1;
  const ArrivalPick q = pick_arrival(t, s, 1.0, high_floor);
  ASSERT_TRUE(q.precursor_found);
  EXPECT_NEAR(q.precursor_time, t_top, 3.0 * dt);
}

TEST(analysis, LobeCutByTheReflectionWindowIsNotPicked) {
  const double dt = 1e-6, t_top = 100e-6, sigma = 5e-6;
  std::vector<double> t(400), s(400);
  for (std::size_t n = 0; n < t.size(); ++n) t[n] = n * dt, s[n] = gauss(t[n] - t_top, sigma);
  EXPECT_TRUE(pick_arrival(t, s, 1.0).peak_found);
  // Window ends on the rising flank, or just after the top before the signal has dropped by the
  // prominence (10%): no confirmed lobe top.
  EXPECT_FALSE(pick_arrival(t, s, t_top - 2 * dt).peak_found);
  EXPECT_FALSE(pick_arrival(t, s, t_top + 2 * dt).peak_found);
  const ArrivalPick late = pick_arrival(t, s, t_top + 4 * sigma + 0.5 * dt);
  EXPECT_TRUE(late.peak_found);
  EXPECT_EQ(late.samples, 121u);  // t = 0 .. 120 us, all < t_reflect
}

TEST(analysis, ThresholdInterpolatedPeakRefinedByParabola) {
  // A triangle: 0 until 10 us, linear to 1 at 20 us, back to 0 at 30 us.
  const double dt = 1e-6;
  std::vector<double> t(50), s(50);
  for (std::size_t n = 0; n < t.size(); ++n) {
    t[n] = n * dt;
    s[n] = std::max(0.0, 1.0 - std::abs(static_cast<double>(n) - 20.0) / 10.0);
  }
  const ArrivalPick p = pick_arrival(t, s, 1.0);
  ASSERT_TRUE(p.peak_found && p.threshold_found);
  EXPECT_NEAR(p.peak_time, 20e-6, 1e-15);
  EXPECT_NEAR(p.peak_height, 1.0, 1e-12);
  EXPECT_NEAR(p.threshold_time, 11e-6, 1e-15);  // 10% of the height
  // An asymmetric top: the parabola through (19, 0.9), (20, 1), (21, 0.5) has its vertex at
  // 20 + (0.9 - 0.5) / (2 (0.9 - 2 + 0.5)) = 19 + 2/3, height 1 + 0.4^2 / (8 x 0.6) = 1 + 1/30.
  s[21] = 0.5;
  const ArrivalPick q = pick_arrival(t, s, 1.0);
  EXPECT_NEAR(q.peak_time, (19.0 + 2.0 / 3.0) * dt, 1e-15);
  EXPECT_NEAR(q.peak_height, 1.0 + 1.0 / 30.0, 1e-12);
}

TEST(analysis, PicksAndFitRejectInconsistentInput) {
  const std::vector<double> t{0, 1, 2}, s{0, 1};
  EXPECT_THROW(pick_arrival(t, s, 1.0), Error);
  PickSettings bad;
  bad.peak_fraction = 1.5;
  EXPECT_THROW(pick_arrival(t, t, 1.0, bad), Error);
  EXPECT_THROW(fit_speed(t, s), Error);
}

TEST(analysis, SpeedFitOfAnExactLineSkipsMissingPicks) {
  std::vector<double> z(50), t(50);
  for (std::size_t i = 0; i < z.size(); ++i) z[i] = 0.002 * i, t[i] = 1e-5 + z[i] / 150.0;
  t[20] = std::numeric_limits<double>::quiet_NaN();
  SpeedFitSettings s;
  s.first = 5;
  s.last = -5;
  const SpeedFit fit = fit_speed(z, t, s);
  ASSERT_TRUE(fit.ok);
  EXPECT_EQ(fit.first, 5u);
  EXPECT_EQ(fit.last, 45u);
  EXPECT_EQ(fit.used, 39u);
  EXPECT_NEAR(fit.speed, 150.0, 1e-9);
  EXPECT_NEAR(fit.intercept, -1e-5 * 150.0, 1e-12);
  EXPECT_LT(fit.max_residual_position, 1e-12);
  EXPECT_TRUE(std::isnan(fit.residual_time[20]));
  EXPECT_TRUE(std::isnan(fit.residual_time[2]));
  EXPECT_FALSE(fit.step_detected);
  // Too few layers: not ok.
  s.first = 40;
  s.last = 42;
  EXPECT_FALSE(fit_speed(z, t, s).ok);
}

// ------------------------------------------------------------------------------ spectra

TEST(analysis, SpectraOfASumOfSinesPeakInTheRightBins) {
  const std::size_t nt = 1000, nl = 3;
  const double dt = 1e-6;  // bins of 1 kHz
  std::vector<double> sig(nt * nl, 0.0);
  for (std::size_t n = 0; n < nt; ++n) {
    const double t = n * dt;
    sig[n * nl + 0] = 2.0 * std::cos(2 * kPi * 50e3 * t) + 0.5 * std::sin(2 * kPi * 120e3 * t + 0.3);
    sig[n * nl + 1] = 3.0 * std::cos(2 * kPi * 200e3 * t);
  }
  const LayerSpectra s = layer_spectra(sig, nt, nl, dt);
  ASSERT_EQ(s.frequencies, 501u);
  EXPECT_DOUBLE_EQ(s.frequency[50], 50e3);
  EXPECT_DOUBLE_EQ(s.frequency[500], 500e3);
  auto argmax = [&](std::size_t layer, std::size_t lo, std::size_t hi) {
    std::size_t best = lo;
    for (std::size_t k = lo; k < hi; ++k)
      if (s.amplitude_at(k, layer) > s.amplitude_at(best, layer)) best = k;
    return best;
  };
  EXPECT_EQ(argmax(0, 0, 501), 50u);
  EXPECT_EQ(argmax(0, 80, 501), 120u);
  EXPECT_EQ(argmax(1, 0, 501), 200u);
  EXPECT_NEAR(s.amplitude_at(50, 0), 2.0, 2e-3);
  EXPECT_NEAR(s.amplitude_at(120, 0), 0.5, 1e-3);
  EXPECT_NEAR(s.amplitude_at(200, 1), 3.0, 3e-3);
  EXPECT_LT(s.amplitude_at(90, 0), 1e-3);  // far from both lines (Hann side lobes)
  for (std::size_t k = 0; k < s.frequencies; ++k) EXPECT_EQ(s.amplitude_at(k, 2), 0.0);
  // One-sided PSD: its integral is the mean square, (2^2 + 0.5^2)/2.
  double integral = 0.0;
  for (std::size_t k = 0; k < s.frequencies; ++k) integral += s.power_at(k, 0) / (nt * dt);
  EXPECT_NEAR(integral, 0.5 * (4.0 + 0.25), 0.01 * 2.125);
}

// --------------------------------------------------------------------------- dispersion

TEST(analysis, DispersionOfAPlaneWavePeaksAtItsQAndF) {
  const std::size_t nt = 400, nl = 64;
  const double dt = 1e-6, d = 1.4135e-3;
  const double q0 = 2 * kPi * 7 / (nl * d), f0 = 20.0 / (nt * dt);
  for (int direction : {+1, -1}) {
    std::vector<double> sig(nt * nl);
    for (std::size_t n = 0; n < nt; ++n)
      for (std::size_t j = 0; j < nl; ++j) sig[n * nl + j] = std::cos(q0 * j * d - direction * 2 * kPi * f0 * n * dt);
    const DispersionMap map = dispersion_map(sig, nt, nl, dt, d);
    ASSERT_EQ(map.wavenumbers, nl);
    ASSERT_EQ(map.frequencies, 4 * nt / 2 + 1);
    EXPECT_NEAR(map.wavenumber.front(), -kPi / d, 1e-9);
    EXPECT_NEAR(map.wavenumber[nl / 2], 0.0, 1e-12);
    std::size_t bk = 0, bm = 0;
    for (std::size_t k = 0; k < map.frequencies; ++k)
      for (std::size_t m = 0; m < map.wavenumbers; ++m)
        if (map.at(k, m) > map.at(bk, bm)) bk = k, bm = m;
    EXPECT_NEAR(map.frequency[bk], f0, 1e-9 * f0);
    EXPECT_NEAR(map.wavenumber[bm], direction * q0, 1e-9 * q0) << "direction " << direction;
    EXPECT_NEAR(map.at(bk, bm), 1.0, 1e-9);  // normalisation: amplitude of the wave
    // The ridge of that column is the wave's frequency.
    const Ridge ridge = extract_ridge(map);
    EXPECT_NEAR(ridge.frequency[bm], f0, 1e-6 * f0);
    EXPECT_TRUE(std::isnan(ridge.relative_deviation[bm]));  // no analytic curve given
  }
}

TEST(analysis, AnalyticLatticeDispersion) {
  const double k = 1e5, m = 8.37758e-6, d = 1.4135e-3;
  const LatticeDispersion lattice{k, m, d};
  EXPECT_NEAR(lattice.frequency(kPi / d), std::sqrt(2 * k / m) / kPi, 1e-9);
  EXPECT_DOUBLE_EQ(lattice.frequency(-0.3 / d), lattice.frequency(0.3 / d));
  EXPECT_NEAR(2 * kPi * lattice.frequency(1e-3 / d) / (1e-3 / d), lattice.long_wave_speed(), 1e-6 * lattice.long_wave_speed());
  const double l = d * std::numbers::sqrt2;
  EXPECT_NEAR(lattice.long_wave_speed(), l * std::sqrt(k / m), 1e-9);
}

TEST(analysis, RidgeOfALatticePulseFollowsTheAnalyticCurve) {
  // A pulse from z = 0, t = 0 travelling towards +z with the lattice's dispersion.
  const std::size_t nt = 500, nl = 64;
  const double dt = 1e-6, k = 1e5, m = 8.37758e-6, d = 1.4135e-3;
  const LatticeDispersion lattice{k, m, d};
  std::vector<double> sig(nt * nl, 0.0);
  const int components = 400;
  for (int c = 1; c < components; ++c) {
    const double q = kPi / d * c / components, w = 2 * kPi * lattice.frequency(q);
    for (std::size_t n = 0; n < nt; ++n)
      for (std::size_t j = 0; j < nl; ++j) sig[n * nl + j] += std::cos(q * j * d - w * n * dt);
  }
  const DispersionMap map = dispersion_map(sig, nt, nl, dt, d);
  const Ridge ridge = extract_ridge(map, [&](double q) { return lattice.frequency(q); });
  const RidgeSummary s = summarize_ridge(ridge, 1e-9, kPi / (2 * d) * (1 + 1e-12));
  EXPECT_EQ(s.points, nl / 4);
  EXPECT_LT(s.max_abs_deviation, 2e-3);
}

TEST(analysis, DispersionRejectsInconsistentInput) {
  std::vector<double> sig(10 * 5, 0.0);
  EXPECT_THROW(dispersion_map(sig, 10, 4, 1e-6, 1e-3), Error);
  EXPECT_THROW(dispersion_map(sig, 10, 5, 0.0, 1e-3), Error);
  DispersionSettings no_padding;
  no_padding.time_padding = 0;
  EXPECT_THROW(dispersion_map(sig, 10, 5, 1e-6, 1e-3, no_padding), Error);
}

// --------------------------------------------------------------------- stiffness tensor

TEST(analysis, StiffnessOfTheMonodisperseLattice) {
  Config config;
  config.packing.layers = 20;
  const Packing packing = build_fcc_square_layers(lattice_spec(config));
  const ContactNetwork network = network_of(packing, config);
  const StiffnessTensor c = stiffness_tensor(network);

  const double a0 = config.packing.radius, delta = config.packing.overlap(), k = config.contact.stiffness;
  const double l = lattice_branch_length(a0, delta), d = lattice_layer_spacing(a0, delta);
  const double m = sphere_mass(a0, config.packing.density);
  EXPECT_NEAR(c.density / (m / (l * l * d)), 1.0, 1e-9);
  EXPECT_NEAR(c(2, 2, 2, 2) / (k / d), 1.0, 1e-9);
  EXPECT_NEAR(p_wave_speed_z(c) / (l * std::sqrt(k / m)), 1.0, 1e-9);
  EXPECT_NEAR(p_wave_speed_z(c) / theory_speed_monodisperse(config), 1.0, 1e-9);

  // Christoffel along z: P is sqrt(C_zzzz / rho), polarised along z; the S modes are degenerate.
  const WaveSpeeds z = christoffel_speeds(c, {0, 0, 2});
  EXPECT_NEAR(z.p / p_wave_speed_z(c), 1.0, 1e-12);
  EXPECT_NEAR(std::abs(z.p_polarisation[2]), 1.0, 1e-12);
  EXPECT_NEAR(z.s_fast / z.s_slow, 1.0, 1e-9);
  EXPECT_NEAR(z.s_fast, std::sqrt(c(1, 2, 1, 2) / c.density), 1e-9 * z.s_fast);
  // x and y are equivalent in the square layers.
  const WaveSpeeds x = christoffel_speeds(c, {1, 0, 0}), y = christoffel_speeds(c, {0, 1, 0});
  EXPECT_NEAR(x.p / y.p, 1.0, 1e-12);
  EXPECT_NEAR(x.p, std::sqrt(c(0, 0, 0, 0) / c.density), 1e-9 * x.p);

  // Voigt order xx, yy, zz, yz, xz, xy.
  const VoigtMatrix v = voigt_matrix(c.c);
  EXPECT_DOUBLE_EQ(v[6 * 2 + 2], c(2, 2, 2, 2));
  EXPECT_DOUBLE_EQ(v[6 * 3 + 3], c(1, 2, 1, 2));
  EXPECT_DOUBLE_EQ(v[6 * 0 + 2], c(0, 0, 2, 2));
  EXPECT_DOUBLE_EQ(v[6 * 5 + 5], c(0, 1, 0, 1));
}

TEST(analysis, StiffnessSymmetriesOnAPolydispersePacking) {
  Config config;
  config.name = "poly-sym";
  config.packing.layers = 20;
  config.packing.polydispersity = 2.0;
  Progress quiet(true);
  const RelaxedCase relaxed = relax_case(config, quiet);
  const ContactNetwork network = network_of(relaxed.packing, config);
  const StiffnessTensor c = stiffness_tensor(network);
  EXPECT_EQ(major_asymmetry(c.c), 0.0);
  EXPECT_EQ(minor_asymmetry(c.c), 0.0);

  // The same tensor summed independently, component by component, from the formula.
  double scale = 0.0;
  for (double v : c.c) scale = std::max(scale, std::abs(v));
  for (int a = 0; a < 3; ++a)
    for (int b = 0; b < 3; ++b)
      for (int g = 0; g < 3; ++g)
        for (int f = 0; f < 3; ++f) {
          double sum = 0.0;
          for (std::size_t i = 0; i < network.branch.size(); ++i) {
            const Vec3& br = network.branch[i];
            const double len = norm(br);
            sum += network.weight[i] * network.stiffness * len * len * (br[a] / len) * (br[b] / len) * (br[g] / len) * (br[f] / len);
          }
          EXPECT_NEAR(c(a, b, g, f), sum / network.volume, 1e-12 * scale);
        }
  // The disorder breaks the lattice's exact values: C_zzzz is no longer k/d.
  EXPECT_GT(std::abs(c(2, 2, 2, 2) * relaxed.packing.layer_spacing / config.contact.stiffness - 1.0), 1e-3);

  // Christoffel along z: the P eigenvalue is at least Gamma_zz = C_zzzz (Rayleigh quotient) and,
  // the off-diagonal C_xzzz, C_yzzz being small, equal to it to second order in them (here ~1e-4).
  const WaveSpeeds z = christoffel_speeds(c, {0, 0, 1});
  const double vz = p_wave_speed_z(c);
  EXPECT_GE(z.p, vz * (1 - 1e-14));
  EXPECT_NEAR(z.p / vz, 1.0, 1e-3);
  const double off = std::hypot(c(0, 2, 2, 2), c(1, 2, 2, 2)) / c(2, 2, 2, 2);
  EXPECT_GT(off, 0.0);
  EXPECT_LT(off, 0.05);
}

TEST(analysis, StiffnessRejectsAnEmptyNetwork) {
  ContactNetwork empty;
  EXPECT_THROW(stiffness_tensor(empty), Error);
}

// ----------------------------------------------------------- the analysis of a wave run

// A monodisperse 4 x 4 x 100 wave run of `mode`, on one thread (small system: threads only
// contend with the other tests), written to results.h5 in a scratch folder.
struct WrittenRun {
  Config config;
  WaveResult wave;
  fs::path folder;
};
WrittenRun written_run(const std::string& name, const std::string& mode) {
#ifdef GRANWAVE_HAVE_OPENMP
  omp_set_num_threads(1);
#endif
  WrittenRun w;
  w.config.name = "analysis-" + name;
  w.config.packing.layers = 100;
  w.config.wave.mode = mode;
  validate(w.config);
  Progress quiet(true);
  const RelaxedCase relaxed = relax_case(w.config, quiet);
  w.wave = run_wave(relaxed.packing, w.config, quiet);
  w.folder = scratch_folder(name);
  write_results(w.folder / "results.h5", w.config, w.wave, "in-process");
  return w;
}

TEST(analysis, ShortMonodisperseRunMatchesTheLatticeTheory) {
  const WrittenRun run = written_run("mono", "p");
  const Config& config = run.config;
  const fs::path& folder = run.folder;

  const AnalysisResult r = analyse_results(folder / "results.h5");
  const double theory = theory_speed_monodisperse(config);
  EXPECT_NEAR(r.theory.lattice_speed / theory, 1.0, 1e-12);
  EXPECT_NEAR(r.theory.p_speed_z / theory, 1.0, 1e-9);
  EXPECT_EQ(r.data.layers, 100u);
  for (std::size_t n = 0; n < r.data.layers; ++n) EXPECT_EQ(r.data.signal[n], 0.0) << "s(t = 0) at layer " << n;

  // Dispersion ridge of the direct wave: within 1% of f(q) over the lower half of the positive
  // wavenumbers (25 bins of 2 pi / (100 d)); on the +q side (travelling towards +z).
  const double d = r.data.layer_spacing;
  EXPECT_EQ(r.ridge_summary.points, 25u);
  EXPECT_NEAR(r.ridge_summary.q_min, 2 * kPi / (100 * d), 1e-9);
  EXPECT_NEAR(r.ridge_summary.q_max, kPi / (2 * d), 1e-9);
  EXPECT_LT(r.ridge_summary.max_abs_deviation, 0.01);
  const std::size_t plus = 50 + 5, minus = 50 - 5;  // q = +-5 bins
  EXPECT_GT(r.ridge.amplitude[plus], 10.0 * r.ridge.amplitude[minus]);
  EXPECT_LT(r.dispersion_end_time, r.t_reflect.back() + 1e-12);

  // Travel speeds: the front (precursor lobe) at the lattice speed, the 10% onset a little faster
  // (it runs ahead of the front's centre), and the first-peak pick jumps from the first lobe to
  // the second a few tens of layers from the source (that lobe overtakes half of the maximum).
  ASSERT_TRUE(r.precursor_fit.ok && r.threshold_fit.ok && r.peak_fit.ok);
  EXPECT_NEAR(r.precursor_fit.speed / theory, 1.0, 0.005);
  EXPECT_NEAR(r.threshold_fit.speed / theory, 1.0, 0.02);
  EXPECT_GT(r.threshold_fit.speed, r.precursor_fit.speed);
  EXPECT_FALSE(r.precursor_fit.step_detected);
  ASSERT_TRUE(r.peak_fit.step_detected);
  ASSERT_FALSE(r.peak_fit.steps.empty());
  EXPECT_GT(r.peak_fit.steps.front().size, 0.0);
  EXPECT_GT(r.fit_layers[r.peak_fit.steps.front().entry], 15u);
  EXPECT_LT(r.fit_layers[r.peak_fit.steps.front().entry], 45u);

  // The analysis file.
  write_analysis(folder / "analysis.h5", r);
  {
    H5::H5File file = h5::open_checked((folder / "analysis.h5").string(), "granwave-analysis");
    const std::string name = (folder / "analysis.h5").string();
    EXPECT_EQ(h5::read_string_attribute(file, "name", name), "analysis-mono");
    EXPECT_EQ(h5::read_int_attribute(file, "layers", name), 100);
    EXPECT_EQ(h5::read_doubles(file, "picks/peak_time", name).data.size(), 100u);
    EXPECT_EQ(h5::read_doubles(file, "theory/voigt", name).dims, (std::vector<hsize_t>{6, 6}));
    EXPECT_EQ(h5::read_doubles(file, "theory/stiffness", name).dims, (std::vector<hsize_t>{3, 3, 3, 3}));
    const auto amp = h5::read_doubles(file, "dispersion/amplitude", name);
    EXPECT_EQ(amp.dims, (std::vector<hsize_t>{r.dispersion.frequencies, 100}));
    const auto spectra = h5::read_doubles(file, "spectra/amplitude", name);
    EXPECT_EQ(spectra.dims, (std::vector<hsize_t>{r.spectra.frequencies, 100}));
    H5::Group speed = file.openGroup("speed/precursor");
    EXPECT_DOUBLE_EQ(h5::read_double_attribute(speed, "speed", name), r.precursor_fit.speed);
  }
  // A results reader refuses the analysis file, naming what it is.
  try {
    analyse_results(folder / "analysis.h5");
    FAIL() << "an analysis file was taken for results";
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("granwave-analysis"), std::string::npos) << e.what();
  }
  fs::remove_all(folder);
}

TEST(analysis, ShortSWaveRunIsAnalysedOnSigmaXzAtTheLatticesSSpeed) {
  // The source kicked along x (wave.mode = "s"), frictionless: the S branch of the lattice is the
  // chain's with half the stiffness, v_S = v_P / sqrt 2.
  const WrittenRun run = written_run("s-wave", "s");
  const Config& config = run.config;
  const WaveResult& wave = run.wave;
  const fs::path& folder = run.folder;
  const AnalysisResult r = analyse_results(folder / "results.h5");
  EXPECT_EQ(r.data.mode, "s");
  const double theory = theory_speed_monodisperse(config) / std::numbers::sqrt2;
  EXPECT_NEAR(mode_speed_monodisperse(config) / theory, 1.0, 1e-15);
  EXPECT_NEAR(r.theory.s_speed_zx / theory, 1.0, 1e-9);
  EXPECT_EQ(r.theory.mode_speed, r.theory.s_speed_zx);
  EXPECT_NEAR(r.theory.fastest_speed / theory, 1.0, 1e-9);
  // the signal is sigma_xz: layer 30's equals the recorded component, less its rest value
  const std::size_t nl = 100, n = 300;
  EXPECT_EQ(r.data.signal[n * nl + 30], wave.recording.stress[(n * nl + 30) * 9 + 2] - wave.equilibrium_stress[30 * 9 + 2]);
  // the S wave's ridge follows the S branch within 1 %, and its picks give the S speed
  EXPECT_GE(r.ridge_summary.points, 20u);
  EXPECT_LT(r.ridge_summary.max_abs_deviation, 0.01);
  ASSERT_TRUE(r.precursor_fit.ok && r.lobe_fit.ok);
  EXPECT_NEAR(r.precursor_fit.speed / theory, 1.0, 0.02) << r.precursor_fit.speed;
  EXPECT_NEAR(r.lobe_fit.speed / theory, 1.0, 0.04) << r.lobe_fit.speed;
  write_analysis(folder / "analysis.h5", r);
  H5::H5File file = h5::open_checked((folder / "analysis.h5").string(), "granwave-analysis");
  EXPECT_EQ(h5::read_string_attribute(file, "mode", "analysis.h5"), "s");
  H5::Group th = file.openGroup("theory");
  EXPECT_EQ(h5::read_double_attribute(th, "mode_speed", "analysis.h5"), r.theory.s_speed_zx);
}

TEST(analysis, AnalysisWriteFailureLeavesNoFile) {
  AnalysisResult r;  // never written: the folder does not exist
  const fs::path target = fs::temp_directory_path() / "granwave-no-such-folder-for-analysis" / "analysis.h5";
  EXPECT_THROW(write_analysis(target, r), Error);
  EXPECT_FALSE(fs::exists(target));
}
