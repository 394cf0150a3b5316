// The source (excite/): the pulse shapes' spectra and ends, the driven layer of a wave run, and
// the keys wave.pulse, wave.frequency and wave.cycles.
#include <gtest/gtest.h>

#include <cmath>
#include <complex>
#include <filesystem>
#include <numbers>
#include <string>
#include <utility>
#include <vector>

#include <unistd.h>

#include "granwave/analysis/stiffness_tensor.hpp"
#include "granwave/core/error.hpp"
#include "granwave/core/lattice.hpp"
#include "granwave/core/progress.hpp"
#include "granwave/core/sphere.hpp"
#include "granwave/excite/pulse.hpp"
#include "granwave/excite/source.hpp"
#include "granwave/io/config.hpp"
#include "granwave/study/case_setup.hpp"
#include "granwave/study/export_lammps.hpp"
#include "granwave/study/relax_case.hpp"
#include "granwave/study/wave_experiment.hpp"
#include "test_support.hpp"

namespace fs = std::filesystem;
using namespace granwave;

namespace {

// |integral of s(t) exp(-2 pi i f t) dt| over the samples s[n] = s(n dt).
double amplitude_spectrum(const std::vector<double>& s, double dt, double f) {
  std::complex<double> sum = 0.0;
  for (std::size_t n = 0; n < s.size(); ++n)
    sum += s[n] * std::exp(std::complex<double>(0.0, -2.0 * std::numbers::pi * f * static_cast<double>(n) * dt));
  return std::abs(sum) * dt;
}

// The frequency of the largest amplitude on a grid of `lo` .. `hi` in steps of `step` [Hz].
double spectral_peak(const std::vector<double>& s, double dt, double lo, double hi, double step) {
  double best = lo, best_value = -1.0;
  for (double f = lo; f <= hi; f += step) {
    const double a = amplitude_spectrum(s, dt, f);
    if (a > best_value) best_value = a, best = f;
  }
  return best;
}

std::vector<double> sampled(const Pulse& pulse, double dt) {
  std::vector<double> v;
  for (double t = 0.0; t <= pulse.duration() + 0.5 * dt; t += dt) v.push_back(pulse.velocity(t));
  return v;
}

Pulse make_pulse(PulseShape shape, double f, int cycles = 3) {
  Pulse p;
  p.shape = shape;
  p.amplitude = 1e-3;
  p.frequency = f;
  p.cycles = cycles;
  return p;
}

std::string error_of(const std::string& text) {
  try {
    validate(parse_config(text, "case.toml"));
  } catch (const Error& e) {
    return e.what();
  }
  return "";
}

// Linear tangential springs k_t = k_n / 2 with mu = 0.5 (nothing slides at v0 = 1e-3 m/s).
void with_tangential_springs(Config& c) {
  c.contact.tangential = "linear";
  c.contact.tangential_stiffness = 0.5 * c.contact.stiffness;
  c.contact.friction = 0.5;
}

// 4 x 4 x 40 monodisperse layers, the source driven by a Ricker wavelet at 15 kHz (0.3 of the
// lattice's cut-off frequency, 49 kHz).
Config ricker_case() {
  Config c = test::small_case(40);
  c.wave.pulse = "ricker";
  c.wave.frequency = 1.5e4;
  c.wave.duration = 3e-4;
  return c;
}

}  // namespace

TEST(RickerPulse, AmplitudeSpectrumPeaksAtItsFrequencyAndHasTheWaveletsShape) {
  const double f = 2e4, dt = 1.0 / (2000.0 * f);
  const Pulse pulse = make_pulse(PulseShape::ricker, f);
  const std::vector<double> v = sampled(pulse, dt);
  EXPECT_NEAR(spectral_peak(v, dt, 0.5 * f, 1.5 * f, 1e-3 * f) / f, 1.0, 2e-3);
  // |V(f')| proportional to (f'/f)^2 exp(-(f'/f)^2): at 2 f, 4 e^-3 of the peak; at f/2, e^0.75 / 4
  const double peak = amplitude_spectrum(v, dt, f);
  EXPECT_NEAR(amplitude_spectrum(v, dt, 2.0 * f) / peak, 4.0 * std::exp(-3.0), 1e-4);
  EXPECT_NEAR(amplitude_spectrum(v, dt, 0.5 * f) / peak, 0.25 * std::exp(0.75), 1e-4);
  // and it peaks in time at its centre, with the amplitude v0
  EXPECT_DOUBLE_EQ(pulse.velocity(pulse.centre()), pulse.amplitude);
  EXPECT_DOUBLE_EQ(pulse.centre(), 1.5 / f);
}

