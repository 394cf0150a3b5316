#pragma once
// `granwave sweep CASE.toml --velocity V1,V2,... --out DIR`: the same case excited with several
// kick velocities v0, to test whether the measured speeds depend on the amplitude (contacts
// that open under the wave would make them). The packing is relaxed once (DIR/packing.h5); each
// v0 runs the wave and its analysis in DIR/v0-<v0>/ (results.h5, analysis.h5); the table
// DIR/sweep.csv and sweep.md give per v0 the speeds of the picks (analysis/lobe_tracker.hpp),
// the theories, and the contacts that opened (net, study/analyse_case.hpp: ContactChanges);
// DIR/sweep.png (python/sweep_figure.py) plots them.
#include <filesystem>
#include <string>
#include <vector>

#include "granwave/core/progress.hpp"
#include "granwave/io/config.hpp"

namespace granwave {

struct SweepSettings {
  std::vector<double> velocities;  // v0 [m/s], each non-zero
  std::filesystem::path out;
  bool force = false;
  bool figures = true;
  std::string python = "/usr/bin/python3";
  std::filesystem::path figure_script;  // default: study/figure_scripts.hpp (installed, else the source tree's)
};

struct SweepRow {
  double velocity = 0.0;               // v0 [m/s]
  double v_theory = 0.0, v_relaxed = 0.0;
  double v_main_lobe = 0.0, v_main_lobe_error = 0.0, v_front = 0.0, v_threshold = 0.0;  // NaN where no fit
  double peak_stress = 0.0;            // largest |sigma_zz - rest| of any layer before the reflections [Pa]
  double contact_ends = 0.0;           // at rest, all recorded layers
  double opened_max = 0.0;             // contact ends lost at some time (sum over layers of the largest loss)
  double reclosed = 0.0;               // of those, closed again by the end of the record
};

// Throws Error for an empty or bad velocity list, or a folder that holds a sweep already (without force).
std::vector<SweepRow> run_sweep(const Config& config, const SweepSettings& settings, Progress& progress);

std::string sweep_table_csv(const std::vector<SweepRow>& rows);
std::string sweep_table_markdown(const std::vector<SweepRow>& rows);

}  // namespace granwave
