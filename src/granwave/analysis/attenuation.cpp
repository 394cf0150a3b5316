#include "granwave/analysis/attenuation.hpp"

#include <algorithm>
#include <cmath>
#include <fmt/format.h>
#include <limits>
#include <memory>
#include <numbers>

#include "granwave/analysis/fftw_support.hpp"
#include "granwave/analysis/parabola.hpp"
#include "granwave/analysis/spectra.hpp"
#include "granwave/core/error.hpp"

namespace granwave::analysis {

namespace {

constexpr double kNan = std::numeric_limits<double>::quiet_NaN();

// Tukey window of n samples: cosine tapers over `taper` x n at each end, 1 between.
std::vector<double> tukey_window(std::size_t n, double taper) {
  std::vector<double> w(n, 1.0);
  const double edge = taper * static_cast<double>(n - 1);
  for (std::size_t i = 0; i < n; ++i) {
    const double x = std::min(static_cast<double>(i), static_cast<double>(n - 1 - i));
    if (x < edge) w[i] = 0.5 * (1.0 - std::cos(std::numbers::pi * x / edge));
  }
  return w;
}

void check(const AttenuationSettings& s) {
  if (!(s.window > 0.0) || !std::isfinite(s.window))
    throw Error(fmt::format("analysis: attenuation_window = {} s must be > 0", s.window));
  if (!(s.taper > 0.0 && s.taper <= 0.5)) throw Error(fmt::format("analysis: attenuation_taper = {} must be in (0, 0.5]", s.taper));
  if (!(s.cutoff_db > 0.0) || !std::isfinite(s.cutoff_db))
    throw Error(fmt::format("analysis: cutoff_db = {} must be > 0", s.cutoff_db));
  if (!(s.reference_max_frequency > 0.0))
    throw Error(fmt::format("analysis: cutoff_reference_frequency = {} Hz must be > 0", s.reference_max_frequency));
  for (const auto& b : s.bands)
    if (!(b[0] >= 0.0 && b[1] > b[0])) throw Error(fmt::format("analysis: band [{}, {}] Hz must have 0 <= lo < hi", b[0], b[1]));
}

}  // namespace

double Attenuation::alpha_at(double f) const {
  if (frequency.size() < 2 || !(f >= frequency.front() && f <= frequency.back())) return kNan;
  const auto hi = std::upper_bound(frequency.begin(), frequency.end(), f);
  if (hi == frequency.end()) return alpha.back();
  const std::size_t k = static_cast<std::size_t>(hi - frequency.begin());
  const double x = (f - frequency[k - 1]) / (frequency[k] - frequency[k - 1]);
  return alpha[k - 1] + x * (alpha[k] - alpha[k - 1]);
}

Attenuation attenuation(std::span<const double> time, const std::function<std::span<const double>(std::size_t)>& signal,
                        std::span<const double> distance, std::span<const double> lobe_time,
                        std::span<const double> t_reflect, std::size_t fit_first, std::size_t fit_last, double speed,
                        const AttenuationSettings& settings) {
  check(settings);
  const std::size_t ne = distance.size(), nt = time.size();
  if (lobe_time.size() != ne || t_reflect.size() != ne) {
    throw Error(fmt::format("attenuation: {} distances but {} lobe times and {} cut-offs; give one of each per entry", ne,
                            lobe_time.size(), t_reflect.size()));
  }
  if (nt < 3) throw Error("attenuation: fewer than 3 samples");
  const double dt = (time[nt - 1] - time[0]) / static_cast<double>(nt - 1);
  const auto nw = static_cast<std::size_t>(std::llround(settings.window / dt));
  Attenuation a;
  if (nw < 8 || nw > nt) {
    a.why_not = fmt::format("the window of {:.3g} s holds {} samples of {:.3g} s, the record {}: it needs 8 to {}; set "
                            "analysis.attenuation_window", settings.window, nw, dt, nt, nt);
    return a;
  }
  std::size_t padded = 1;
  while (padded < 4 * nw) padded *= 2;

  a.entries = ne;
  a.window = static_cast<double>(nw) * dt;
  a.speed = speed;
  a.frequency = fft_frequencies(padded, dt);
  const std::size_t nf = a.frequency.size();
  a.frequencies = nf;
  a.amplitude.assign(ne * nf, kNan);
  const std::vector<double> w = tukey_window(nw, settings.taper);
  double sw = 0.0;
  for (double v : w) sw += v;

  auto in = detail::real_buffer(padded);
  auto out = detail::complex_buffer(nf);
  std::unique_ptr<detail::Plan> plan;
  {
    std::lock_guard lock(detail::planner_mutex());
    plan = std::make_unique<detail::Plan>(fftw_plan_dft_r2c_1d(static_cast<int>(padded), in.get(), out.get(), FFTW_ESTIMATE));
  }
  std::vector<bool> has(ne, false);
  for (std::size_t e = 0; e < ne; ++e) {
    if (!std::isfinite(lobe_time[e])) continue;
    const double start = lobe_time[e] - 0.5 * a.window;
    if (start < time[0]) continue;
    const auto i0 = static_cast<std::size_t>(std::llround((start - time[0]) / dt));
    if (i0 + nw > nt || time[std::min(i0 + nw, nt - 1)] > t_reflect[e]) continue;
    const std::span<const double> s = signal(e);
    std::fill(in.get(), in.get() + padded, 0.0);
    for (std::size_t i = 0; i < nw; ++i) in[i] = w[i] * s[i0 + i];
    plan->execute();
    for (std::size_t k = 0; k < nf; ++k)
      a.amplitude[e * nf + k] = (k == 0 ? 1.0 : 2.0) * std::hypot(out[k][0], out[k][1]) / sw;
    has[e] = true;
  }

  // alpha(f): -d ln A / dz over the fit window
  std::vector<std::size_t> used;
  for (std::size_t e = fit_first; e < std::min(fit_last, ne); ++e)
    if (has[e]) used.push_back(e);
  a.used = used.size();
  a.alpha.assign(nf, kNan);
  a.alpha_error.assign(nf, kNan);
  a.q.assign(nf, kNan);
  if (used.size() >= 3) {
    double zm = 0.0;
    for (auto e : used) zm += distance[e];
    zm /= static_cast<double>(used.size());
    double szz = 0.0;
    for (auto e : used) szz += (distance[e] - zm) * (distance[e] - zm);
    for (std::size_t k = 0; k < nf && szz > 0.0; ++k) {
      double ym = 0.0;
      bool positive = true;
      for (auto e : used) {
        const double v = a.amplitude[e * nf + k];
        positive = positive && v > 0.0;
        ym += positive ? std::log(v) : 0.0;
      }
      if (!positive) continue;
      ym /= static_cast<double>(used.size());
      double szy = 0.0;
      for (auto e : used) szy += (distance[e] - zm) * (std::log(a.amplitude[e * nf + k]) - ym);
      const double slope = szy / szz;
      double ss = 0.0;
      for (auto e : used) {
        const double r = std::log(a.amplitude[e * nf + k]) - (ym + slope * (distance[e] - zm));
        ss += r * r;
      }
      a.alpha[k] = -slope;
      a.alpha_error[k] = std::sqrt(ss / (static_cast<double>(used.size()) - 2.0) / szz);
      if (speed > 0.0 && k > 0) a.q[k] = std::numbers::pi * a.frequency[k] / (a.alpha[k] * speed);
    }
  }

  // cut-off and band peaks of each entry's pulse spectrum
  const double drop = std::pow(10.0, -settings.cutoff_db / 20.0);
  const std::size_t nb = settings.bands.size();
  a.cutoff_frequency.assign(ne, kNan);
  a.band_peak.assign(ne * nb, kNan);
  for (std::size_t e = 0; e < ne; ++e) {
    if (!has[e]) continue;
    const double* A = a.amplitude.data() + e * nf;
    double level = 0.0;
    std::size_t k = 0;
    for (; k < nf && a.frequency[k] <= settings.reference_max_frequency; ++k) level = std::max(level, A[k]);
    const double target = drop * level;
    for (; k < nf && level > 0.0; ++k) {
      if (A[k] < target) {
        const double x = (20.0 * std::log10(target / A[k - 1])) / (20.0 * std::log10(A[k] / A[k - 1]));
        a.cutoff_frequency[e] = a.frequency[k - 1] + x * (a.frequency[k] - a.frequency[k - 1]);
        break;
      }
    }
    for (std::size_t b = 0; b < nb; ++b) {
      std::size_t best = 0;
      for (std::size_t j = 1; j + 1 < nf; ++j)
        if (a.frequency[j] >= settings.bands[b][0] && a.frequency[j] <= settings.bands[b][1] && (best == 0 || A[j] > A[best])) best = j;
      // a peak inside the band only: a maximum on its edge bin is the flank of something outside
      const bool inside = best > 0 && a.frequency[best - 1] >= settings.bands[b][0] && a.frequency[best + 1] <= settings.bands[b][1];
      if (inside && A[best] >= A[best - 1] && A[best] >= A[best + 1])
        a.band_peak[e * nb + b] = parabola_vertex(a.frequency[best - 1], A[best - 1], a.frequency[best], A[best],
                                                  a.frequency[best + 1], A[best + 1]).x;
    }
  }
  return a;
}

}  // namespace granwave::analysis