TEST(DrivenPulses, StartAndEndAtRestWithNoNetDisplacement) {
  for (const Pulse& pulse : {make_pulse(PulseShape::ricker, 2e4), make_pulse(PulseShape::burst, 2e4, 1),
                             make_pulse(PulseShape::burst, 3e4, 5)}) {
    const double dt = 1.0 / (4000.0 * pulse.frequency);
    const std::vector<double> v = sampled(pulse, dt);
    double displacement = 0.0;
    for (std::size_t n = 0; n + 1 < v.size(); ++n) displacement += 0.5 * (v[n] + v[n + 1]) * dt;
    const double scale = pulse.amplitude / pulse.frequency;
    EXPECT_LT(std::abs(displacement), 1e-8 * scale) << static_cast<int>(pulse.shape) << " " << pulse.cycles;
    EXPECT_LT(std::abs(v.front()), 1e-7 * pulse.amplitude);
    EXPECT_LT(std::abs(v.back()), 1e-7 * pulse.amplitude);
    EXPECT_EQ(pulse.velocity(-dt), 0.0);
    EXPECT_EQ(pulse.velocity(pulse.duration() + dt), 0.0);
  }
}

TEST(ToneBurst, CarriesItsCyclesAtItsFrequency) {
  const double f = 3e4, dt = 1.0 / (2000.0 * f);
  const Pulse pulse = make_pulse(PulseShape::burst, f, 8);
  EXPECT_DOUBLE_EQ(pulse.duration(), 8.0 / f);
  const std::vector<double> v = sampled(pulse, dt);
  int crossings = 0;
  for (std::size_t n = 1; n + 2 < v.size(); ++n) crossings += (v[n] > 0.0) != (v[n + 1] > 0.0);
  EXPECT_EQ(crossings, 2 * 8 - 1);
  EXPECT_NEAR(spectral_peak(v, dt, 0.5 * f, 1.5 * f, 1e-3 * f) / f, 1.0, 2e-3);
}

TEST(DrivenSource, RecordedSourceVelocityFollowsTheRickerPulseAndItsSpectrumPeaksAtTheFrequency) {
  const Config config = ricker_case();
  Progress quiet(true);
  const WaveResult r = run_wave(build_packing(config), config, quiet);
  const Pulse pulse = wave_pulse(config);
  const auto& rec = r.recording;
  const std::size_t nl = static_cast<std::size_t>(rec.layers);
  const double dt = config.wave.time_step;
  std::vector<double> source;
  for (std::size_t t = 0; t < rec.samples() && rec.time[t] <= pulse.duration(); ++t) {
    const double* v = &rec.layer_velocity[(t * nl + 0) * 3];
    // a sample after step n holds the velocity the layer moved at in that step, at its midpoint
    const double expected = t == 0 ? 0.0 : pulse.velocity(rec.time[t] - 0.5 * dt);
    EXPECT_NEAR(v[2], expected, 1e-12 * pulse.amplitude) << "t = " << rec.time[t];
    EXPECT_EQ(v[0], 0.0);
    EXPECT_EQ(v[1], 0.0);
    source.push_back(v[2]);
  }
  ASSERT_GT(source.size(), 150u);
  const double f = config.wave.frequency;
  EXPECT_NEAR(spectral_peak(source, r.sample_interval, 0.5 * f, 1.5 * f, 1e-3 * f) / f, 1.0, 1e-2);
  // after its release the layer moves freely: the wave it sent pushes it back and forth
  const std::size_t after = static_cast<std::size_t>(std::ceil((pulse.duration() + 2e-5) / r.sample_interval));
  EXPECT_NE(rec.layer_velocity[(after * nl + 0) * 3 + 2], 0.0);
  // and the wave arrived at the far layers: the record at layer 30 moved
  double far = 0.0;
  for (std::size_t t = 0; t < rec.samples(); ++t) far = std::max(far, std::abs(rec.layer_velocity[(t * nl + 30) * 3 + 2]));
  EXPECT_GT(far, 0.1 * pulse.amplitude);
}

