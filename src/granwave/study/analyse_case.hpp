#pragma once
// The analysis of one wave run: from results.h5 (docs/hdf5-layout.md) to arrival picks, travel
// speeds, the continuum theory of the contact network, spectra and the dispersion map. Written to
// analysis.h5 by io/analysis_file.hpp.
//
// Signal: s[n][l] = sigma_zz[n][l] - sigma_zz,rest[l] [Pa], compression positive, with the rest
// stress of each layer (equilibrium/layer_stress, zz). The per-layer rest stress is used instead of
// the mean sigma_zz0: in a relaxed polydisperse packing the layers' rest stresses differ from the
// mean by amounts comparable to the wave's amplitude. (At t = 0 the positions are those at rest, so
// s[0][l] = 0.) An S wave (results@mode = "s", the source moved along x) is analysed the same way
// on sigma_xz, compression-positive too (a source moving along +x sends a positive lobe), with the
// theory's S speed sqrt(C_xzxz / rho) in place of v_P,z for the tracking, and v_bound and the
// gate's v_max from the S waves: max(l sqrt(k/m) / sqrt 2, v_S,zx) (on the monodisperse lattice
// C_xzxz = C_zzzz / 2, with or without tangential springs).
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
#include <filesystem>

#include "granwave/io/analysis_result.hpp"
#include "granwave/io/config.hpp"

namespace granwave {

// The analysis settings of a case's [analysis] section (the others at their defaults).
AnalysisSettings analysis_settings(const AnalysisConfig& config);
// The analysis settings of a recorded case with `key=value` assignments on top (`granwave analyse
// --set`, granwave.analyse(**settings)): bare keys and `analysis.` keys only, since the analysis
// cannot change the run it reads. Throws Error naming the assignment (origin) and the fix.
AnalysisSettings analysis_settings(const Config& recorded, const std::vector<std::string>& assignments,
                                   const std::string& origin);

// Reads a results file (format granwave-results). Throws Error for a missing, foreign, truncated or
// inconsistent file, or a non-uniform time axis.
CaseData read_case_data(const std::filesystem::path& results_h5);

// Throws Error on inconsistent data or settings.
AnalysisResult analyse(const CaseData& data, const AnalysisSettings& settings = {});

AnalysisResult analyse_results(const std::filesystem::path& results_h5, const AnalysisSettings& settings = {});

}  // namespace granwave
