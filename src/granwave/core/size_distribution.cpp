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

// Number weights of a table's sieve intervals (see the header), and their sum.
std::vector<double> interval_weights(const SizeDistribution& d, double* total) {
  const auto& x = d.sieve_diameter;
  const auto& f = d.sieve_passing;
  std::vector<double> w(x.size() > 1 ? x.size() - 1 : 0);
  *total = 0.0;
  for (std::size_t i = 0; i < w.size(); ++i) {
    w[i] = (f[i + 1] - f[i]) / (x[i + 1] - x[i]) * 0.5 * (1.0 / (x[i] * x[i]) - 1.0 / (x[i + 1] * x[i + 1]));
    *total += w[i];
  }
  return w;
}

// The first and last sieve interval that holds mass.
std::size_t first_interval(const SizeDistribution& d) {
  std::size_t i = 0;
  while (i + 2 < d.sieve_passing.size() && d.sieve_passing[i + 1] == d.sieve_passing[i]) ++i;
  return i;
}
std::size_t last_interval(const SizeDistribution& d) {
  std::size_t i = d.sieve_passing.size() - 2;
  while (i > 0 && d.sieve_passing[i + 1] == d.sieve_passing[i]) --i;
  return i;
}

}  // namespace

double SizeDistribution::smallest() const {
  if (kind == Kind::Table) return 0.5 * sieve_diameter[first_interval(*this)];
  return kind == Kind::Uniform ? radius * (1.0 - spread) : radius * std::exp(-kTruncation * spread);
}

double SizeDistribution::largest() const {
  if (kind == Kind::Table) return 0.5 * sieve_diameter[last_interval(*this) + 1];
  return kind == Kind::Uniform ? radius * (1.0 + spread) : radius * std::exp(kTruncation * spread);
}

double SizeDistribution::radius_at(double u) const {
  if (kind == Kind::Table) {
    double total = 0.0;
    const std::vector<double> w = interval_weights(*this, &total);
    double left = u * total;
    std::size_t i = first_interval(*this);
    const std::size_t last = last_interval(*this);
    while (i < last && left >= w[i]) left -= w[i++];
    const double v = std::fmin(1.0, left / w[i]);
    const double a = 1.0 / (sieve_diameter[i] * sieve_diameter[i]), b = 1.0 / (sieve_diameter[i + 1] * sieve_diameter[i + 1]);
    return 0.5 / std::sqrt(a - v * (a - b));
  }
  if (spread == 0.0) return radius;
  if (kind == Kind::Uniform) return radius * (1.0 + spread * (2.0 * u - 1.0));
  const double lo = normal_cdf(-kTruncation), hi = normal_cdf(kTruncation);
  return radius * std::exp(spread * normal_quantile(lo + u * (hi - lo)));
}

double SizeDistribution::mean_radius() const {
  if (kind != Kind::Table && (kind == Kind::Uniform || spread == 0.0)) return radius;
  return mean_power(*this, 1);
}

double SizeDistribution::mean_radius_cubed() const {
  if (kind == Kind::Table) return mean_power(*this, 3);
  if (spread == 0.0) return radius * radius * radius;
  if (kind == Kind::Uniform) return radius * radius * radius * (1.0 + spread * spread);  // <(1 + s x)^3>, x uniform in [-1, 1]
  return mean_power(*this, 3);
}

double SizeDistribution::mean_volume() const { return 4.0 / 3.0 * std::numbers::pi * mean_radius_cubed(); }

}  // namespace granwave
