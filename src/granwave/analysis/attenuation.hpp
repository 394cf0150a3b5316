#pragma once
// The frequency content of the main pulse, quantified: attenuation alpha(f), quality factor Q(f),
// the cut-off frequency f_c against distance, and the peak frequency of each surviving band.
//
// Input, one entry per layer ordered by distance from the source (as the picks): the sample times
// (uniform, interval dt), signal(entry) -> s[nt] [Pa], distance z [m], the tracked main lobe's
// arrival t_m [s] (NaN: no pulse) and the reflection cut-off t_reflect [s].
//
// Pulse spectrum of an entry: the samples in [t_m - window/2, t_m + window/2), times a Tukey
// window (cosine tapers over `taper` of its length at each end, flat between), zero-padded to
// `padded` samples (a power of two, at least 4x the window), one-sided amplitude
// A(f) = 2 |sum_n w_n s_n exp(-2 pi i f t_n)| / sum_n w_n [Pa]. An entry whose window does not fit
// the record before t_reflect has no spectrum (NaN). The same window, centred on the same lobe,
// at every layer: the ratio of two layers' spectra is that of the pulse itself as long as the pulse
// stays inside the flat part (a pulse that spreads beyond it loses its tails: an apparent loss).
//
// alpha(f) [1/m]: minus the slope of ln A(f, z) against z, least squares over the entries
// [fit_first, fit_last) that have a spectrum, with its standard error; a plane wave
// A0(f) exp(-alpha(f) z) gives alpha back. Q(f) = pi f / (alpha(f) v), v the main lobe's speed.
// alpha < 0 (growth, e.g. a band that the dispersive train feeds) is reported as it is.
//
// f_c(z) [Hz]: the lowest frequency above reference_max_frequency at which A falls below its
// low-frequency level (the largest A at f <= reference_max_frequency) by cutoff_db (20 dB: a
// tenth), linearly interpolated in dB between the bins that straddle it; NaN if it never does.
//
// Band peaks: for each band [lo, hi] of `bands`, the frequency of the largest A inside it,
// parabola-refined [Hz]; NaN where that largest A sits on the band's edge (a flank, not a peak).
#include <array>
#include <cstddef>
#include <functional>
#include <span>
#include <string>
#include <vector>

namespace granwave::analysis {

struct AttenuationSettings {
  double window = 300e-6;                // [s]
  double taper = 0.2;                    // fraction of the window tapered at each end, in (0, 0.5]
  double cutoff_db = 20.0;               // [dB]
  double reference_max_frequency = 5e3;  // [Hz]: the low-frequency level is taken below this
  std::vector<std::array<double, 2>> bands = {{2e3, 20e3}, {25e3, 45e3}};  // [Hz]
};

struct Attenuation {
  std::string why_not;                 // when nothing was computed (a window too short or too long for the record)
  std::size_t entries = 0, frequencies = 0;
  double window = 0.0;                 // [s]
  double speed = 0.0;                  // v for Q [m/s]
  std::vector<double> frequency;       // [nf] [Hz]
  std::vector<double> amplitude;       // [entries][nf] pulse spectra [Pa]; NaN rows: no spectrum
  std::vector<double> alpha, alpha_error, q;  // [nf] [1/m], [1/m], [-]
  std::size_t used = 0;                // entries that entered the alpha fit
  std::vector<double> cutoff_frequency;  // [entries] [Hz]
  std::vector<double> band_peak;       // [entries][bands] [Hz]

  double amplitude_at(std::size_t entry, std::size_t k) const { return amplitude[entry * frequencies + k]; }
  // alpha at f by linear interpolation between bins (NaN outside the range)
  double alpha_at(double f) const;
};

// Throws granwave::Error for inconsistent sizes, a time axis of fewer than 3 samples, or settings
// out of range. A window of fewer than 8 samples, or longer than the record, gives no spectra
// (entries = 0, why_not says why).
Attenuation attenuation(std::span<const double> time, const std::function<std::span<const double>(std::size_t)>& signal,
                        std::span<const double> distance, std::span<const double> lobe_time,
                        std::span<const double> t_reflect, std::size_t fit_first, std::size_t fit_last, double speed,
                        const AttenuationSettings& settings = {});

}  // namespace granwave::analysis
