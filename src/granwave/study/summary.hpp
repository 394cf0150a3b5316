#pragma once
// `granwave summary DIR`: a case's headline numbers from the files of its output folder
// (packing.h5, results.h5, analysis.h5), read through the checked readers (h5::open_checked:
// format, version, schema, checksum). Reading and formatting are apart, so that the text can be
// tested without files.
#include <cstdint>
#include <filesystem>
#include <optional>
#include <string>
#include <vector>

namespace granwave {

struct SpeedSummary {
  std::string label;      // "main lobe", "first peak (diagnostic)", ...
  bool ok = false;
  double speed = 0.0;     // [m/s]
  double error = 0.0;     // its standard error [m/s]
  std::int64_t used = 0;  // layers in the fit
  bool lobe_jumps = false;
};

struct CaseSummary {
  std::filesystem::path folder;
  std::string name;
  // the case (config attribute of results.h5, or of packing.h5 without results)
  int nx = 0, ny = 0, layers = 0;
  bool random = false;  // packing.kind = "random": nx, ny in mean diameters, layers = slabs
  int copies = 1;       // a random box tiled copies x copies across x and y
  // counted from packing.h5 (or results.h5's contact network); for a lattice without either,
  // from the case; -1: not known (a random packing's count is the compression's)
  std::int64_t mobile_particles = 0, frozen_particles = 0;
  double polydispersity = 0.0;  // da/delta
  std::int64_t seed = 0;
  std::string contact_law;
  // packing.h5 (where the folder has one)
  bool has_packing = false;
  std::int64_t relaxation_steps = 0;
  double residual_ratio = 0.0;
  // results.h5
  bool has_results = false;
  double coordination_number = 0.0, sigma_zz0 = 0.0;
  // packing.h5's static state (absent in packing files of earlier builds: has_state false)
  bool has_state = false;
  double pressure = 0.0, volume_fraction = 0.0, coordination_nonrattlers = 0.0, rattler_fraction = 0.0;
  std::int64_t steps = 0, samples = 0;
  double time_step = 0.0, sample_interval = 0.0, velocity = 0.0;
  // analysis.h5
  bool has_analysis = false;
  std::string analysis_problem;  // why the analysis is not shown (stale, unreadable); "" if fine
  std::int64_t fit_first = 0, fit_last = 0;  // layers from the source of the speed fits
  std::vector<SpeedSummary> speeds;          // main lobe, first peak, front, 10 % of the lobe
  std::int64_t not_reached = 0;
  std::string source;  // the excitation: "kick v0 = ... m/s along z", or a pulse's shape, axis and frequency
  bool shear = false;  // the analysis is of an S wave (analysis.h5@mode = "s"): the speeds below are S speeds
  double v_affine = 0.0, v_born = 0.0, v_relaxed = 0.0;  // NaN where not computed
  std::string relaxed_why_not;
  double alpha_10khz = 0.0;  // [1/m]; NaN where none
  std::string attenuation_why_not;
  std::optional<double> opened_contacts, contact_ends;  // /contact_changes, where there is one
};

// Reads what the folder holds. Throws Error naming the folder and the fix when it holds neither
// results.h5 nor packing.h5, or a file does not read.
CaseSummary read_case_summary(const std::filesystem::path& folder);

// The summary as text, one fact a line; without analysis.h5 it says how to get the speeds.
std::string format_case_summary(const CaseSummary& summary);

}  // namespace granwave
