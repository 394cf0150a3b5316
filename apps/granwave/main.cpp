// granwave: the command line. Parses, calls study/, prints. Errors: message on stderr, exit 1.
#include <CLI/CLI.hpp>
#include <fmt/format.h>
#include <unistd.h>

#include <filesystem>
#include <optional>
#include <string>

#include "granwave/core/error.hpp"
#include "granwave/core/progress.hpp"
#include "granwave/core/version.hpp"
#include "granwave/io/atomic_file.hpp"
#include "granwave/io/config.hpp"
#include "granwave/io/file_info.hpp"
#include "granwave/io/results_file.hpp"
#include "granwave/packing/packing_file.hpp"
#include "granwave/io/analysis_file.hpp"
#include "granwave/study/analyse_case.hpp"
#include "granwave/study/output_folder.hpp"
#include "granwave/study/paper.hpp"
#include "granwave/study/relax_case.hpp"
#include "granwave/study/wave_experiment.hpp"

#ifdef GRANWAVE_HAVE_OPENMP
#include <omp.h>
#endif

namespace fs = std::filesystem;
using namespace granwave;

namespace {

void set_threads(int threads) {
#ifdef GRANWAVE_HAVE_OPENMP
  if (threads > 0) omp_set_num_threads(threads);
#else
  if (threads > 1) fmt::print(stderr, "[granwave] built without OpenMP: --threads {} ignored, running on one thread\n", threads);
#endif
}

struct Common {
  std::string case_file;
  std::string out = "out";
  bool force = false;
  bool quiet = false;
  int threads = 0;
  bool no_contact_network = false;
};

void add_common(CLI::App* cmd, Common& c) {
  cmd->add_option("case", c.case_file, "case file (TOML), e.g. configs/monodisperse.toml")->required();
  cmd->add_option("--out,-o", c.out, "output folder")->capture_default_str();
  cmd->add_flag("--force", c.force, "replace results already in the output folder");
  cmd->add_flag("--quiet,-q", c.quiet, "one line per phase, no progress bar");
  cmd->add_option("--threads", c.threads, "OpenMP threads (default: all cores)")->check(CLI::NonNegativeNumber);
}

RelaxedCase relax_and_save(const Config& config, const fs::path& out, Progress& progress) {
  RelaxedCase relaxed = relax_case(config, progress);
  const fs::path file = out / "packing.h5";
  save_packing(file, relaxed.packing, relaxed.info);
  progress.note(fmt::format("relaxed packing: coordination number {:.4f}, sigma_zz0 = {:.6g} Pa -> {}",
                            relaxed.info.coordination_number, relaxed.stress[8], file.string()));
  return relaxed;
}

int cmd_relax(const Common& c) {
  set_threads(c.threads);
  const Config config = load_config(c.case_file);
  prepare_output_folder(c.out, {"packing.h5"}, c.force);
  Progress progress(c.quiet);
  const RelaxedCase relaxed = relax_and_save(config, c.out, progress);
  const auto& s = relaxed.stress;
  fmt::print("case {}: {} FIRE steps, residual {:.3g} x mean contact force, coordination number {:.4f}\n",
             config.name, relaxed.report.steps, relaxed.report.residual_ratio, relaxed.info.coordination_number);
  fmt::print("equilibrium stress [Pa] (compression positive):\n");
  for (int a = 0; a < 3; ++a) fmt::print("  {:12.6g} {:12.6g} {:12.6g}\n", s[3 * a], s[3 * a + 1], s[3 * a + 2]);
  return 0;
}

int cmd_run(const Common& c, const std::string& packing_file) {
  set_threads(c.threads);
  const Config config = load_config(c.case_file);
  prepare_output_folder(c.out, {"results.h5", "packing.h5"}, c.force);
  Progress progress(c.quiet);
  Packing packing;
  std::string packing_path;
  if (packing_file.empty()) {
    packing = relax_and_save(config, c.out, progress).packing;
    packing_path = (fs::path(c.out) / "packing.h5").string();
  } else {
    PackingInfo info;
    packing = load_packing(packing_file, &info);
    check_packing_matches(info, config, packing_file);
    packing_path = packing_file;
  }
  WaveOptions options;
  options.contact_network = !c.no_contact_network;
  const WaveResult result = run_wave(std::move(packing), config, progress, options);
  const fs::path file = fs::path(c.out) / "results.h5";
  write_results(file, config, result, packing_path);
  write_text_atomically(fs::path(c.out) / "case.toml", to_toml(config));
  fmt::print("case {}: {} layers, {} samples every {:.3g} s, sigma_zz0 = {:.6g} Pa, coordination {:.4f}\n", config.name,
             result.recording.layers, result.recording.samples(), result.sample_interval, result.sigma_zz0,
             result.coordination_number);
  fmt::print("wave energy at the end: {:.6g} J (injected {:.6g} J); results -> {}\n",
             result.recording.kinetic.back() + result.recording.elastic.back() - result.elastic_energy0,
             result.injected_energy, file.string());
  return 0;
}

int cmd_analyse(const std::string& folder, bool force) {
  const fs::path results = fs::path(folder) / "results.h5";
  const fs::path out = fs::path(folder) / "analysis.h5";
  if (!fs::exists(results)) throw Error(fmt::format("{}: no results.h5 there; run `granwave run CASE --out {}` first", folder, folder));
  if (fs::exists(out) && !force) throw Error(fmt::format("{}: already exists; refusing to overwrite it without --force", out.string()));
  const AnalysisResult a = analyse_results(results);
  write_analysis(out, a);
  auto speed = [](const analysis::SpeedFit& f) { return f.ok ? fmt::format("{:.2f} +- {:.2f} m/s", f.speed, f.speed_error) : std::string("n/a"); };
  fmt::print("case {}: v_theory = sqrt(C_zzzz/rho) = {:.2f} m/s; first peak {}{}; 10 % pick {}; front {}\n", a.data.name,
             a.theory.p_speed_z, speed(a.peak_fit), a.peak_fit.step_detected ? " (the picks jump lobes)" : "",
             speed(a.threshold_fit), speed(a.precursor_fit));
  fmt::print("analysis -> {}\n", out.string());
  return 0;
}

int cmd_paper(const PaperSettings& settings, bool quiet, int threads) {
  set_threads(threads);
  Progress progress(quiet);
  const auto rows = run_paper(settings, progress);
  fmt::print("\n{}", paper_table_markdown(rows));
  double seconds = 0.0;
  for (const auto& r : rows) seconds += r.seconds;
  fmt::print("\ntable -> {} and {}; figures -> {}; {:.1f} s of simulation and analysis\n",
             (settings.out / "table.md").string(), (settings.out / "table.csv").string(),
             (settings.out / "figures").string(), seconds);
  return 0;
}

int cmd_config(const std::string& case_file) {
  if (case_file.empty()) {
    fmt::print("{}", config_reference());
  } else {
    fmt::print("{}", to_toml(load_config(case_file)));
  }
  return 0;
}

}  // namespace

