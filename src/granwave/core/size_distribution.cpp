#include "granwave/core/size_distribution.hpp"

#include <cmath>
#include <numbers>

namespace granwave {

namespace {

constexpr double kTruncation = 2.5;  // lognormal: +/- this many sigma of ln r

double normal_cdf(double x) { return 0.5 * std::erfc(-x / std::numbers::sqrt2); }

// x with normal_cdf(x) = p, p in (Phi(-T), Phi(T)): Newton from 0 (the cdf is smooth and its
// derivative bounded below on [-T, T]), ending where the step falls under 1e-15.
double normal_quantile(double p) {
  double x = 0.0;
  for (int i = 0; i < 100; ++i) {
    const double pdf = std::exp(-0.5 * x * x) / std::sqrt(2.0 * std::numbers::pi);
    const double step = (normal_cdf(x) - p) / pdf;
    x = std::fmax(-kTruncation, std::fmin(kTruncation, x - step));
    if (std::abs(step) < 1e-15) break;
  }
  return x;
}

// The number mean of r^power: midpoint rule over u in [0, 1) (r(u) is smooth and monotone).
double mean_power(const SizeDistribution& d, int power) {
  constexpr int kPoints = 20000;
  double sum = 0.0;
  for (int i = 0; i < kPoints; ++i) sum += std::pow(d.radius_at((i + 0.5) / kPoints), power);
  return sum / kPoints;
}

}  // namespace

double SizeDistribution::smallest() const {
  return kind == Kind::Uniform ? radius * (1.0 - spread) : radius * std::exp(-kTruncation * spread);
}

double SizeDistribution::largest() const {
  return kind == Kind::Uniform ? radius * (1.0 + spread) : radius * std::exp(kTruncation * spread);
}

double SizeDistribution::radius_at(double u) const {
  if (spread == 0.0) return radius;
  if (kind == Kind::Uniform) return radius * (1.0 + spread * (2.0 * u - 1.0));
  const double lo = normal_cdf(-kTruncation), hi = normal_cdf(kTruncation);
  return radius * std::exp(spread * normal_quantile(lo + u * (hi - lo)));
}

double SizeDistribution::mean_radius() const {
  if (kind == Kind::Uniform || spread == 0.0) return radius;
  return mean_power(*this, 1);
}

double SizeDistribution::mean_radius_cubed() const {
  if (spread == 0.0) return radius * radius * radius;
  if (kind == Kind::Uniform) return radius * radius * radius * (1.0 + spread * spread);  // <(1 + s x)^3>, x uniform in [-1, 1]
  return mean_power(*this, 3);
}

double SizeDistribution::mean_volume() const { return 4.0 / 3.0 * std::numbers::pi * mean_radius_cubed(); }

}  // namespace granwave