namespace {

// The run of `config` uninterrupted, and stopped by a checkpoint at step `at` then resumed.
std::pair<WaveResult, WaveResult> whole_and_resumed(const Config& config, std::int64_t at) {
  Progress quiet(true);
  const Packing packing = build_packing(config);
  WaveResult whole = run_wave(packing, config, quiet);
  const fs::path dir = fs::temp_directory_path() / ("granwave-excite-" + std::to_string(::getpid()));
  fs::create_directories(dir);
  WaveOptions options;
  options.checkpoint = dir / "checkpoint.h5";
  options.checkpoint_every = at;
  run_wave(packing, config, quiet, options);
  options.resume = true;
  WaveResult resumed = run_wave(packing, config, quiet, options);
  fs::remove_all(dir);
  return {std::move(whole), std::move(resumed)};
}

}  // namespace

TEST(DrivenSource, ARunResumedMidPulseGivesTheNumbersOfAnUninterruptedOne) {
  // 3,000 steps; the pulse drives steps 1 .. 2,000. One checkpoint, at step 1,500 (in the pulse)
  // or at 2,000 (the last driven step: a step with a checkpoint never fuses its kicks, so this
  // also checks that the uninterrupted run does not fuse there either, which would skip the
  // released layer's opening half kick). Undamped and damped (the deferred closing kicks of a
  // law that reads velocities).
  for (const double damping : {0.0, 0.05}) {
    for (const std::int64_t at : {1500, 2000}) {
      Config config = ricker_case();
      config.contact.damping = damping;
      const auto [whole, resumed] = whole_and_resumed(config, at);
      EXPECT_EQ(resumed.recording.stress, whole.recording.stress) << "damping " << damping << ", checkpoint at " << at;
      EXPECT_EQ(resumed.recording.layer_velocity, whole.recording.layer_velocity) << damping << " " << at;
      EXPECT_EQ(resumed.recording.kinetic, whole.recording.kinetic) << damping << " " << at;
      EXPECT_EQ(resumed.recording.elastic, whole.recording.elastic) << damping << " " << at;
    }
  }
}

TEST(DrivenSource, ARunWithSpinsResumedMidPulseGivesTheSameSpinsAndHistories) {
  // tangential springs (the spheres turn; their tangential histories and the recorded layer spins
  // go through the checkpoint): an S pulse checkpointed at step 1,500 and resumed
  Config config = ricker_case();
  config.wave.mode = "s";
  with_tangential_springs(config);
  const auto [whole, resumed] = whole_and_resumed(config, 1500);
  ASSERT_FALSE(whole.recording.layer_spin.empty());
  EXPECT_EQ(resumed.recording.layer_spin, whole.recording.layer_spin);
  EXPECT_EQ(resumed.recording.stress, whole.recording.stress);
  EXPECT_EQ(resumed.recording.layer_velocity, whole.recording.layer_velocity);
  EXPECT_EQ(resumed.recording.elastic, whole.recording.elastic);
}

