#pragma once
// The analysis of one wave run: from results.h5 (docs/hdf5-layout.md) to arrival picks, travel
// speeds, the continuum theory of the contact network, spectra and the dispersion map. Written to
// analysis.h5 by io/analysis_file.hpp.
//
// Signal: s[n][l] = sigma_zz[n][l] - sigma_zz,rest[l] [Pa], compression positive, with the rest
// stress of each layer (equilibrium/layer_stress, zz). The per-layer rest stress is used instead of
// the mean sigma_zz0: in a relaxed polydisperse packing the layers' rest stresses differ from the
// mean by amounts comparable to the wave's amplitude. (At t = 0 the positions are those at rest, so
// s[0][l] = 0.)
//
// Geometry: the source is the excited layer e at z_e. Entries of the speed fits are ordered by
// distance from the source on its far side (towards the farther boundary), entry 0 = the source
// layer; position = |z_l - z_e|. The frozen boundary layers sit at z_bottom = z_0 - d and
// z_top = z_{nl-1} + d.
//
// Reflection cut-off: picks of layer l use only t < t_reflect(l), the earliest time a wave from the
// source could come back to the layer from the boundary beyond it:
//   t_reflect(l) = (2 z_top - z_e - z_l) / v_bound  for z_l >= z_e (bottom analogous),
//   v_bound = reflection_margin x max(l sqrt(k/m), v_P,z of the network),
// l sqrt(k/m) being the largest phase and group velocity of the discrete lattice (its long-wave
// limit; the curve is concave) with l = 2 a0 - delta, m = rho_p (4/3) pi a0^3 at the nominal
// radius a0; the margin (default 1.1) covers the exponentially small foot that runs ahead of the
// front on a lattice, and faster paths in a polydisperse packing. The wave that the source sends
// towards the near boundary comes back behind the direct one (for excited_layer = 0 it is part of
// the source) and is not cut.
//
// Noise floor of the precursor pick: the larger of picks.noise_floor and noise_multiple x the
// pre-arrival noise, the largest |s| of any layer l at least noise_min_layers from the source at
// times t <= distance_l / (2 v_bound), half the earliest possible arrival. (The lattice's foot
// ahead of the front, ~ J_2n(2 omega_0 t) at layer n, is below ~1e-6 of the wave there from
// n = 20 on, but not near the source.) Without this floor, a layer the wave does not reach before
// t_reflect holds only noise (in a relaxed polydisperse packing a slow drift of up to ~1e-3 Pa),
// and the relative floor, noise_fraction x max|s|, would pick a bump of it.
//
// Spectra use the whole record. The dispersion map uses, by default, the samples before the first
// reflection can reach any layer, t < min_l t_reflect(l) (dispersion_before_reflection; false: the
// whole record, in which the reflected wave lands at q < 0 but biases the low-q ridge, see
// analysis/dispersion.hpp). The analytic curve is that of the monodisperse lattice at the nominal
// radius; the ridge summary covers q in [ridge_q_min, ridge_q_max].
#include <array>
#include <filesystem>
#include <string>
#include <vector>

#include "granwave/analysis/arrival_picks.hpp"
#include "granwave/analysis/dispersion.hpp"
#include "granwave/analysis/spectra.hpp"
#include "granwave/analysis/speed_fit.hpp"
#include "granwave/analysis/stiffness_tensor.hpp"
#include "granwave/probe/contact_network.hpp"

namespace granwave {

struct AnalysisSettings {
  analysis::PickSettings picks;
  analysis::SpeedFitSettings fit;  // entries counted from the source (see above)
  double reflection_margin = 1.1;  // v_bound = margin x the fastest theory speed
  double noise_multiple = 5.0;     // precursor floor >= this x the pre-arrival noise (0: off)
  int noise_min_layers = 20;       // layers nearer the source do not enter the noise estimate
  analysis::DispersionSettings dispersion;
  bool dispersion_before_reflection = true;  // map over t < min t_reflect (false: whole record)
  double ridge_q_min = 0.0;  // [rad/m]; <= 0: the first positive wavenumber of the map
  double ridge_q_max = 0.0;  // [rad/m]; <= 0: pi / (2 d), the lower half of the positive range
};

// What the analysis reads from a results file.
struct CaseData {
  std::string name;
  std::string source;              // the results file
  std::string checksum;            // its `checksum` attribute ("" if it has none)
  std::size_t samples = 0;         // nt
  std::size_t layers = 0;          // nl
  std::vector<double> time;        // [nt] [s]
  std::vector<double> layer_z;     // [nl] [m]
  std::vector<double> signal;      // [nt][nl] s = sigma_zz - rest sigma_zz of the layer [Pa]
  std::vector<double> rest_sigma_zz;  // [nl] [Pa]
  double sigma_zz0 = 0.0;          // mean rest sigma_zz [Pa]
  double sample_interval = 0.0;    // dt [s], from the time axis (checked uniform)
  double layer_spacing = 0.0;      // d [m]
  double radius = 0.0, overlap = 0.0, density = 0.0, stiffness = 0.0;  // a0, delta [m], rho_p, k_n
  double tangential_stiffness = 0.0;  // k_t of the lattice contact [N/m]
  double polydispersity = 0.0, velocity = 0.0;
  int excited_layer = 0;
  ContactNetwork network;
};

struct TheoryResult {
  analysis::StiffnessTensor tensor;
  analysis::VoigtMatrix voigt{};
  double p_speed_z = 0.0;        // sqrt(C_zzzz / rho) [m/s]
  std::array<analysis::WaveSpeeds, 3> christoffel{};  // along x, y, z
  double major_asymmetry = 0.0, minor_asymmetry = 0.0;
  double lattice_spacing = 0.0;  // l = 2 a0 - delta [m]
  double particle_mass = 0.0;    // m = rho_p (4/3) pi a0^3 [kg]
  double lattice_speed = 0.0;    // l sqrt(k/m) [m/s]
  double reflection_speed = 0.0; // v_bound [m/s]
};

struct AnalysisResult {
  CaseData data;
  AnalysisSettings settings;
  std::vector<double> distance;            // [nl] |z_l - z_e| [m]
  std::vector<double> t_reflect;           // [nl] [s]
  double noise_level = 0.0;                // pre-arrival noise, max |s| [Pa]
  double noise_floor = 0.0;                // absolute floor given to the picks [Pa]
  std::vector<analysis::ArrivalPick> picks;  // [nl]
  std::vector<std::size_t> fit_layers;     // layer of each fit entry (entry 0 = the source)
  analysis::SpeedFit peak_fit, threshold_fit, precursor_fit;  // entries, not layers: map with fit_layers
  TheoryResult theory;
  analysis::LayerSpectra spectra;
  analysis::DispersionMap dispersion;
  std::size_t dispersion_samples = 0;      // samples transformed (from t = time[0])
  double dispersion_end_time = 0.0;        // time of the last of them [s]
  std::vector<double> analytic_frequency;  // [nq] f(q) of the monodisperse lattice [Hz]
  analysis::Ridge ridge;
  analysis::RidgeSummary ridge_summary;
};

// Reads a results file (format granwave-results). Throws Error for a missing, foreign, truncated or
// inconsistent file, or a non-uniform time axis.
CaseData read_case_data(const std::filesystem::path& results_h5);

// Throws Error on inconsistent data or settings.
AnalysisResult analyse(const CaseData& data, const AnalysisSettings& settings = {});

AnalysisResult analyse_results(const std::filesystem::path& results_h5, const AnalysisSettings& settings = {});

}  // namespace granwave
