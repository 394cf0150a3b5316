#pragma once
// The time history of the source: what the excited layer does (study/wave_experiment.cpp).
//   kick:   at t = 0 every sphere of the excited layer gets v_z = v0, then moves freely (the
//           reference study's impulse; no frequency);
//   ricker: the layer's velocity is driven as a Ricker wavelet of peak frequency f,
//           V(t) = v0 (1 - 2 pi^2 f^2 s^2) exp(-pi^2 f^2 s^2), s = t - t0, t0 = 1.5 / f; its
//           amplitude spectrum, proportional to (f'/f)^2 exp(-(f'/f)^2), peaks at f' = f;
//   burst:  V(t) = v0 sin(2 pi f t) sin^2(pi t / T), 0 <= t <= T = cycles / f (a Hann-windowed
//           tone burst of `cycles` periods).
// Both driven pulses end at rest with no net displacement (their velocity integrates to zero:
// the Ricker wavelet to within 1e-9 of v0 / f, the burst exactly), after which the layer moves
// freely again.
#include <string>

namespace granwave {

enum class PulseShape { kick, ricker, burst };

struct Pulse {
  PulseShape shape = PulseShape::kick;
  double amplitude = 0.0;  // v0 [m/s]
  double frequency = 0.0;  // f [Hz] (ricker: peak frequency; burst: carrier)
  int cycles = 3;          // periods of the burst

  // "kick" | "ricker" | "burst" (the values of wave.pulse); throws std::invalid_argument otherwise
  static PulseShape shape_of(const std::string& name);

  bool driven() const { return shape != PulseShape::kick; }
  // How long the source is driven [s] (0 for a kick, or without a frequency): ricker 3 / f, burst cycles / f.
  double duration() const;
  // When the pulse peaks [s]: the Ricker wavelet's centre 1.5 / f, the burst's middle, 0 for a kick.
  double centre() const;
  // The driven velocity of the source at time t [m/s]; 0 outside [0, duration] (and for a kick).
  double velocity(double t) const;
};

}  // namespace granwave