namespace {

// The speed of the main lobe's peak of stress component (a, z) (parabola through the largest
// sample) at layers first .. last, fitted against z.
// The speed of a signal's peak: the time of its largest value at each layer first .. last
// (parabola through the top sample), fitted against the layers' heights.
template <class Signal>
double peak_speed_of(const WaveResult& r, Signal s, std::size_t first, std::size_t last) {
  const auto& rec = r.recording;
  std::vector<double> z, t;
  for (std::size_t l = first; l <= last; ++l) {
    std::size_t best = 1;
    for (std::size_t n = 1; n + 1 < rec.samples(); ++n)
      if (s(n, l) > s(best, l)) best = n;
    const double y0 = s(best - 1, l), y1 = s(best, l), y2 = s(best + 1, l);
    t.push_back(rec.time[best] + 0.5 * (y0 - y2) / (y0 - 2.0 * y1 + y2) * r.sample_interval);
    z.push_back(r.layer_z[l]);
  }
  double mz = 0.0, mt = 0.0, szt = 0.0, szz = 0.0;
  for (std::size_t k = 0; k < z.size(); ++k) mz += z[k] / z.size(), mt += t[k] / t.size();
  for (std::size_t k = 0; k < z.size(); ++k) szt += (z[k] - mz) * (t[k] - mt), szz += (z[k] - mz) * (z[k] - mz);
  return szz / szt;
}

// ... of sigma_az (a = 0: sigma_xz, 2: sigma_zz).
double peak_speed(const WaveResult& r, int a, std::size_t first, std::size_t last) {
  const std::size_t nl = static_cast<std::size_t>(r.recording.layers);
  return peak_speed_of(r, [&](std::size_t n, std::size_t l) { return r.recording.stress[(n * nl + l) * 9 + 3 * a + 2]; }, first, last);
}

// A low-frequency Ricker wave of `mode` on 4 x 4 x `layers` monodisperse layers, its peak speed
// over layers 10 .. `last` (100 and 50: the reflection from the far end comes 600 us after it).
struct ModeRun {
  WaveResult result;
  double speed = 0.0;
};
ModeRun low_frequency_run(Config config, int layers = 100, std::size_t last = 50) {
  config.packing.layers = layers;
  Progress quiet(true);
  ModeRun run;
  run.result = run_wave(build_packing(config), config, quiet);
  run.speed = peak_speed(run.result, config.wave.mode == "s" ? 0 : 2, 10, last);
  return run;
}

}  // namespace

TEST(DrivenSource, ALowFrequencyRickerWaveTravelsAtTheLatticesGroupVelocity) {
  // 5 kHz, a tenth of the cut-off f_c = v / (pi d): the chain's group velocity v cos(asin(f / f_c))
  // is 0.995 v.
  Config config = ricker_case();
  config.wave.frequency = 5e3;
  config.wave.duration = 8e-4;
  const double speed = low_frequency_run(config).speed;
  const double v = theory_speed_monodisperse(config), fc = lattice_cutoff_frequency(config);
  const double group = v * std::cos(std::asin(config.wave.frequency / fc));
  EXPECT_NEAR(speed / group, 1.0, 2e-3) << speed << " m/s against " << group << " m/s (long waves: " << v << ")";
}

TEST(SWave, OnTheFrictionlessLatticeTravelsAtTheChainsGroupVelocityOfHalfTheStiffness) {
  // The source moves along x (wave.mode = "s"); sigma_xz's peak travels at the S branch's group
  // velocity, the long-wave speed v_P / sqrt 2 = sqrt(C_xzxz / rho) of the contact network.
  Config config = ricker_case();
  config.wave.mode = "s";
  config.wave.frequency = 3e3;
  config.wave.duration = 1.2e-3;
  const ModeRun run = low_frequency_run(config);
  const auto tensor = analysis::stiffness_tensor(run.result.network);
  const double christoffel = analysis::christoffel_speeds(tensor, {0.0, 0.0, 1.0}).s_fast;
  EXPECT_NEAR(christoffel / (theory_speed_monodisperse(config) / std::numbers::sqrt2), 1.0, 1e-9);
  const double fc = lattice_cutoff_frequency(config);
  const double group = christoffel * std::cos(std::asin(config.wave.frequency / fc));
  EXPECT_NEAR(run.speed / group, 1.0, 2e-3) << run.speed << " m/s against " << group << " m/s";
  // the source moved along x only: no P wave (sigma_zz of layer 30 stays at rest to rounding)
  const auto& rec = run.result.recording;
  double zz = 0.0, xz = 0.0;
  for (std::size_t n = 0; n < rec.samples(); ++n) {
    zz = std::max(zz, std::abs(rec.sigma_zz(n, 30) - rec.sigma_zz(0, 30)));
    xz = std::max(xz, std::abs(rec.stress[(n * 100 + 30) * 9 + 2]));
  }
  EXPECT_LT(zz, 1e-3 * xz);
}

