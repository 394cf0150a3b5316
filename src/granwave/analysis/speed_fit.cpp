#include "granwave/analysis/speed_fit.hpp"

#include <algorithm>
#include <cmath>
#include <fmt/format.h>

#include "granwave/core/error.hpp"

namespace granwave::analysis {

namespace {

std::size_t resolve(long index, std::size_t n) {
  const long size = static_cast<long>(n);
  long i = index < 0 ? size + index : index;
  return static_cast<std::size_t>(std::clamp(i, 0L, size));
}

double median(std::vector<double> v) {
  const std::size_t n = v.size();
  std::nth_element(v.begin(), v.begin() + n / 2, v.end());
  const double hi = v[n / 2];
  if (n % 2 == 1) return hi;
  return 0.5 * (hi + *std::max_element(v.begin(), v.begin() + n / 2));
}

}  // namespace

SpeedFit fit_speed(std::span<const double> z, std::span<const double> t, const SpeedFitSettings& settings) {
  if (z.size() != t.size()) {
    throw Error(fmt::format("fit_speed: {} positions but {} arrival times; give one time per layer", z.size(), t.size()));
  }
  if (!(settings.jump_factor > 0.0)) throw Error(fmt::format("fit_speed: jump_factor = {} must be > 0", settings.jump_factor));
  SpeedFit fit;
  const std::size_t n = z.size();
  fit.first = resolve(settings.first, n);
  fit.last = std::max(fit.first, resolve(settings.last, n));
  fit.residual_time.assign(n, SpeedFit::nan);

  std::vector<std::size_t> used;
  for (std::size_t i = fit.first; i < fit.last; ++i)
    if (std::isfinite(t[i]) && std::isfinite(z[i])) used.push_back(i);
  fit.used = used.size();
  if (used.size() < 3) return fit;

  // Least squares with centred sums (stable for t ~ 1e-3 s).
  double tm = 0.0, zm = 0.0;
  for (auto i : used) tm += t[i], zm += z[i];
  tm /= static_cast<double>(used.size());
  zm /= static_cast<double>(used.size());
  double stt = 0.0, stz = 0.0;
  for (auto i : used) stt += (t[i] - tm) * (t[i] - tm), stz += (t[i] - tm) * (z[i] - zm);
  if (!(stt > 0.0)) return fit;
  fit.speed = stz / stt;
  fit.intercept = zm - fit.speed * tm;
  double ss = 0.0, worst = -1.0;
  for (auto i : used) {
    const double r = z[i] - (fit.speed * t[i] + fit.intercept);
    ss += r * r;
    fit.residual_time[i] = -r / fit.speed;
    if (std::abs(r) > worst) worst = std::abs(r), fit.max_residual_entry = i;
  }
  const double dof = static_cast<double>(used.size()) - 2.0;
  fit.speed_error = dof > 0 ? std::sqrt(ss / dof / stt) : SpeedFit::nan;
  fit.rms_residual_position = std::sqrt(ss / static_cast<double>(used.size()));
  fit.max_residual_position = worst;
  fit.max_residual_time = worst / std::abs(fit.speed);
  fit.ok = true;

  // Steps in the arrival-time sequence.
  std::vector<double> per_entry;
  per_entry.reserve(used.size() - 1);
  for (std::size_t k = 0; k + 1 < used.size(); ++k)
    per_entry.push_back((t[used[k + 1]] - t[used[k]]) / static_cast<double>(used[k + 1] - used[k]));
  fit.median_step = median(per_entry);
  const double limit = settings.jump_factor * std::abs(fit.median_step);
  for (std::size_t k = 0; k + 1 < used.size(); ++k) {
    const double excess = (t[used[k + 1]] - t[used[k]]) - fit.median_step * static_cast<double>(used[k + 1] - used[k]);
    if (std::abs(excess) > limit) {
      fit.steps.push_back({used[k + 1], excess});
      if (!fit.step_detected || std::abs(excess) > std::abs(fit.step_size)) {
        fit.step_entry = used[k + 1];
        fit.step_size = excess;
      }
      fit.step_detected = true;
    }
  }
  return fit;
}

}  // namespace granwave::analysis
