#pragma once
// `granwave study pressure`: how the wave speeds of a random packing grow with the confining
// pressure. For each pressure and seed: compress a random packing to the pressure (frictionless,
// engine/compression.hpp), cut it into slabs and relax it with the case's law, then run a P wave
// (wave.mode = "p") and an S wave ("s") from the same packing at rest and analyse both. Beside the
// measured main-lobe speeds: the affine theory of the packing's contact network
// (analysis/stiffness_tensor.hpp), its relaxed (non-affine) moduli (analysis/relaxed_moduli.hpp)
// and the effective-medium theory of Walton and Digby from its pressure, volume fraction and
// coordination (analysis/effective_medium.hpp). Each speed's exponent n of v ~ p^n is fitted over
// every realisation (least squares in log-log), and locally between neighbouring pressures.
//
// Time scales: each pressure gets its own wave.time_step (safe_time_step of the case at that
// pressure: the stiffness grows as p^(1/3)) and a sample interval of a tenth of the time the
// lattice-estimate P wave needs to cross one slab, a whole number of steps. The duration is the
// automatic one (io/config.hpp: wave_duration).
//
// Folder layout under `out`: p-<p in kPa>kPa/seed-<s>/{packing.h5, p/, s/} with results.h5,
// analysis.h5 and resolved.toml in p/ and s/; then pressure.md, pressure.csv (a row a pressure),
// realisations.csv (a row a realisation) and figures/pressure_speeds.png, pressure_state.png
// (python/pressure_figure.py). Each realisation is committed whole (study/output_folder.hpp). The
// study runs in one process (OpenMP threads): the compression has no MPI decomposition.
#include <filesystem>
#include <string>
#include <vector>

#include "granwave/core/progress.hpp"
#include "granwave/io/config.hpp"
#include "granwave/study/statistic.hpp"

namespace granwave {

// 10 kPa .. 10 MPa, five pressures evenly spaced in log p [Pa].
inline const std::vector<double> kStudyPressures = {1e4, 5.62341325190349e4, 3.16227766016838e5, 1.77827941003892e6, 1e7};

struct PressureStudySettings {
  std::filesystem::path out = "out/pressure";
  std::vector<double> pressures = kStudyPressures;  // target pressures [Pa]
  int seeds = 3;                   // realisations of each pressure (seeds 1 .. seeds)
  bool force = false;              // replace an earlier study in `out` (granwave's own files only)
  bool figures = true;
  std::string python = "/usr/bin/python3";
  std::filesystem::path figure_script;  // default: study/figure_scripts.hpp's pressure_figure.py
};

// The study's default case: glass beads (E = 70 GPa, nu = 0.22, 2500 kg/m^3), radii uniform in
// 0.5 mm (1 -/+ 0.1), Hertz normal and Mindlin tangential contacts with friction 0.5 (the
// compression itself is frictionless), 6 x 6 mean diameters across and 30 slabs high; the first
// slab kicked at 1e-5 m/s; speeds fitted over slabs 5 .. 24 from the source.
Config pressure_study_case();

// The case of one run: `base` at the target pressure and seed, in wave.mode `mode` ("p" or "s"),
// with the pressure's time step and sample interval. Throws Error (naming the key and the fix)
// for a base case that is not a random packing or has no tangential spring (no S wave).
Config pressure_study_run_case(const Config& base, double pressure, int seed, const std::string& mode);

struct PressureRealisation {
  double target = 0.0;           // target pressure [Pa]
  int seed = 0;
  double pressure = 0.0;         // of the mobile slabs at rest (probe/packing_state.hpp) [Pa]
  double volume_fraction = 0.0, coordination = 0.0, coordination_nonrattlers = 0.0, rattler_fraction = 0.0;
  double v_p = 0.0, v_p_error = 0.0, v_s = 0.0, v_s_error = 0.0;  // main lobe, and its fit's standard error [m/s]; NaN: no fit
  double v_p_affine = 0.0, v_s_affine = 0.0;     // of the network's affine tensor
  double v_p_relaxed = 0.0, v_s_relaxed = 0.0;   // of its relaxed moduli (NaN where not computed)
  double v_p_medium = 0.0, v_s_medium = 0.0;     // Walton / Digby
  double seconds = 0.0;                          // wall time (compression, relaxation, both waves, analyses)
};

struct PressureRow {
  double target = 0.0;
  Statistic pressure, volume_fraction, coordination, coordination_nonrattlers, rattler_fraction;
  Statistic v_p, v_s, v_p_affine, v_s_affine, v_p_relaxed, v_s_relaxed, v_p_medium, v_s_medium;
};

// v = A p^n by least squares on (ln p, ln v); error: the standard error of n (NaN below 3 points).
struct PowerLaw {
  double exponent = 0.0, error = 0.0;
  int points = 0;
};
PowerLaw power_law(const std::vector<double>& pressures, const std::vector<double>& speeds);

// A speed series of the study and its exponents: overall, and d ln v / d ln p between each pair
// of neighbouring pressures (from the means).
struct SpeedExponent {
  std::string name;   // e.g. "P measured"
  PowerLaw overall;
  std::vector<double> local;  // [pressures - 1]
};

struct PressureStudy {
  std::vector<PressureRealisation> realisations;  // pressure by pressure, seed by seed
  std::vector<PressureRow> rows;
  std::vector<SpeedExponent> exponents;           // P and S: measured, affine, relaxed, Walton / Digby
};

// The rows and exponents of these realisations (any order of pressures in settings).
PressureStudy summarise_pressure_study(std::vector<PressureRealisation> realisations);

// Throws Error for a bad pressure list or seed count, a bad base case, or a folder that holds a
// study already (without force); Interrupted on a stop request (the realisations done are kept).
PressureStudy run_pressure_study(const Config& base, const PressureStudySettings& settings, Progress& progress);

std::string pressure_table_markdown(const PressureStudy& study);
std::string pressure_table_csv(const PressureStudy& study);
std::string pressure_realisations_csv(const PressureStudy& study);

}  // namespace granwave