TEST(SWave, WithTangentialSpringsMatchesChristoffelOnTheStiffnessTensorWithinOnePercent) {
  // k_t = k_n / 2 (linear tangential springs, mu = 0.5: nothing slides at v0 = 1e-3 m/s): the
  // spheres now spin, and the S speed is sqrt(C_xzxz / rho) with the tangential term, sqrt(3/2)
  // times the frictionless one.
  Config config = ricker_case();
  config.wave.mode = "s";
  config.wave.frequency = 3e3;
  config.wave.duration = 0.85e-3;
  with_tangential_springs(config);
  const ModeRun run = low_frequency_run(config, 60, 35);  // (the reflection comes 370 us after the peak)
  const auto tensor = analysis::stiffness_tensor(run.result.network);
  const double christoffel = analysis::christoffel_speeds(tensor, {0.0, 0.0, 1.0}).s_fast;
  EXPECT_NEAR(run.speed / christoffel, 1.0, 1e-2) << run.speed << " m/s against Christoffel " << christoffel << " m/s";
  Config frictionless = config;
  frictionless.contact.tangential = "none";
  frictionless.contact.tangential_stiffness = 0.0;
  EXPECT_NEAR(christoffel / mode_speed_monodisperse(frictionless), std::sqrt(1.5), 1e-9);
}

// A 3 kHz Ricker source of `mode` on 4 x 4 x 60 layers with tangential springs k_t = k_n / 2.
Config long_wave_with_spins(const char* mode, double duration) {
  Config config = ricker_case();
  config.wave.mode = mode;
  config.wave.frequency = 3e3;
  config.wave.duration = duration;
  with_tangential_springs(config);
  config.packing.layers = 60;
  return config;
}

// ... of the layers' spin about y (layers 10 .. last).
double spin_peak_speed(const WaveResult& r, std::size_t last) {
  const std::size_t nl = static_cast<std::size_t>(r.recording.layers);
  return peak_speed_of(r, [&](std::size_t n, std::size_t l) { return r.recording.layer_spin[(n * nl + l) * 3 + 1]; }, 10, last);
}

TEST(RotationalSource, BelowTheGapItsSpinsTravelWithTheSWaveAtTheChristoffelSpeedWithinOnePercent) {
  // wave.mode = "rotation": the source layer's spheres spin about y (a 3 kHz Ricker of surface
  // speed v0, far below the rotational gap at 78 kHz). Through the tangential springs the spins
  // launch the S wave, polarised along x, whose rotation the layers' spins carry: their peak
  // travels at sqrt(C_xzxz / rho), and the layers move along x, not z.
  const Config config = long_wave_with_spins("rotation", 0.85e-3);
  Progress quiet(true);
  const WaveResult r = run_wave(build_packing(config), config, quiet);
  const double christoffel = analysis::christoffel_speeds(analysis::stiffness_tensor(r.network), {0.0, 0.0, 1.0}).s_fast;
  EXPECT_NEAR(spin_peak_speed(r, 35) / christoffel, 1.0, 1e-2);
  const auto& rec = r.recording;
  double vx = 0.0, vz = 0.0;
  for (std::size_t n = 0; n < rec.samples(); ++n) {
    vx = std::max(vx, std::abs(rec.layer_velocity[(n * 60 + 20) * 3 + 0]));
    vz = std::max(vz, std::abs(rec.layer_velocity[(n * 60 + 20) * 3 + 2]));
  }
  EXPECT_GT(vx, 0.0);
  EXPECT_LT(vz, 1e-3 * vx);
  // the source's energy scale: its spheres' spin energy at v0 / r; and its recorded spin peaks there
  const double m = sphere_mass(config.packing.radius, config.packing.density);
  EXPECT_NEAR(r.injected_energy, 16 * 0.5 * sphere_inertia(m, config.packing.radius) * 1.0, 1e-12 * r.injected_energy);
  double source_spin = 0.0;
  for (std::size_t n = 0; n < rec.samples(); ++n) source_spin = std::max(source_spin, rec.layer_spin[(n * 60 + 0) * 3 + 1]);
  EXPECT_NEAR(source_spin, config.wave.velocity / config.packing.radius, 1e-2 * source_spin);
}

