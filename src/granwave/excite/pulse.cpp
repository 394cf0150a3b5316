#include "granwave/excite/pulse.hpp"

#include <cmath>
#include <numbers>
#include <stdexcept>

namespace granwave {

namespace {
constexpr double kRickerCentre = 1.5;  // t0 f: at t = 0 and t = 2 t0 the wavelet is 1e-8 of its peak
}

PulseShape Pulse::shape_of(const std::string& name) {
  if (name == "kick") return PulseShape::kick;
  if (name == "ricker") return PulseShape::ricker;
  if (name == "burst") return PulseShape::burst;
  throw std::invalid_argument("unknown pulse shape '" + name + "'");
}

double Pulse::duration() const {
  if (!(frequency > 0.0)) return 0.0;  // (a case not yet validated: no pulse to wait for)
  switch (shape) {
    case PulseShape::kick: return 0.0;
    case PulseShape::ricker: return 2.0 * kRickerCentre / frequency;
    case PulseShape::burst: return cycles / frequency;
  }
  return 0.0;
}

double Pulse::centre() const { return 0.5 * duration(); }

double Pulse::velocity(double t) const {
  if (!driven() || !(duration() > 0.0) || t < 0.0 || t > duration()) return 0.0;
  constexpr double pi = std::numbers::pi;
  if (shape == PulseShape::ricker) {
    const double a = pi * frequency * (t - kRickerCentre / frequency);
    return amplitude * (1.0 - 2.0 * a * a) * std::exp(-a * a);
  }
  const double window = std::sin(pi * t / duration());
  return amplitude * std::sin(2.0 * pi * frequency * t) * window * window;
}

}  // namespace granwave
