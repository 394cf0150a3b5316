#include "granwave/study/paper.hpp"

#include <chrono>
#include <cmath>
#include <cstdlib>
#include <fmt/format.h>

#include "granwave/core/error.hpp"
#include "granwave/io/analysis_file.hpp"
#include "granwave/io/atomic_file.hpp"
#include "granwave/io/results_file.hpp"
#include "granwave/study/analyse_case.hpp"
#include "granwave/study/output_folder.hpp"
#include "granwave/study/reference_study.hpp"
#include "granwave/study/relax_case.hpp"
#include "granwave/study/wave_experiment.hpp"

#ifndef GRANWAVE_SOURCE_DIR
#define GRANWAVE_SOURCE_DIR "."
#endif

namespace granwave {

namespace fs = std::filesystem;

namespace {

Statistic statistic(const std::vector<double>& values) {
  Statistic s;
  s.count = static_cast<int>(values.size());
  if (values.empty()) return s;
  for (double v : values) s.mean += v;
  s.mean /= s.count;
  if (s.count > 1) {
    double sum2 = 0.0;
    for (double v : values) sum2 += (v - s.mean) * (v - s.mean);
    s.std = std::sqrt(sum2 / (s.count - 1));
  }
  return s;
}

std::string cell(const Statistic& s, int digits) {
  if (s.count == 0 || !std::isfinite(s.mean)) return "n/a";
  if (s.count == 1) return fmt::format("{:.{}f}", s.mean, digits);
  return fmt::format("{:.{}f} ± {:.{}f}", s.mean, digits, s.std, digits);
}

struct Realisation {
  double coordination, v_theory, v_first_peak, v_threshold, v_front;
  bool lobe_jump;
  double seconds;
};
constexpr std::size_t kRealisationValues = 7;  // as doubles, for the gather

Realisation run_realisation(const Config& config, const fs::path& dir, bool force, Progress& progress) {
  prepare_output_folder(dir, {"results.h5", "analysis.h5", "packing.h5"}, force);
  const RelaxedCase relaxed = relax_case(config, progress);
  save_packing(dir / "packing.h5", relaxed.packing, relaxed.info);
  const WaveResult wave = run_wave(relaxed.packing, config, progress);  // copy: relaxed stays whole
  write_results(dir / "results.h5", config, wave, (dir / "packing.h5").string());
  write_text_atomically(dir / "case.toml", to_toml(config));
  const AnalysisResult a = analyse_results(dir / "results.h5");
  write_analysis(dir / "analysis.h5", a);
  Realisation r;
  r.coordination = wave.coordination_number;
  r.v_theory = a.theory.p_speed_z;
  r.v_first_peak = a.peak_fit.ok ? a.peak_fit.speed : NAN;
  r.v_threshold = a.threshold_fit.ok ? a.threshold_fit.speed : NAN;
  r.v_front = a.precursor_fit.ok ? a.precursor_fit.speed : NAN;
  r.lobe_jump = a.peak_fit.step_detected;
  r.seconds = 0.0;
  progress.note(fmt::format("{}: v_theory {:.2f} m/s, first peak {:.2f} m/s{}, 10 % pick {:.2f} m/s, front {:.2f} m/s",
                            dir.string(), r.v_theory, r.v_first_peak, r.lobe_jump ? " (picks jump lobes)" : "",
                            r.v_threshold, r.v_front));
  return r;
}

std::vector<double> finite(std::vector<double> v) {
  std::erase_if(v, [](double x) { return !std::isfinite(x); });
  return v;
}

// The table (Markdown, CSV) and the figures.
void write_outputs(const PaperSettings& settings, const std::vector<PaperRow>& rows,
                   const std::vector<fs::path>& figure_cases, Progress& progress);

}  // namespace

std::vector<PaperRow> run_paper(const PaperSettings& settings, Progress& progress, const Communicator* comm_in) {
  const Communicator single_process;
  const Communicator& comm = comm_in ? *comm_in : single_process;
  if (settings.seeds < 1) throw Error(fmt::format("--seeds {}: give at least 1 realisation", settings.seeds));
  on_root(comm, [&] { prepare_output_folder(settings.out, {"table.md", "table.csv"}, settings.force); });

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
  std::vector<double> mine;  // (task, values...) of this rank's realisations
  std::string failure;
  try {
  for (std::size_t t = static_cast<std::size_t>(comm.rank()); t < tasks.size(); t += static_cast<std::size_t>(comm.size())) {
    Config config = references[tasks[t].case_index];
    config.packing.seed = tasks[t].seed;
    const fs::path dir = settings.out / config.name / fmt::format("seed-{}", tasks[t].seed);
    const auto start = std::chrono::steady_clock::now();
    Realisation r = run_realisation(config, dir, settings.force, progress);
    r.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
    mine.insert(mine.end(), {static_cast<double>(t), r.coordination, r.v_theory, r.v_first_peak, r.v_threshold,
                             r.v_front, r.lobe_jump ? 1.0 : 0.0, r.seconds});
  }
  } catch (const Error& e) {
    if (!comm.distributed()) throw;
    failure = e.what();
    fmt::print(stderr, "granwave: error on rank {}: {}\n", comm.rank(), failure);
  }
  // A realisation that failed on one rank stops every rank (no rank waits for it forever).
  const int failed_rank = comm.max(failure.empty() ? -1 : comm.rank());
  if (failed_rank >= 0) {
    if (!failure.empty() && comm.rank() == failed_rank) throw Error(failure);
    throw Error(fmt::format("paper: a realisation failed on rank {} (its message is printed above)", failed_rank));
  }
  const std::vector<double> all = comm.all_gather(mine);
  std::vector<Realisation> done(tasks.size());
  std::vector<bool> seen(tasks.size(), false);
  for (std::size_t k = 0; k + kRealisationValues + 1 <= all.size(); k += kRealisationValues + 1) {
    const auto t = static_cast<std::size_t>(all[k]);
    done[t] = {all[k + 1], all[k + 2], all[k + 3], all[k + 4], all[k + 5], all[k + 6] != 0.0, all[k + 7]};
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
    std::vector<double> z, vt, vp, vth, vf, dp, dth;
    for (std::size_t t = 0; t < tasks.size(); ++t) {
      if (tasks[t].case_index != c) continue;
      const Realisation& r = done[t];
      z.push_back(r.coordination);
      vt.push_back(r.v_theory);
      vp.push_back(r.v_first_peak);
      vth.push_back(r.v_threshold);
      vf.push_back(r.v_front);
      dp.push_back(100.0 * (r.v_first_peak - r.v_theory) / r.v_theory);
      dth.push_back(100.0 * (r.v_threshold - r.v_theory) / r.v_theory);
      row.lobe_jumps += r.lobe_jump ? 1 : 0;
      row.seconds += r.seconds;
    }
    row.coordination = statistic(z);
    row.v_theory = statistic(vt);
    row.v_first_peak = statistic(finite(vp));
    row.v_threshold = statistic(finite(vth));
    row.v_front = statistic(finite(vf));
    row.discrepancy_first_peak = statistic(finite(dp));
    row.discrepancy_threshold = statistic(finite(dth));
    rows.push_back(row);
  }
  on_root(comm, [&] { write_outputs(settings, rows, figure_cases, progress); });
  return rows;
}

namespace {

void write_outputs(const PaperSettings& settings, const std::vector<PaperRow>& rows,
                   const std::vector<fs::path>& figure_cases, Progress& progress) {
  write_text_atomically(settings.out / "table.md", paper_table_markdown(rows));
  write_text_atomically(settings.out / "table.csv", paper_table_csv(rows));

  if (settings.figures) {
    const fs::path script = settings.figures_script.empty() ? fs::path(GRANWAVE_SOURCE_DIR) / "python" / "figures.py"
                                                            : settings.figures_script;
    if (!fs::exists(script)) {
      throw Error(fmt::format("figures: {} not found; give --figures-script, or --no-figures", script.string()));
    }
    std::string command = fmt::format("\"{}\" \"{}\" --require-analysis --out \"{}\" --cases", settings.python,
                                      script.string(), (settings.out / "figures").string());
    for (const auto& c : figure_cases) command += fmt::format(" \"{}\"", c.string());
    progress.note("figures: " + command);
    if (std::system(command.c_str()) != 0) {
      throw Error(fmt::format("figures: the figure script failed (command: {}); the table and results are written. "
                              "Is python3 with numpy, h5py and matplotlib installed (scripts/install-deps.sh)?",
                              command));
    }
    // The packing itself: contact forces of the middle layers, monodisperse beside the most polydisperse.
    const fs::path packing_script = script.parent_path() / "packing_figure.py";
    if (!fs::exists(packing_script)) {
      progress.note(fmt::format("figures: no {}; packing.png skipped", packing_script.string()));
    } else if (figure_cases.size() >= 2) {
      const std::string packing_command = fmt::format(
          "\"{}\" \"{}\" --packings \"{}\" \"{}\" --out \"{}\"", settings.python, packing_script.string(),
          (figure_cases.front() / "packing.h5").string(), (figure_cases.back() / "packing.h5").string(),
          (settings.out / "figures" / "packing.png").string());
      progress.note("figures: " + packing_command);
      if (std::system(packing_command.c_str()) != 0) {
        throw Error(fmt::format("figures: the packing figure failed (command: {}); the table, results and other "
                                "figures are written",
                                packing_command));
      }
    }
  }
}

}  // namespace

std::string paper_table_markdown(const std::vector<PaperRow>& rows) {
  std::string out =
      "| da/delta | realisations | coordination number | v_theory [m/s] | v_sim first peak [m/s] | v_sim 10 % [m/s] | "
      "discrepancy first peak [%] | discrepancy 10 % [%] | v_front [m/s] | first-peak lobe jumps |\n"
      "|---|---|---|---|---|---|---|---|---|---|\n";
  for (const auto& r : rows) {
    out += fmt::format("| {:.1f} | {} | {} | {} | {} | {} | {} | {} | {} | {} of {} |\n", r.polydispersity,
                       r.coordination.count, cell(r.coordination, 3), cell(r.v_theory, 2), cell(r.v_first_peak, 2),
                       cell(r.v_threshold, 2), cell(r.discrepancy_first_peak, 2), cell(r.discrepancy_threshold, 2),
                       cell(r.v_front, 2), r.lobe_jumps, r.coordination.count);
  }
  return out;
}

std::string paper_table_csv(const std::vector<PaperRow>& rows) {
  std::string out =
      "case,da_over_delta,realisations,coordination_mean,coordination_std,v_theory_mean,v_theory_std,"
      "v_first_peak_mean,v_first_peak_std,v_threshold_mean,v_threshold_std,discrepancy_first_peak_mean,"
      "discrepancy_first_peak_std,discrepancy_threshold_mean,discrepancy_threshold_std,v_front_mean,v_front_std,"
      "first_peak_lobe_jumps,seconds\n";
  for (const auto& r : rows) {
    out += fmt::format("{},{},{},{:.6f},{:.6f},{:.6f},{:.6f},{:.6f},{:.6f},{:.6f},{:.6f},{:.6f},{:.6f},{:.6f},{:.6f},{:.6f},{:.6f},{},{:.3f}\n",
                       r.name, r.polydispersity, r.coordination.count, r.coordination.mean, r.coordination.std,
                       r.v_theory.mean, r.v_theory.std, r.v_first_peak.mean, r.v_first_peak.std, r.v_threshold.mean,
                       r.v_threshold.std, r.discrepancy_first_peak.mean, r.discrepancy_first_peak.std,
                       r.discrepancy_threshold.mean, r.discrepancy_threshold.std, r.v_front.mean, r.v_front.std,
                       r.lobe_jumps, r.seconds);
  }
  return out;
}

}  // namespace granwave