TEST(RotationalSource, AKickSpinsEverySphereOfTheLayerAtVelocityOverItsRadiusAndNothingElse) {
  Config config = test::small_case(6);
  config.packing.polydispersity = 2.0;  // radii differ: each sphere its own v0 / r
  with_tangential_springs(config);
  System system = make_system(build_packing(config), config);
  Particles& p = system.particles;
  const double injected = spin_layer(p, 2, 1, 1e-3);
  double expected = 0.0;
  for (std::size_t i = 0; i < p.size(); ++i) {
    const bool source = !p.frozen[i] && p.layer[i] == 2;
    EXPECT_DOUBLE_EQ(p.angular_velocity[i].y, source ? 1e-3 / p.radius[i] : 0.0) << i;
    EXPECT_EQ(p.angular_velocity[i].x, 0.0);
    EXPECT_EQ(p.velocity[i].z, 0.0);
    if (source) expected += 0.5 * p.inertia(i) * std::pow(1e-3 / p.radius[i], 2);
  }
  EXPECT_NEAR(injected, expected, 1e-12 * expected);
  EXPECT_NEAR(layer_spin_energy(p, 2, 1e-3), expected, 1e-12 * expected);
}

TEST(RotationalSource, IsRefusedForALawWithoutTorquesNamingTheKeysThatGiveThem) {
  Config config = ricker_case();
  config.wave.mode = "rotation";
  try {
    validate(config);
    FAIL() << "a spinning source without torques was accepted";
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("wave.mode = \"rotation\""), std::string::npos) << e.what();
    EXPECT_NE(std::string(e.what()).find("contact.tangential_stiffness"), std::string::npos) << e.what();
  }
}

TEST(SWave, WithTangentialSpringsTheRecordedLayerSpinsAreHalfTheCurlOfTheLayerVelocity) {
  // The long S wave (3 kHz, 45 layers a wavelength) carries the spheres' spins along: each layer's
  // recorded mean spin about y is the medium's rotation rate, (1/2) dv_x/dz, here from the layer
  // velocities above and below. A frictionless run records no spins (its spheres cannot turn).
  Config config = long_wave_with_spins("s", 0.5e-3);
  Progress quiet(true);
  const WaveResult run = run_wave(build_packing(config), config, quiet);
  const Recording& rec = run.recording;
  ASSERT_EQ(rec.layer_spin.size(), rec.layer_velocity.size());
  const double d = lattice_layer_spacing(config.packing.radius, config.packing.overlap());
  const int l = 20;
  double peak = 0.0, worst = 0.0, spin_peak = 0.0, curl_peak = 0.0, spin_x = 0.0;
  for (std::size_t n = 0; n < rec.samples(); ++n) {
    const auto at = [&](int layer, int axis) { return (n * rec.layers + static_cast<std::size_t>(layer)) * 3 + static_cast<std::size_t>(axis); };
    const double spin = rec.layer_spin[at(l, 1)];
    const double curl = 0.5 * (rec.layer_velocity[at(l + 1, 0)] - rec.layer_velocity[at(l - 1, 0)]) / (2.0 * d);
    peak = std::max(peak, std::abs(curl));
    worst = std::max(worst, std::abs(spin - curl));
    spin_peak = std::max(spin_peak, std::abs(spin));
    curl_peak = std::max(curl_peak, std::abs(curl));
    spin_x = std::max(spin_x, std::abs(rec.layer_spin[at(l, 0)]));
  }
  ASSERT_GT(peak, 0.0);
  // measured: peaks 1.0 % apart, the largest difference 1.7 % of the peak
  EXPECT_NEAR(spin_peak / curl_peak, 1.0, 2e-2);
  EXPECT_LT(worst, 3e-2 * peak) << "largest |spin - curl / 2| " << worst << " rad/s of " << peak;
  // the source moves along x and the lattice is mirror-symmetric in y: no spin about x (measured:
  // 3e-8 of the spin about y)
  EXPECT_LT(spin_x, 1e-6 * spin_peak);

  Config frictionless = config;
  frictionless.contact.tangential = "none";
  frictionless.contact.tangential_stiffness = 0.0;
  frictionless.wave.duration = 0.1e-3;
  EXPECT_TRUE(run_wave(build_packing(frictionless), frictionless, quiet).recording.layer_spin.empty());
}

