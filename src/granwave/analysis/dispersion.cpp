#include "granwave/analysis/dispersion.hpp"

#include <algorithm>
#include <cmath>
#include <fmt/format.h>
#include <numbers>

#include "granwave/analysis/fftw_support.hpp"
#include "granwave/analysis/parabola.hpp"
#include "granwave/analysis/window.hpp"
#include "granwave/core/error.hpp"

namespace granwave::analysis {

DispersionMap dispersion_map(std::span<const double> signals, std::size_t nt, std::size_t nl, double dt,
                             double d, const DispersionSettings& settings) {
  if (nt < 3 || nl < 3 || signals.size() != nt * nl) {
    throw Error(fmt::format("dispersion_map: {} values for {} samples x {} layers; need nt >= 3, nl >= 3 and nt*nl values",
                            signals.size(), nt, nl));
  }
  if (!(dt > 0.0) || !(d > 0.0)) throw Error(fmt::format("dispersion_map: dt = {} s and d = {} m must be > 0", dt, d));
  if (settings.time_padding == 0) throw Error("dispersion_map: time_padding must be >= 1");
  const std::size_t np = settings.time_padding * nt;  // padded time length
  const std::size_t nf = np / 2 + 1;
  const std::vector<double> wt = settings.time_window ? hann_window(nt) : std::vector<double>(nt, 1.0);
  const std::vector<double> wz = settings.space_window ? hann_window(nl) : std::vector<double>(nl, 1.0);
  double swt = 0.0, swz = 0.0;
  for (double v : wt) swt += v;
  for (double v : wz) swz += v;

  // Layout [nl][np] real -> [nl][nf] complex: F(m', k) = sum_j sum_n x[j][n] e^{-2 pi i (m' j/nl + k n/np)}.
  auto in = detail::real_buffer(nl * np);
  auto out = detail::complex_buffer(nl * nf);
  std::unique_ptr<detail::Plan> plan;
  {
    std::lock_guard lock(detail::planner_mutex());
    plan = std::make_unique<detail::Plan>(
        fftw_plan_dft_r2c_2d(static_cast<int>(nl), static_cast<int>(np), in.get(), out.get(), FFTW_ESTIMATE));
  }
  for (std::size_t j = 0; j < nl; ++j)
    for (std::size_t n = 0; n < nt; ++n) in[j * np + n] = wz[j] * wt[n] * signals[n * nl + j];
  plan->execute();

  DispersionMap map;
  map.frequencies = nf;
  map.wavenumbers = nl;
  map.sample_interval = dt;
  map.layer_spacing = d;
  map.time_padding = settings.time_padding;
  map.frequency.resize(nf);
  for (std::size_t k = 0; k < nf; ++k) map.frequency[k] = static_cast<double>(k) / (static_cast<double>(np) * dt);
  map.wavenumber.resize(nl);
  const long half = static_cast<long>(nl / 2);
  for (std::size_t i = 0; i < nl; ++i) {
    const long m = static_cast<long>(i) - half;
    map.wavenumber[i] = 2.0 * std::numbers::pi * static_cast<double>(m) / (static_cast<double>(nl) * d);
  }
  // Y(k, m) = conj(F(-m mod nl, k)), so |Y(k, m)| = |F(-m mod nl, k)|.
  map.amplitude.resize(nf * nl);
  const double norm = 1.0 / (swt * swz);
  for (std::size_t k = 0; k < nf; ++k) {
    const double c = (k == 0 || (np % 2 == 0 && k == np / 2)) ? 1.0 : 2.0;
    for (std::size_t i = 0; i < nl; ++i) {
      const long m = static_cast<long>(i) - half;
      const std::size_t row = static_cast<std::size_t>(((-m) % static_cast<long>(nl) + static_cast<long>(nl)) % static_cast<long>(nl));
      const fftw_complex& y = out[row * nf + k];
      map.amplitude[k * nl + i] = c * norm * std::hypot(y[0], y[1]);
    }
  }
  return map;
}

double lattice_dispersion_frequency(double q, double k, double m, double d) {
  return std::sqrt(2.0 * k / m) / std::numbers::pi * std::abs(std::sin(0.5 * q * d));
}

double LatticeDispersion::frequency(double q) const { return lattice_dispersion_frequency(q, stiffness, mass, layer_spacing); }
double LatticeDispersion::max_frequency() const { return std::sqrt(2.0 * stiffness / mass) / std::numbers::pi; }
double LatticeDispersion::long_wave_speed() const { return layer_spacing * std::sqrt(2.0 * stiffness / mass); }

Ridge extract_ridge(const DispersionMap& map, const std::function<double(double)>& analytic) {
  const std::size_t nf = map.frequencies, nq = map.wavenumbers;
  Ridge r;
  r.wavenumber = map.wavenumber;
  r.frequency.assign(nq, Ridge::nan);
  r.amplitude.assign(nq, Ridge::nan);
  r.analytic.assign(nq, Ridge::nan);
  r.relative_deviation.assign(nq, Ridge::nan);
  r.valid.assign(nq, 0);
  const double df = nf > 1 ? map.frequency[1] - map.frequency[0] : 0.0;
  for (std::size_t m = 0; m < nq; ++m) {
    if (analytic) r.analytic[m] = analytic(map.wavenumber[m]);
    if (nf < 2) continue;
    std::size_t best = 1;
    for (std::size_t k = 2; k < nf; ++k)
      if (map.at(k, m) > map.at(best, m)) best = k;
    const double a1 = map.at(best, m);
    if (!(a1 > 0.0)) continue;
    double f = map.frequency[best], a = a1;
    if (best + 1 < nf) {
      const double a0 = map.at(best - 1, m), a2 = map.at(best + 1, m);
      if (a0 > 0.0 && a2 > 0.0) {
        const Vertex v = parabola_vertex(-1.0, std::log(a0), 0.0, std::log(a1), 1.0, std::log(a2));
        f += v.x * df;
        a = std::exp(v.y);
      } else {
        const Vertex v = parabola_vertex(-1.0, a0, 0.0, a1, 1.0, a2);
        f += v.x * df;
        a = v.y;
      }
    }
    r.frequency[m] = f;
    r.amplitude[m] = a;
    r.valid[m] = 1;
    if (analytic && r.analytic[m] > 0.0) r.relative_deviation[m] = (f - r.analytic[m]) / r.analytic[m];
  }
  return r;
}

RidgeSummary summarize_ridge(const Ridge& ridge, double q_min, double q_max) {
  RidgeSummary s;
  s.q_min = q_min;
  s.q_max = q_max;
  double sum = 0.0, worst = -1.0;
  for (std::size_t m = 0; m < ridge.wavenumber.size(); ++m) {
    const double q = ridge.wavenumber[m], dev = ridge.relative_deviation[m];
    if (!ridge.valid[m] || !std::isfinite(dev) || q < q_min || q > q_max) continue;
    ++s.points;
    sum += std::abs(dev);
    if (std::abs(dev) > worst) worst = std::abs(dev), s.q_at_max = q;
  }
  if (s.points > 0) {
    s.mean_abs_deviation = sum / static_cast<double>(s.points);
    s.max_abs_deviation = worst;
  }
  return s;
}

}  // namespace granwave::analysis
