#pragma once
// Dispersion relation from the whole packing: 2D Fourier transform in time and z of the layer
// signals, the analytic curve of the monodisperse lattice, and the ridge of the map.
//
// Input: signals[nt][nl] (sample index first, layer second; layer j at z_j = j d), sample interval
// dt [s], layer spacing d [m].
//
// Transform (physics convention for plane waves exp(i(q z - omega t))):
//   Y(f, q) = sum_n sum_j w_n u_j s[n][j] exp(+2 pi i f t_n) exp(-i q z_j),  t_n = n dt, z_j = j d,
// with w the Hann window over the given samples in time (window.hpp) and u = 1 over the layers
// (rectangular; a Hann window in z is an option). Why rectangular in z: before any reflection the
// wave field lies wholly inside the packing (nothing ahead of the front, and the source sits at the
// first layer), so cutting it at the ends truncates nothing, while a tapered window widens the
// q-kernel to +-2 bins; the kick against the frozen wall makes the amplitude grow ~ q at small q,
// and that wider kernel then drags the low-q ridge towards the stronger neighbouring bin (by ~50%
// at the first bin on a 100-layer run). Give the transform the samples before the first
// reflection (study/analyse_case does): with reflections in the record the field is no longer one
// travelling wave per (f, q) and the low-q ridge is biased by several %.
// The time axis is zero-padded to time_padding x nt samples before the transform: that
// interpolates the spectrum (finer bins for the ridge) but adds no resolution, which stays
// ~ 2 / (nt dt) in f (half-width of the Hann main lobe) and ~ 2 pi / (nl d) in q (rectangular;
// twice that with the Hann window).
//
// Axes: f_k = k / (time_padding nt dt), k = 0 .. (time_padding nt)/2 [Hz], the non-negative half;
// q_m = 2 pi m / (nl d) [rad/m], m = -floor(nl/2) .. ceil(nl/2) - 1, ascending, i.e. the whole
// first Brillouin zone [-pi/d, pi/d). Both signs of q are kept: with f >= 0, a wave travelling
// towards +z (away from a source at the bottom) lands at q > 0, its reflection travelling towards
// -z at q < 0.
// Normalisation: amplitude = c_k |Y| / (sum w sum u), c_k = 2 except at f = 0 and the Nyquist
// bin; a plane wave a cos(q0 z - 2 pi f0 t) on the grid shows amplitude a at (f0, q0).
//
// Analytic dispersion of the monodisperse lattice (4 contacts of stiffness k to each neighbouring
// layer, at n_z^2 = 1/2, so an effective layer spring 2k per particle of mass m):
//   f(q) = (1/pi) sqrt(2k/m) |sin(q d / 2)|  [Hz],
// long-wave speed 2 pi f / q -> d sqrt(2k/m) = l sqrt(k/m), highest frequency (1/pi) sqrt(2k/m) at
// the zone edge. The layer stress is a difference of displacements across the layer
// (~ u_{j+1} - u_{j-1}), whose response sin(q d) vanishes at the zone edge: the ridge is only
// visible well inside the zone.
//
// Ridge: for each wavenumber column, the frequency bin of largest amplitude among f > 0 (the
// f = 0 bin is left out), refined by the parabola through the logarithms of the amplitudes of the
// bin and its two neighbours (exact for a Gaussian peak, close for the Hann main lobe); linear
// amplitudes are used if one of them is zero. relative_deviation = (f_ridge - f_analytic) /
// f_analytic where f_analytic > 0.
#include <cstddef>
#include <cstdint>
#include <functional>
#include <limits>
#include <span>
#include <vector>

namespace granwave::analysis {

struct DispersionSettings {
  std::size_t time_padding = 4;  // zero-pad time to this x nt samples (>= 1)
  bool time_window = true;       // Hann window over the samples (false: rectangular)
  bool space_window = false;     // Hann window over the layers (default false: rectangular; see above)
};

struct DispersionMap {
  std::size_t frequencies = 0;     // nf = (time_padding nt)/2 + 1
  std::size_t wavenumbers = 0;     // nq = nl
  double sample_interval = 0.0;    // dt [s]
  double layer_spacing = 0.0;      // d [m]
  std::size_t time_padding = 1;
  std::vector<double> frequency;   // [nf] [Hz]
  std::vector<double> wavenumber;  // [nq] [rad/m], ascending
  std::vector<double> amplitude;   // [nf][nq] [signal unit, Pa for stress]

  double at(std::size_t k, std::size_t m) const { return amplitude[k * wavenumbers + m]; }
};

// Throws granwave::Error if signals.size() != nt * nl, nt < 3, nl < 3, dt or d <= 0, or
// time_padding == 0.
DispersionMap dispersion_map(std::span<const double> signals, std::size_t nt, std::size_t nl, double dt,
                             double layer_spacing, const DispersionSettings& settings = {});

// The monodisperse lattice: stiffness k [N/m], particle mass m [kg], layer spacing d [m].
struct LatticeDispersion {
  double stiffness = 0.0, mass = 0.0, layer_spacing = 0.0;
  double frequency(double q) const;        // (1/pi) sqrt(2k/m) |sin(q d/2)| [Hz]
  double max_frequency() const;            // (1/pi) sqrt(2k/m) [Hz]
  double long_wave_speed() const;          // d sqrt(2k/m) = l sqrt(k/m) [m/s]
};
double lattice_dispersion_frequency(double q, double stiffness, double mass, double layer_spacing);

struct Ridge {
  static constexpr double nan = std::numeric_limits<double>::quiet_NaN();
  std::vector<double> wavenumber;          // [nq] the map's q [rad/m]
  std::vector<double> frequency;           // [nq] refined ridge frequency [Hz]
  std::vector<double> amplitude;           // [nq] amplitude there (refined)
  std::vector<double> analytic;            // [nq] analytic f(q) [Hz] (NaN without an analytic curve)
  std::vector<double> relative_deviation;  // [nq] (f - f_analytic)/f_analytic, NaN where f_analytic = 0
  std::vector<std::uint8_t> valid;         // [nq] 1 where the column has a maximum at f > 0
};

// `analytic` (f in Hz of q in rad/m) may be empty: then analytic and relative_deviation are NaN.
Ridge extract_ridge(const DispersionMap& map, const std::function<double(double)>& analytic = {});

struct RidgeSummary {
  double q_min = 0.0, q_max = 0.0;   // range used [rad/m], inclusive
  std::size_t points = 0;            // valid points with finite deviation in the range
  double mean_abs_deviation = std::numeric_limits<double>::quiet_NaN();  // mean |relative deviation|
  double max_abs_deviation = std::numeric_limits<double>::quiet_NaN();   // max |relative deviation|
  double q_at_max = std::numeric_limits<double>::quiet_NaN();            // where the max is [rad/m]
};

// Over the ridge points with q_min <= q <= q_max (signed q).
RidgeSummary summarize_ridge(const Ridge& ridge, double q_min, double q_max);

}  // namespace granwave::analysis
