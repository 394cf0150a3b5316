#include "granwave/analysis/spectra.hpp"

#include <cmath>
#include <fmt/format.h>

#include "granwave/analysis/fftw_support.hpp"
#include "granwave/analysis/window.hpp"
#include "granwave/core/error.hpp"

namespace granwave::analysis {

std::vector<double> fft_frequencies(std::size_t n, double dt) {
  std::vector<double> f(n / 2 + 1);
  for (std::size_t k = 0; k < f.size(); ++k) f[k] = static_cast<double>(k) / (static_cast<double>(n) * dt);
  return f;
}

LayerSpectra layer_spectra(std::span<const double> signals, std::size_t nt, std::size_t nl, double dt) {
  if (nt < 3 || nl == 0 || signals.size() != nt * nl) {
    throw Error(fmt::format("layer_spectra: {} values for {} samples x {} layers; need nt >= 3, nl >= 1 and nt*nl values",
                            signals.size(), nt, nl));
  }
  if (!(dt > 0.0) || !std::isfinite(dt)) throw Error(fmt::format("layer_spectra: sample interval {} s must be > 0", dt));
  const std::size_t nf = nt / 2 + 1;
  const std::vector<double> w = hann_window(nt);
  double sw = 0.0, sw2 = 0.0;
  for (double v : w) sw += v, sw2 += v * v;

  auto in = detail::real_buffer(nt * nl);
  auto out = detail::complex_buffer(nf * nl);
  std::unique_ptr<detail::Plan> plan;
  {
    std::lock_guard lock(detail::planner_mutex());
    const int n = static_cast<int>(nt);
    plan = std::make_unique<detail::Plan>(fftw_plan_many_dft_r2c(1, &n, static_cast<int>(nl), in.get(), nullptr, 1,
                                                                 static_cast<int>(nt), out.get(), nullptr, 1,
                                                                 static_cast<int>(nf), FFTW_ESTIMATE));
  }
  for (std::size_t t = 0; t < nt; ++t)
    for (std::size_t l = 0; l < nl; ++l) in[l * nt + t] = w[t] * signals[t * nl + l];
  plan->execute();

  LayerSpectra s;
  s.frequencies = nf;
  s.layers = nl;
  s.sample_interval = dt;
  s.frequency = fft_frequencies(nt, dt);
  s.amplitude.resize(nf * nl);
  s.power.resize(nf * nl);
  for (std::size_t k = 0; k < nf; ++k) {
    const double c = (k == 0 || (nt % 2 == 0 && k == nt / 2)) ? 1.0 : 2.0;
    for (std::size_t l = 0; l < nl; ++l) {
      const fftw_complex& x = out[l * nf + k];
      const double m2 = x[0] * x[0] + x[1] * x[1];
      s.amplitude[k * nl + l] = c * std::sqrt(m2) / sw;
      s.power[k * nl + l] = c * m2 * dt / sw2;
    }
  }
  return s;
}

}  // namespace granwave::analysis
