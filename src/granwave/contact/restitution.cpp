#include "granwave/contact/restitution.hpp"

#include <cmath>
#include <map>
#include <mutex>
#include <numbers>

namespace granwave {

double restitution_alpha_linear(double e) {
  if (e >= 1.0) return 0.0;
  const double l = std::log(e);
  return 2.0 * (-l) / std::sqrt(std::numbers::pi * std::numbers::pi + l * l);
}

double hertz_restitution(double alpha) {
  // state (u, w = u'); u'' = -u^1.5 - c u^0.25 w
  const double c = alpha * std::sqrt(1.5);
  auto acc = [c](double u, double w) {
    const double p = u > 0.0 ? u : 0.0;
    return -p * std::sqrt(p) - c * std::sqrt(std::sqrt(p)) * w;
  };
  const double h = 5e-5;
  double u = 0.0, w = 1.0;
  for (int step = 0; step < 2'000'000; ++step) {
    const double k1u = w, k1w = acc(u, w);
    const double k2u = w + 0.5 * h * k1w, k2w = acc(u + 0.5 * h * k1u, w + 0.5 * h * k1w);
    const double k3u = w + 0.5 * h * k2w, k3w = acc(u + 0.5 * h * k2u, w + 0.5 * h * k2w);
    const double k4u = w + h * k3w, k4w = acc(u + h * k3u, w + h * k3w);
    const double un = u + h / 6.0 * (k1u + 2.0 * k2u + 2.0 * k3u + k4u);
    const double wn = w + h / 6.0 * (k1w + 2.0 * k2w + 2.0 * k3w + k4w);
    if (step > 0 && un <= 0.0) {
      // the separation velocity at u = 0, interpolated linearly within the last step
      const double f = u / (u - un);
      return -(w + f * (wn - w));
    }
    u = un, w = wn;
  }
  return 0.0;  // not separated: overdamped
}

double restitution_alpha_hertz(double e) {
  if (e >= 1.0) return 0.0;
  // a bisection costs about 0.1 s; a configuration asks for the same e many times
  static std::mutex mutex;
  static std::map<double, double> known;
  const std::lock_guard<std::mutex> lock(mutex);
  if (const auto it = known.find(e); it != known.end()) return it->second;
  double lo = 0.0, hi = 1.0;
  while (hertz_restitution(hi) > e) hi *= 2.0;
  for (int i = 0; i < 200 && hi - lo > 1e-14 * hi; ++i) {
    const double mid = 0.5 * (lo + hi);
    if (hertz_restitution(mid) > e) lo = mid;
    else hi = mid;
  }
  return known[e] = 0.5 * (lo + hi);
}

}  // namespace granwave
