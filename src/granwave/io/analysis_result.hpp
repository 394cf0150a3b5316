#pragma once
// What the analysis of a wave run reads and gives (study/analyse_case.hpp fills it; its header
// documents the method) and the analysis file records (io/analysis_file.hpp): plain data,
// defined here so that the writer needs nothing of study/.
#include <array>
#include <cstddef>
#include <limits>
#include <string>
#include <vector>

#include "granwave/analysis/arrival_picks.hpp"
#include "granwave/analysis/attenuation.hpp"
#include "granwave/analysis/dispersion.hpp"
#include "granwave/analysis/lobe_tracker.hpp"
#include "granwave/analysis/relaxed_moduli.hpp"
#include "granwave/analysis/spectra.hpp"
#include "granwave/analysis/speed_fit.hpp"
#include "granwave/analysis/stiffness_tensor.hpp"
#include "granwave/probe/contact_network.hpp"

namespace granwave {

struct AnalysisSettings {
  analysis::PickSettings picks;    // the per-layer picks (first peak: a diagnostic of lobe jumps)
  analysis::SpeedFitSettings fit;  // their fits; entries counted from the source (study/analyse_case.hpp)
  analysis::TrackSettings track;   // the main-lobe tracker, the front and the threshold on the lobe's flank
  analysis::SpeedFitSettings lobe_fit{50, 151, 3.0};  // their fits: layers 50 to 150 from the source
  analysis::AttenuationSettings attenuation;          // over the same window, on the main pulse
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
  std::string mode = "p";          // the wave mode: "p" analyses sigma_zz, "s" sigma_xz (results@mode; absent: "p")
  std::string packing_kind = "fcc";  // results@packing_kind: "fcc" or "random" (absent: "fcc"); a random packing has no lattice branches
  std::vector<double> signal;      // [nt][nl] s = sigma - rest sigma of the layer, the mode's component [Pa]
  std::vector<double> rest_sigma_zz;  // [nl] the rest value of that component (sigma_zz, or sigma_xz) [Pa]
  std::vector<double> layer_contacts;  // [nt][nl] contact ends of each layer (empty: a file of an earlier release)
  double sigma_zz0 = 0.0;          // mean rest sigma_zz [Pa]
  double sample_interval = 0.0;    // dt [s], from the time axis (checked uniform)
  double layer_spacing = 0.0;      // d [m]
  double radius = 0.0, overlap = 0.0, density = 0.0, stiffness = 0.0;  // a0, delta [m], rho_p, k_n
  double tangential_stiffness = 0.0;  // k_t of the lattice contact [N/m]
  double rolling_stiffness = 0.0;     // k_r of the law [N/m] (results@rolling_stiffness; absent: 0)
  double polydispersity = 0.0, velocity = 0.0;
  int excited_layer = 0;
  ContactNetwork network;
};

struct TheoryResult {
  analysis::StiffnessTensor tensor;
  analysis::VoigtMatrix voigt{};
  double p_speed_z = 0.0;        // sqrt(C_zzzz / rho) [m/s]
  double s_speed_zx = 0.0;       // sqrt(C_xzxz / rho): the S wave along z polarised along x [m/s]
  double mode_speed = 0.0;       // the analysed mode's: p_speed_z, or s_speed_zx [m/s]
  std::array<analysis::WaveSpeeds, 3> christoffel{};  // along x, y, z
  double major_asymmetry = 0.0, minor_asymmetry = 0.0;
  double lattice_spacing = 0.0;  // l = 2 a0 - delta [m]
  double particle_mass = 0.0;    // m = rho_p (4/3) pi a0^3 [kg]
  double lattice_speed = 0.0;    // l sqrt(k/m) [m/s]
  double reflection_speed = 0.0; // v_bound [m/s]
  double rotational_gap_frequency = 0.0;  // the spins' gap of the monodisperse lattice at q = 0 [Hz]
  double fastest_speed = 0.0;    // v_max = max(l sqrt(k/m), v_P,z): nothing arrives earlier [m/s]
                                 // (mode s: max(l sqrt(k/m) / sqrt 2, v_S,zx), the lattice's S wave)
  // The relaxed (non-affine) moduli (analysis/relaxed_moduli.hpp) and their speeds; NaN where
  // not computed (relaxed.why_not says why).
  analysis::RelaxedModuli relaxed;
  double p_speed_z_born = std::numeric_limits<double>::quiet_NaN();     // sqrt(C_zzzz / rho), affine with the stress term
  double p_speed_z_relaxed = std::numeric_limits<double>::quiet_NaN();  // sqrt(C_zzzz,relaxed / rho)
  double s_speed_zx_relaxed = std::numeric_limits<double>::quiet_NaN(); // sqrt(C_xzxz,relaxed / rho)
  double mode_speed_relaxed = std::numeric_limits<double>::quiet_NaN(); // the analysed mode's: one of the two above
  double stress_term_share = std::numeric_limits<double>::quiet_NaN();  // stress term / affine C_zzzz with it
  std::array<analysis::WaveSpeeds, 3> christoffel_relaxed{};            // along x, y, z
};

// How the contacts change during the wave, from the results' layer_contacts (the touching
// neighbours of each layer's mobile particles, summed: "contact ends"). Net counts: a contact
// that opens while another closes in the same layer at the same sample cancels.
struct ContactChanges {
  bool available = false;          // the results hold layer_contacts
  std::vector<double> rest;        // [nl] contact ends at t = 0
  std::vector<double> opened_max;  // [nl] the largest loss against rest, over the record
  std::vector<double> open_at_end; // [nl] the loss at the last sample
  std::vector<double> open_total;  // [nt] the loss over all layers, per sample
  double opened_max_total = 0.0;   // sum over layers of opened_max
  double reclosed_total = 0.0;     // sum over layers of opened_max - max(open_at_end, 0): ends that opened and closed again
  double rest_total = 0.0;
};

struct AnalysisResult {
  CaseData data;
  AnalysisSettings settings;
  std::vector<double> distance;            // [nl] |z_l - z_e| [m]
  std::vector<double> t_reflect;           // [nl] [s]
  std::vector<double> earliest;            // [nl] distance / (gate_margin x v_max) [s]: the gate's start
  double noise_level = 0.0;                // pre-arrival noise, max |s| [Pa]
  double noise_floor = 0.0;                // absolute floor given to the picks [Pa]
  std::vector<analysis::ArrivalPick> picks;  // [nl]
  std::vector<std::size_t> fit_layers;     // layer of each fit entry (entry 0 = the source)
  analysis::SpeedFit peak_fit, threshold_fit, precursor_fit;  // entries, not layers: map with fit_layers
  analysis::TrackedPicks tracked;          // per fit entry (map with fit_layers)
  std::vector<double> front_time;          // per fit entry: the onset of the first lobe [s]
  analysis::SpeedFit lobe_fit, front_fit, lobe_threshold_fit;  // over settings.lobe_fit's window
  std::size_t gated_picks = 0;             // per-layer picks outside the gate, turned "not found"
  ContactChanges contacts;
  analysis::Attenuation attenuation;       // per fit entry; alpha over lobe_fit's window
  double alpha_10khz = std::numeric_limits<double>::quiet_NaN();          // alpha(10 kHz) [1/m]
  double cutoff_layer150 = std::numeric_limits<double>::quiet_NaN();      // f_c of entry 150 [Hz]
  TheoryResult theory;
  analysis::LayerSpectra spectra;
  analysis::DispersionMap dispersion;
  std::size_t dispersion_samples = 0;      // samples transformed (from t = time[0])
  double dispersion_end_time = 0.0;        // time of the last of them [s]
  std::vector<double> analytic_frequency;  // [nq] f(q) of the monodisperse lattice [Hz]
  // [nq][6] the six branches of the monodisperse lattice's dynamics with spins (ascending, [Hz])
  // and what each is (analysis::BranchKind: 0 P, 1 S, 2 rotation, 3 torsion)
  std::vector<double> lattice_frequency;
  std::vector<std::int32_t> lattice_kind;
  analysis::Ridge ridge;
  analysis::RidgeSummary ridge_summary;
};

}  // namespace granwave
