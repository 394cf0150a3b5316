#pragma once
// Spectra in time of every layer's signal, and the frequency-space map.
//
// Input: signals[nt][nl] (row-major: sample index first, layer second, as sigma_zz in
// results.h5), uniformly sampled every dt [s]; for the wave runs the stress perturbation
// s = sigma_zz - sigma_zz(rest) [Pa], which has no static part, so nothing is removed (no mean, no
// trend) before the transform.
//
// Window: the symmetric Hann window w_n over the whole recorded span (window.hpp; zero at the first
// and last sample). For each layer, X_k = sum_n w_n s_n exp(-2 pi i k n / nt), k = 0 .. nt/2, at
// the frequencies f_k = k / (nt dt) [Hz] (FFTW r2c, FFTW_ESTIMATE: deterministic).
//
// Normalisation (one-sided, c_k = 2 for 0 < k < nt/2, c_k = 1 at f = 0 and at the Nyquist bin of
// an even nt):
//   amplitude A_k = c_k |X_k| / sum_n w_n        [Pa]: a sinusoid a cos(2 pi f t + phi) with f on
//                                                 a bin shows A = a there (coherent gain removed);
//   power     P_k = c_k |X_k|^2 dt / sum_n w_n^2 [Pa^2/Hz]: one-sided power spectral density, so
//                                                 sum_k P_k / (nt dt) ~ mean square of the signal.
// The frequency-space map is the amplitude A against frequency and layer (distance from the
// source), i.e. `amplitude` below.
#include <cstddef>
#include <span>
#include <vector>

namespace granwave::analysis {

struct LayerSpectra {
  std::size_t frequencies = 0;    // nf = nt/2 + 1
  std::size_t layers = 0;         // nl
  double sample_interval = 0.0;   // dt [s]
  std::vector<double> frequency;  // [nf] f_k [Hz]
  std::vector<double> amplitude;  // [nf][nl] A [Pa]: the frequency-space map
  std::vector<double> power;      // [nf][nl] P [Pa^2/Hz]

  double amplitude_at(std::size_t k, std::size_t layer) const { return amplitude[k * layers + layer]; }
  double power_at(std::size_t k, std::size_t layer) const { return power[k * layers + layer]; }
};

// f_k = k / (n dt), k = 0 .. n/2 [Hz].
std::vector<double> fft_frequencies(std::size_t n, double dt);

// Throws granwave::Error if signals.size() != nt * nl, nt < 3, nl == 0 or dt <= 0.
LayerSpectra layer_spectra(std::span<const double> signals, std::size_t nt, std::size_t nl, double dt);

}  // namespace granwave::analysis
