#pragma once
// `granwave paper`: the reference study as one command. For each reference packing (and, with
// seeds > 1, each realisation of the polydisperse ones): relax, excite, record, analyse; then
// the table (table.md, table.csv) and the figures (python/figures.py).
//
// Folder layout under `out`: <case>/seed-<s>/{packing.h5, results.h5, analysis.h5, resolved.toml},
// table.md, table.csv, figures/*.png. The monodisperse packing has no randomness and is run once.
// Each realisation is committed whole (study/output_folder.hpp): an interrupted study keeps the
// realisations it finished, and `resume` keeps those whose results and analysis verify (checksums,
// the same case, an analysis of exactly those results) and runs the rest; the table is then the
// one an uninterrupted study gives (the kept realisations are analysed again, which is
// deterministic), but for the `seconds` column, which times this invocation.
#include <cmath>
#include <filesystem>
#include <string>
#include <vector>

#include "granwave/parallel/communicator.hpp"

#include "granwave/core/progress.hpp"
#include "granwave/study/statistic.hpp"

namespace granwave {

struct PaperSettings {
  std::filesystem::path out = "out/paper";
  int seeds = 10;                // realisations of each polydisperse packing (seeds 1 .. seeds)
  bool force = false;            // replace an earlier study in `out` (granwave's own files only)
  bool resume = false;           // continue an interrupted study: keep its complete, verified realisations
  bool figures = true;
  std::string python = "/usr/bin/python3";
  std::filesystem::path figures_script;  // default: study/figure_scripts.hpp (installed, else the source tree's)
};

// One case of the table. v_theory: the affine theory; v_relaxed: the relaxed (non-affine) one
// (analysis/relaxed_moduli.hpp). The speeds (study/analyse_case.hpp, analysis/lobe_tracker.hpp):
// main lobe = the tracked main lobe's arrivals, front = the onset of the first lobe, threshold =
// 10 % of the tracked lobe on its rising flank, all fitted over layers fit_first_layer ..
// fit_last_layer from the source; first peak = the per-layer first-peak rule over its own
// range, a diagnostic of lobe jumps.
struct PaperRow {
  std::string name;
  double polydispersity = 0.0;   // da / delta
  Statistic coordination, v_theory, v_relaxed, v_main_lobe, v_front, v_threshold, v_first_peak;
  Statistic discrepancy_main_lobe, discrepancy_threshold;  // (v_sim - v_theory) / v_theory [%]
  Statistic not_reached;         // layers the wave did not reach before the reflection cut-off
  Statistic alpha_10khz;         // attenuation of the main pulse at 10 kHz [1/m] (analysis/attenuation.hpp)
  Statistic cutoff_layer150;     // its cut-off frequency (-20 dB) at layer 150 from the source [kHz]
  int fit_first_layer = 0, fit_last_layer = 0;
  int lobe_jumps = 0;            // realisations whose first-peak picks jump lobes
  double seconds = 0.0;          // wall time of the case (all realisations)
};

// With `comm` of several MPI ranks, the realisations are shared out round-robin (each rank runs
// whole realisations, with its OpenMP threads) and gathered in order: the same table on the
// root as in one process (every rank returns it); the root writes the table and figures.
std::vector<PaperRow> run_paper(const PaperSettings& settings, Progress& progress, const Communicator* comm = nullptr);

// The table as Markdown and CSV.
std::string paper_table_markdown(const std::vector<PaperRow>& rows);
std::string paper_table_csv(const std::vector<PaperRow>& rows);

}  // namespace granwave