int main(int argc, char** argv) {
  CLI::App app{fmt::format("granwave {}: elastic waves in granular packings (DEM)", kVersion), "granwave"};
  app.require_subcommand(1);
  app.set_version_flag("--version", std::string(kVersion));

  Common relax_opts;
  CLI::App* relax = app.add_subcommand("relax", "build the case's packing, relax it to static equilibrium, save packing.h5");
  add_common(relax, relax_opts);

  Common run_opts;
  std::string packing_file;
  CLI::App* run = app.add_subcommand("run", "packing -> relaxation -> excitation -> recording: writes results.h5");
  add_common(run, run_opts);
  run->add_flag("--no-contact-network", run_opts.no_contact_network,
                "leave the relaxed contact network (about 200 bytes a particle) out of results.h5; the analysis then has no theory");
  run->add_option("--packing", packing_file, "start from this relaxed packing file instead of relaxing")->check(CLI::ExistingFile);

  std::string config_case;
  CLI::App* config = app.add_subcommand("config", "print every config key (unit, default, range), or a case file resolved");
  config->add_option("case", config_case, "case file to resolve (optional)");

  std::string analyse_folder;
  bool analyse_force = false;
  CLI::App* analyse = app.add_subcommand("analyse", "arrival picks, speeds, theory, spectra, dispersion: DIR/results.h5 -> DIR/analysis.h5");
  analyse->add_option("folder", analyse_folder, "output folder of `granwave run`")->required();
  analyse->add_flag("--force", analyse_force, "replace an existing analysis.h5");

  PaperSettings paper_settings;
  bool paper_quiet = false, no_figures = false;
  int paper_threads = 0;
  std::string paper_out = "out/paper";
  CLI::App* paper = app.add_subcommand("paper", "the reference study: four packings relaxed, excited, recorded, analysed; table + figures");
  paper->add_option("--out,-o", paper_out, "output folder")->capture_default_str();
  paper->add_option("--seeds", paper_settings.seeds, "realisations of each polydisperse packing (mean and std in the table)")->check(CLI::PositiveNumber)->capture_default_str();
  paper->add_flag("--force", paper_settings.force, "replace an earlier study in the output folder");
  paper->add_flag("--no-figures", no_figures, "skip the figures (python)");
  paper->add_option("--python", paper_settings.python, "python interpreter with numpy, h5py, matplotlib")->capture_default_str();
  paper->add_option("--figures-script", paper_settings.figures_script, "figure script (default: python/figures.py of the source tree)");
  paper->add_flag("--quiet,-q", paper_quiet, "one line per phase, no progress bar");
  paper->add_option("--threads", paper_threads, "OpenMP threads (default: all cores)")->check(CLI::NonNegativeNumber);

  std::string info_file;
  CLI::App* info = app.add_subcommand("info", "print what a granwave file (results, packing, analysis) holds");
  info->add_option("file", info_file, "an HDF5 file written by granwave")->required();

  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    return app.exit(e);
  }

  try {
    if (*relax) return cmd_relax(relax_opts);
    if (*run) return cmd_run(run_opts, packing_file);
    if (*config) return cmd_config(config_case);
    if (*analyse) return cmd_analyse(analyse_folder, analyse_force);
    if (*paper) {
      paper_settings.out = paper_out;
      paper_settings.figures = !no_figures;
      return cmd_paper(paper_settings, paper_quiet, paper_threads);
    }
    if (*info) {
      fmt::print("{}", describe_file(info_file));
      return 0;
    }
  } catch (const InstabilityError& e) {
    fmt::print(stderr, "granwave: run stopped: {}\n", e.what());
    return 3;
  } catch (const Error& e) {
    fmt::print(stderr, "granwave: error: {}\n", e.what());
    return 2;
  }
  return 0;
}