TEST(WavePulseKeys, AreCheckedWithTheirFix) {
  EXPECT_NE(error_of("[wave]\nfrequency = 1e4\n").find("wave.frequency = 10000 Hz is for a driven pulse"), std::string::npos)
      << error_of("[wave]\nfrequency = 1e4\n");
  const std::string none = error_of("[wave]\npulse = \"ricker\"\n");
  EXPECT_NE(none.find("wave.pulse = \"ricker\" needs wave.frequency [Hz] > 0"), std::string::npos) << none;
  EXPECT_NE(none.find("e.g. wave.frequency = 1.23e+04"), std::string::npos) << none;
  const std::string fast = error_of("[wave]\npulse = \"burst\"\nfrequency = 5e5\n");
  EXPECT_NE(fast.find("at least 50 steps a period; use wave.frequency <= 2e+05 Hz or wave.time_step <= 4e-08 s"),
            std::string::npos) << fast;
  const std::string coarse = error_of("[wave]\npulse = \"ricker\"\nfrequency = 1e5\nsample_interval = 1e-5\n");
  EXPECT_NE(coarse.find("wave.sample_interval <= 2.5e-06 s"), std::string::npos) << coarse;
  const std::string shape = error_of("[wave]\npulse = \"gauss\"\n");
  EXPECT_NE(shape.find("\"kick\" | \"ricker\" | \"burst\""), std::string::npos) << shape;
  EXPECT_EQ(error_of("[wave]\npulse = \"burst\"\nfrequency = 2e4\ncycles = 4\n"), "");
  const std::string mode = error_of("[wave]\nmode = \"rotational\"\n");
  EXPECT_NE(mode.find("\"p\" | \"s\" | \"rotation\""), std::string::npos) << mode;
  // what the LAMMPS export cannot reproduce is refused, naming the key
  for (const auto& [key, value] : {std::pair{"mode", "s"}, std::pair{"pulse", "ricker"}}) {
    Config c = ricker_case();
    c.wave.pulse = "kick";
    c.wave.frequency = 0.0;
    (std::string(key) == "mode" ? c.wave.mode : c.wave.pulse) = value;
    if (c.wave.pulse == "ricker") c.wave.frequency = 1e4;
    try {
      lammps_export(build_packing(c), c, "test");
      ADD_FAILURE() << "export-lammps took wave." << key << " = " << value;
    } catch (const Error& e) {
      EXPECT_NE(std::string(e.what()).find(std::string("wave.") + key), std::string::npos) << e.what();
    }
  }
  // the automatic duration lasts the pulse longer
  Config kick = test::small_case(40), ricker = ricker_case();
  ricker.wave.duration = kick.wave.duration = 0.0;
  EXPECT_NEAR(wave_duration(ricker) - wave_duration(kick), 3.0 / ricker.wave.frequency, 1e-15);
}
