#include "granwave/study/paper.hpp"

#include <sys/wait.h>
#include <unistd.h>

#include <cctype>
#include <cerrno>
#include <chrono>
#include <csignal>
#include <cstring>
#include <optional>
#include <cmath>
#include <cstdlib>
#include <fmt/format.h>

#include "granwave/core/error.hpp"
#include "granwave/core/stop.hpp"
#include "granwave/io/hdf5_util.hpp"
#include "granwave/io/analysis_file.hpp"
#include "granwave/io/atomic_file.hpp"
#include "granwave/io/results_file.hpp"
#include "granwave/study/analyse_case.hpp"
#include "granwave/study/child_process.hpp"
#include "granwave/study/output_folder.hpp"
#include "granwave/study/reference_study.hpp"
#include "granwave/study/figure_scripts.hpp"
#include "granwave/study/relax_case.hpp"
#include "granwave/study/wave_experiment.hpp"


namespace granwave {

namespace fs = std::filesystem;

namespace {

struct Realisation {
  double coordination, v_theory, v_relaxed, v_main_lobe, v_front, v_threshold, v_first_peak;
  double not_reached, alpha_10khz, cutoff_layer150_khz;
  bool lobe_jump;
  double seconds;
};
constexpr std::size_t kRealisationValues = 12;  // as doubles, for the gather

Realisation realisation_of(double coordination, const AnalysisResult& a) {
  Realisation r;
  r.coordination = coordination;
  r.v_theory = a.theory.mode_speed;  // (the reference study's P waves: p_speed_z; an S case's: s_speed_zx)
  r.v_relaxed = a.theory.mode_speed_relaxed;
  r.v_main_lobe = a.lobe_fit.ok ? a.lobe_fit.speed : NAN;
  r.v_front = a.front_fit.ok ? a.front_fit.speed : NAN;
  r.v_threshold = a.lobe_threshold_fit.ok ? a.lobe_threshold_fit.speed : NAN;
  r.v_first_peak = a.peak_fit.ok ? a.peak_fit.speed : NAN;
  r.not_reached = static_cast<double>(a.tracked.not_reached);
  r.alpha_10khz = a.alpha_10khz;
  r.cutoff_layer150_khz = 1e-3 * a.cutoff_layer150;
  r.lobe_jump = a.peak_fit.step_detected;
  r.seconds = 0.0;
  return r;
}

void report(const fs::path& dir, const Realisation& r, const char* how, Progress& progress) {
  progress.note(fmt::format("{}{}: v_theory {:.2f} m/s, relaxed {:.2f} m/s, main lobe {:.2f} m/s, front {:.2f} m/s, 10 % of the lobe {:.2f} m/s, "
                            "first peak {:.2f} m/s{}", dir.string(), how, r.v_theory, r.v_relaxed, r.v_main_lobe, r.v_front, r.v_threshold,
                            r.v_first_peak, r.lobe_jump ? " (its picks jump lobes)" : ""));
}

// A realisation of an interrupted study that can be kept: its results verify and are of this
// case, and its analysis verifies and is the analysis of exactly these results. "" if kept,
// else why not.
std::string why_not_kept(const Config& config, const fs::path& dir, double* coordination) {
  const fs::path results = dir / "results.h5", analysis = dir / "analysis.h5";
  std::error_code ec;
  if (!fs::exists(results, ec) || !fs::exists(analysis, ec)) return "not complete";
  try {
    const H5::H5File r = h5::open_checked(results.string(), "granwave-results");
    if (h5::read_string_attribute(r, "config", results.string()) != to_toml(config)) return "results of another case";
    if (!h5::has_attribute(r, "checksum")) return "results without a checksum";
    const std::string checksum = h5::read_string_attribute(r, "checksum", results.string());
    *coordination = h5::read_double_attribute(r, "coordination_number", results.string());
    const H5::H5File a = h5::open_checked(analysis.string(), "granwave-analysis");
    if (!h5::has_attribute(a, "results_checksum") ||
        h5::read_string_attribute(a, "results_checksum", analysis.string()) != checksum) {
      return "its analysis is not of these results";
    }
  } catch (const Error& e) {
    return e.what();
  }
  return "";
}

Realisation run_realisation(const Config& config, const fs::path& dir, const PaperSettings& settings, Progress& progress) {
  if (settings.resume) {
    double coordination = 0.0;
    const std::string why = why_not_kept(config, dir, &coordination);
    if (why.empty()) {
      // analysed again (deterministic): the table gets the numbers an uninterrupted study gives
      const Realisation r = realisation_of(coordination, analyse_results(dir / "results.h5", analysis_settings(config.analysis)));
      report(dir, r, " (kept)", progress);
      return r;
    }
    if (why != "not complete") progress.note(fmt::format("{}: run again ({})", dir.string(), why));
  }
  OutputFolder::Settings s;
  s.command = "paper";
  s.force = settings.force || settings.resume;
  OutputFolder folder(dir,
                      {hdf5_output("packing.h5", "granwave-packing"), hdf5_output("results.h5", "granwave-results"),
                       hdf5_output("analysis.h5", "granwave-analysis"), text_output(kResolvedCaseFile, kResolvedCaseHeader)},
                      s);
  const RelaxedCase relaxed = relax_case(config, progress);
  save_packing(folder.stage("packing.h5"), relaxed.packing, relaxed.info);
  const WaveResult wave = run_wave(relaxed.packing, config, progress);  // copy: relaxed stays whole
  const fs::path results = folder.stage("results.h5");
  write_results(results, config, wave, (dir / "packing.h5").string());
  write_text_atomically(folder.stage(kResolvedCaseFile), resolved_case_text(config));
  CaseData data = read_case_data(results);
  data.source = (dir / "results.h5").string();  // where it will be
  const AnalysisResult a = analyse(data, analysis_settings(config.analysis));
  write_analysis(folder.stage("analysis.h5"), a);
  folder.commit();
  const Realisation r = realisation_of(wave.coordination_number, a);
  report(dir, r, "", progress);
  return r;
}

// The table (Markdown, CSV) and the figures, staged in `folder` and committed together.
void write_outputs(const PaperSettings& settings, const std::vector<PaperRow>& rows,
                   const std::vector<fs::path>& figure_cases, OutputFolder& folder, Progress& progress);

// The figures python/figures.py and packing_figure.py draw for these cases (file names as
// figures.py makes them from the case names).
std::vector<OutputFile> study_outputs(const std::vector<Config>& cases) {
  std::vector<OutputFile> outputs = {text_output("table.md", "| da/delta |"), text_output("table.csv", "case,da_over_delta,")};
  for (const char* name : {"signals.png", "arrivals.png", "packing.png", "headline.png", "overlay.png", "attenuation.png"})
    outputs.push_back(png_output(fmt::format("figures/{}", name)));
  for (const auto& c : cases) {
    std::string tag = c.name;
    for (char& ch : tag)
      if (!std::isalnum(static_cast<unsigned char>(ch)) && ch != '_' && ch != '.' && ch != '-') ch = '_';
    outputs.push_back(png_output(fmt::format("figures/freq_space_{}.png", tag)));
    outputs.push_back(png_output(fmt::format("figures/dispersion_{}.png", tag)));
  }
  return outputs;
}

}  // namespace

std::vector<PaperRow> run_paper(const PaperSettings& settings, Progress& progress, const Communicator* comm_in) {
  const Communicator single_process;
  const Communicator& comm = comm_in ? *comm_in : single_process;
  if (settings.seeds < 1) throw Error(fmt::format("--seeds {}: give at least 1 realisation", settings.seeds));

  // Every realisation of every case, in table order; task t runs on rank t % ranks.
  struct Task {
    std::size_t case_index;
    int seed;
  };
  const std::vector<Config> references = reference_cases();
  std::vector<Task> tasks;
  std::vector<fs::path> figure_cases;
  for (std::size_t c = 0; c < references.size(); ++c) {
    const int realisations = references[c].packing.polydispersity > 0.0 ? settings.seeds : 1;
    for (int s = 1; s <= realisations; ++s) tasks.push_back({c, s});
    figure_cases.push_back(settings.out / references[c].name / "seed-1");
  }
  auto folder_of = [&](const Task& task) {
    return settings.out / references[task.case_index].name / fmt::format("seed-{}", task.seed);
  };
  // The study's own folder: locked for the whole study, its table and figures committed together.
  std::optional<OutputFolder> folder;
  on_root(comm, [&] {
    if (!settings.force && !settings.resume) {
      for (const auto& task : tasks) {
        std::error_code ec;
        const fs::path dir = folder_of(task);
        if (fs::exists(dir / "results.h5", ec) || fs::exists(dir / kPartialFolder, ec)) {
          throw Error(fmt::format("--out {}: holds a study already ({}); continue an interrupted one with `granwave paper "
                                  "--out {} --resume`, or use --force to replace it, or another --out",
                                  settings.out.string(), dir.string(), settings.out.string()));
        }
      }
    }
    OutputFolder::Settings s;
    s.command = "paper";
    s.force = settings.force || settings.resume;
    folder.emplace(settings.out, study_outputs(references), s);
  });

  std::vector<double> mine;  // (task, values...) of this rank's realisations
  std::string failure;
  bool interrupted = false;
  try {
    for (std::size_t t = static_cast<std::size_t>(comm.rank()); t < tasks.size(); t += static_cast<std::size_t>(comm.size())) {
      Config config = references[tasks[t].case_index];
      config.packing.seed = tasks[t].seed;
      const auto start = std::chrono::steady_clock::now();
      Realisation r = run_realisation(config, folder_of(tasks[t]), settings, progress);
      r.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
      mine.insert(mine.end(), {static_cast<double>(t), r.coordination, r.v_theory, r.v_relaxed, r.v_main_lobe, r.v_front, r.v_threshold,
                               r.v_first_peak, r.not_reached, r.alpha_10khz, r.cutoff_layer150_khz,
                               r.lobe_jump ? 1.0 : 0.0, r.seconds});
    }
  } catch (const Interrupted& e) {
    interrupted = true;
    failure = fmt::format("{}; the study kept the {} realisation(s) it had finished{}: continue it with `granwave paper "
                          "--out {} --resume`", e.what(), mine.size() / (kRealisationValues + 1),
                          comm.distributed() ? " on this rank" : "", settings.out.string());
    if (!comm.distributed()) throw Interrupted(failure);
  } catch (const Error& e) {
    if (!comm.distributed()) throw;
    failure = e.what();
    fmt::print(stderr, "granwave: error on rank {}: {}\n", comm.rank(), failure);
  }
  // A realisation that failed on one rank stops every rank (no rank waits for it forever); a
  // stop request on any rank stops the study as one.
  const int failed_rank = comm.max(failure.empty() ? -1 : comm.rank());
  const bool any_interrupted = comm.max(interrupted ? 1 : 0) > 0;
  if (failed_rank >= 0) {
    if (any_interrupted) {
      throw Interrupted(interrupted ? failure : fmt::format("stopped by a signal on rank {}; continue the study with "
                                                            "`granwave paper --out {} --resume`", failed_rank,
                                                            settings.out.string()));
    }
    if (!failure.empty() && comm.rank() == failed_rank) throw Error(failure);
    throw Error(fmt::format("paper: a realisation failed on rank {} (its message is printed above)", failed_rank));
  }
  const std::vector<double> all = comm.all_gather(mine);
  std::vector<Realisation> done(tasks.size());
  std::vector<bool> seen(tasks.size(), false);
  for (std::size_t k = 0; k + kRealisationValues + 1 <= all.size(); k += kRealisationValues + 1) {
    const auto t = static_cast<std::size_t>(all[k]);
    done[t] = {all[k + 1], all[k + 2], all[k + 3], all[k + 4], all[k + 5], all[k + 6], all[k + 7], all[k + 8],
               all[k + 9], all[k + 10], all[k + 11] != 0.0, all[k + 12]};
    seen[t] = true;
  }
  if (std::find(seen.begin(), seen.end(), false) != seen.end()) {
    throw Error("paper: a realisation is missing from the gathered results (internal error)");
  }

  std::vector<PaperRow> rows;
  for (std::size_t c = 0; c < references.size(); ++c) {
    const Config& reference = references[c];
    PaperRow row;
    row.name = reference.name;
    row.polydispersity = reference.packing.polydispersity;
    row.fit_first_layer = reference.analysis.fit_first_layer;  // the window of the speed fits (layers from the source)
    row.fit_last_layer = reference.analysis.fit_last_layer;
    std::vector<double> z, vt, vr, vm, vf, vth, vp, dm, dth, nr, al, fc;
    for (std::size_t t = 0; t < tasks.size(); ++t) {
      if (tasks[t].case_index != c) continue;
      const Realisation& r = done[t];
      z.push_back(r.coordination);
      vt.push_back(r.v_theory);
      vr.push_back(r.v_relaxed);
      vm.push_back(r.v_main_lobe);
      vf.push_back(r.v_front);
      vth.push_back(r.v_threshold);
      vp.push_back(r.v_first_peak);
      dm.push_back(100.0 * (r.v_main_lobe - r.v_theory) / r.v_theory);
      dth.push_back(100.0 * (r.v_threshold - r.v_theory) / r.v_theory);
      nr.push_back(r.not_reached);
      al.push_back(r.alpha_10khz);
      fc.push_back(r.cutoff_layer150_khz);
      row.lobe_jumps += r.lobe_jump ? 1 : 0;
      row.seconds += r.seconds;
    }
    row.coordination = statistic(z);
    row.v_theory = statistic(vt);
    row.v_relaxed = statistic(finite(vr));
    row.v_main_lobe = statistic(finite(vm));
    row.v_front = statistic(finite(vf));
    row.v_threshold = statistic(finite(vth));
    row.v_first_peak = statistic(finite(vp));
    row.discrepancy_main_lobe = statistic(finite(dm));
    row.discrepancy_threshold = statistic(finite(dth));
    row.not_reached = statistic(nr);
    row.alpha_10khz = statistic(finite(al));
    row.cutoff_layer150 = statistic(finite(fc));
    rows.push_back(row);
  }
  on_root(comm, [&] { write_outputs(settings, rows, figure_cases, *folder, progress); });
  return rows;
}

namespace {

void write_outputs(const PaperSettings& settings, const std::vector<PaperRow>& rows,
                   const std::vector<fs::path>& figure_cases, OutputFolder& folder, Progress& progress) {
  write_text_atomically(folder.stage("table.md"), paper_table_markdown(rows));
  write_text_atomically(folder.stage("table.csv"), paper_table_csv(rows));
  // A figure that fails leaves the table committed alone (the realisations are committed already).
  auto figures_failed = [&](const std::string& why, const fs::path& drop) {
    std::error_code ec;
    fs::remove_all(drop, ec);
    folder.commit();
    throw Error(why);
  };
  if (settings.figures) {
    const fs::path script = settings.figures_script.empty() ? figure_script_path("figures.py")
                                                            : settings.figures_script;
    if (!fs::exists(script)) figures_failed(fmt::format("figures: {} not found; give --figures-script, or --no-figures", script.string()), {});
    const fs::path staged = folder.stage("figures/signals.png").parent_path();
    std::vector<std::string> command = {settings.python, script.string(), "--require-analysis", "--out", staged.string(),
                                        "--table", folder.stage("table.csv").string(), "--cases"};
    for (const auto& c : figure_cases) command.push_back(c.string());
    progress.note("figures: " + shell_words(command));
    std::string output;  // --quiet: the script's lines only if it fails
    const int status = run_child(command, progress.quiet() ? &output : nullptr);
    throw_if_stop_requested("the figures (the finished realisations are kept: `granwave paper --resume` makes the table and figures)");
    if (status != 0) {
      show_captured_output("the figure script", output);
      figures_failed(fmt::format("figures: the figure script failed (exit {}; command: {}); the table and results are written. "
                                 "Is python3 with numpy, h5py and matplotlib installed (scripts/install-deps.sh)?",
                                 status, shell_words(command)), staged);
    }
    // The packing itself: contact forces of the middle layers, monodisperse beside the most polydisperse.
    const fs::path packing_script = script.parent_path() / "packing_figure.py";
    if (!fs::exists(packing_script)) {
      progress.note(fmt::format("figures: no {}; packing.png skipped", packing_script.string()));
    } else if (figure_cases.size() >= 2) {
      const std::vector<std::string> packing_command = {
          settings.python, packing_script.string(), "--packings", (figure_cases.front() / "packing.h5").string(),
          (figure_cases.back() / "packing.h5").string(), "--out", folder.stage("figures/packing.png").string()};
      progress.note("figures: " + shell_words(packing_command));
      std::string packing_output;
      const int packing_status = run_child(packing_command, progress.quiet() ? &packing_output : nullptr);
      throw_if_stop_requested("the packing figure (the finished realisations are kept: `granwave paper --resume` makes the table and figures)");
      if (packing_status != 0) {
        show_captured_output("the packing figure", packing_output);
        figures_failed(fmt::format("figures: the packing figure failed (exit {}; command: {}); the table, results and other "
                                   "figures are written", packing_status, shell_words(packing_command)),
                       folder.partial() / "figures" / "packing.png");
      }
    }
  }
  folder.commit();
}

}  // namespace

std::string paper_table_markdown(const std::vector<PaperRow>& rows) {
  std::string out =
      "| da/delta | realisations | coordination number | v_theory (affine) [m/s] | v_relaxed [m/s] | v_sim main lobe [m/s] | v_sim front [m/s] | "
      "v_sim 10 % of the lobe [m/s] | discrepancy main lobe [%] | discrepancy 10 % [%] | fit layers | "
      "first peak (diagnostic) [m/s] | first-peak lobe jumps |\n"
      "|---|---|---|---|---|---|---|---|---|---|---|---|---|\n";
  for (const auto& r : rows) {
    out += fmt::format("| {:.1f} | {} | {} | {} | {} | {} | {} | {} | {} | {} | {}-{} | {} | {} of {} |\n", r.polydispersity,
                       r.coordination.count, cell(r.coordination, 3), cell(r.v_theory, 2), cell(r.v_relaxed, 2),
                       cell(r.v_main_lobe, 2),
                       cell(r.v_front, 2), cell(r.v_threshold, 2), cell(r.discrepancy_main_lobe, 2),
                       cell(r.discrepancy_threshold, 2), r.fit_first_layer, r.fit_last_layer, cell(r.v_first_peak, 2),
                       r.lobe_jumps, r.coordination.count);
  }
  out += "\nmean ± sample standard deviation over the realisations; the standard errors are in table.csv.\n";
  return out;
}

std::string paper_table_csv(const std::vector<PaperRow>& rows) {
  std::string out =
      "case,da_over_delta,realisations,coordination_mean,coordination_std,v_theory_mean,v_theory_std,"
      "v_relaxed_mean,v_relaxed_std,v_main_lobe_mean,v_main_lobe_std,v_main_lobe_sem,v_front_mean,v_front_std,v_front_sem,v_threshold_mean,"
      "v_threshold_std,v_threshold_sem,fit_first_layer,fit_last_layer,discrepancy_main_lobe_mean,discrepancy_main_lobe_std,"
      "discrepancy_threshold_mean,discrepancy_threshold_std,v_first_peak_mean,v_first_peak_std,first_peak_lobe_jumps,"
      "not_reached_mean,alpha_10khz_per_m,alpha_10khz_per_m_std,f_cutoff_layer150_khz,f_cutoff_layer150_khz_std,seconds\n";
  for (const auto& r : rows) {
    out += fmt::format("{},{},{},{:.6f},{:.6f},{:.6f},{:.6f},{:.6f},{:.6f},{:.6f},{:.6f},{:.6f},{:.6f},{:.6f},{:.6f},{:.6f},{:.6f},{:.6f},"
                       "{},{},{:.6f},{:.6f},{:.6f},{:.6f},{:.6f},{:.6f},{},{:.3f},{:.6f},{:.6f},{:.6f},{:.6f},{:.3f}\n",
                       r.name, r.polydispersity, r.coordination.count, r.coordination.mean, r.coordination.std,
                       r.v_theory.mean, r.v_theory.std, r.v_relaxed.mean, r.v_relaxed.std, r.v_main_lobe.mean, r.v_main_lobe.std, r.v_main_lobe.sem(),
                       r.v_front.mean, r.v_front.std, r.v_front.sem(), r.v_threshold.mean, r.v_threshold.std,
                       r.v_threshold.sem(), r.fit_first_layer, r.fit_last_layer, r.discrepancy_main_lobe.mean,
                       r.discrepancy_main_lobe.std, r.discrepancy_threshold.mean, r.discrepancy_threshold.std,
                       r.v_first_peak.mean, r.v_first_peak.std, r.lobe_jumps, r.not_reached.mean, r.alpha_10khz.mean,
                       r.alpha_10khz.std, r.cutoff_layer150.mean, r.cutoff_layer150.std, r.seconds);
  }
  return out;
}

}  // namespace granwave
