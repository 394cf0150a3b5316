#include "granwave/study/sweep.hpp"

#include <cmath>
#include <fmt/format.h>

#include "granwave/core/error.hpp"
#include "granwave/core/stop.hpp"
#include "granwave/io/analysis_file.hpp"
#include "granwave/io/atomic_file.hpp"
#include "granwave/io/results_file.hpp"
#include "granwave/study/analyse_case.hpp"
#include "granwave/study/child_process.hpp"
#include "granwave/study/output_folder.hpp"
#include "granwave/study/figure_scripts.hpp"
#include "granwave/study/relax_case.hpp"
#include "granwave/study/wave_experiment.hpp"


namespace granwave {

namespace fs = std::filesystem;

namespace {

std::string folder_name(double v) { return fmt::format("v0-{:g}", v); }

double speed_of(const analysis::SpeedFit& f) { return f.ok ? f.speed : NAN; }

SweepRow row_of(double v0, const AnalysisResult& a) {
  SweepRow r;
  r.velocity = v0;
  r.v_theory = a.theory.mode_speed;  // (the reference study's P waves: p_speed_z; an S case's: s_speed_zx)
  r.v_relaxed = a.theory.mode_speed_relaxed;
  r.v_main_lobe = speed_of(a.lobe_fit);
  r.v_main_lobe_error = a.lobe_fit.ok ? a.lobe_fit.speed_error : NAN;
  r.v_front = speed_of(a.front_fit);
  r.v_threshold = speed_of(a.lobe_threshold_fit);
  for (const auto& p : a.picks) r.peak_stress = std::max(r.peak_stress, std::isfinite(p.max_abs) ? p.max_abs : 0.0);
  r.contact_ends = a.contacts.rest_total;
  r.opened_max = a.contacts.opened_max_total;
  r.reclosed = a.contacts.reclosed_total;
  return r;
}

}  // namespace

std::vector<SweepRow> run_sweep(const Config& config, const SweepSettings& settings, Progress& progress) {
  if (settings.velocities.empty()) throw Error("sweep: --velocity: give at least one kick velocity, e.g. --velocity 1e-5,1e-4,1e-3");
  for (std::size_t i = 0; i < settings.velocities.size(); ++i) {
    const double v = settings.velocities[i];
    if (!std::isfinite(v) || v == 0.0) {
      throw Error(fmt::format("sweep: --velocity: value {} is {}; give non-zero kick velocities in m/s", i + 1, v));
    }
    for (std::size_t j = 0; j < i; ++j)
      if (settings.velocities[j] == v) throw Error(fmt::format("sweep: --velocity: {} m/s is given twice", v));
  }
  std::vector<Config> cases;
  for (double v : settings.velocities) {
    Config c = config;
    c.wave.velocity = v;
    validate(c, Purpose::Analysis);
    cases.push_back(c);
  }
  OutputFolder::Settings fs_settings;
  fs_settings.command = "sweep";
  fs_settings.force = settings.force;
  std::vector<OutputFile> outputs = {hdf5_output("packing.h5", "granwave-packing"), text_output("sweep.csv", "velocity,"),
                                     text_output("sweep.md", "| v0 [m/s] |"), png_output("sweep.png")};
  if (!settings.force) {
    for (double v : settings.velocities) {
      std::error_code ec;
      if (fs::exists(settings.out / folder_name(v) / "results.h5", ec)) {
        throw Error(fmt::format("--out {}: holds a sweep already ({}); use --force to replace it, or another --out",
                                settings.out.string(), (settings.out / folder_name(v)).string()));
      }
    }
  }
  OutputFolder folder(settings.out, outputs, fs_settings);
  const RelaxedCase relaxed = relax_case(config, progress);  // one packing for every v0
  save_packing(folder.stage("packing.h5"), relaxed.packing, relaxed.info);

  std::vector<SweepRow> rows;
  for (const Config& c : cases) {
    throw_if_stop_requested("the sweep (the velocities finished are kept)");
    const fs::path dir = settings.out / folder_name(c.wave.velocity);
    OutputFolder::Settings s;
    s.command = "sweep";
    s.force = settings.force;
    OutputFolder run(dir, {hdf5_output("results.h5", "granwave-results"), hdf5_output("analysis.h5", "granwave-analysis"),
                           text_output(kResolvedCaseFile, kResolvedCaseHeader)}, s);
    const WaveResult wave = run_wave(relaxed.packing, c, progress);
    const fs::path results = run.stage("results.h5");
    write_results(results, c, wave, (settings.out / "packing.h5").string());
    write_text_atomically(run.stage(kResolvedCaseFile), resolved_case_text(c));
    CaseData data = read_case_data(results);
    data.source = (dir / "results.h5").string();
    const AnalysisResult a = analyse(data, analysis_settings(c.analysis));
    write_analysis(run.stage("analysis.h5"), a);
    run.commit();
    rows.push_back(row_of(c.wave.velocity, a));
    progress.note(fmt::format("{}: v0 {:g} m/s: main lobe {:.2f} m/s, front {:.2f} m/s; {:g} of {:g} contact ends opened", dir.string(),
                              c.wave.velocity, rows.back().v_main_lobe, rows.back().v_front, rows.back().opened_max,
                              rows.back().contact_ends));
  }
  write_text_atomically(folder.stage("sweep.csv"), sweep_table_csv(rows));
  write_text_atomically(folder.stage("sweep.md"), sweep_table_markdown(rows));
  if (settings.figures) {
    const fs::path script = settings.figure_script.empty() ? figure_script_path("sweep_figure.py")
                                                           : settings.figure_script;
    const std::vector<std::string> command = {settings.python, script.string(), "--table", folder.stage("sweep.csv").string(),
                                              "--out", folder.stage("sweep.png").string()};
    const int status = run_figure_script(command, progress);
    if (status != 0) {
      folder.commit();  // the table and the runs stay
      throw Error(fmt::format("sweep: the figure script failed (exit {}; command: {}); the table and runs are written",
                              status, shell_words(command)));
    }
  }
  folder.commit();
  return rows;
}

std::string sweep_table_csv(const std::vector<SweepRow>& rows) {
  std::string out =
      "velocity,v_theory,v_relaxed,v_main_lobe,v_main_lobe_error,v_front,v_threshold,peak_stress_pa,contact_ends,"
      "opened_max,reclosed\n";
  for (const auto& r : rows) {
    out += fmt::format("{:g},{:.6f},{:.6f},{:.6f},{:.6f},{:.6f},{:.6f},{:.6g},{:g},{:g},{:g}\n", r.velocity, r.v_theory,
                       r.v_relaxed, r.v_main_lobe, r.v_main_lobe_error, r.v_front, r.v_threshold, r.peak_stress,
                       r.contact_ends, r.opened_max, r.reclosed);
  }
  return out;
}

std::string sweep_table_markdown(const std::vector<SweepRow>& rows) {
  std::string out =
      "| v0 [m/s] | v_theory [m/s] | v_relaxed [m/s] | main lobe [m/s] | front [m/s] | 10 % of the lobe [m/s] | "
      "peak stress [Pa] | contact ends opened (of) | closed again |\n|---|---|---|---|---|---|---|---|---|\n";
  for (const auto& r : rows) {
    out += fmt::format("| {:g} | {:.2f} | {:.2f} | {:.2f} ± {:.2f} | {:.2f} | {:.2f} | {:.4g} | {:g} ({:g}) | {:g} |\n", r.velocity,
                       r.v_theory, r.v_relaxed, r.v_main_lobe, r.v_main_lobe_error, r.v_front, r.v_threshold, r.peak_stress,
                       r.opened_max, r.contact_ends, r.reclosed);
  }
  return out;
}

}  // namespace granwave
