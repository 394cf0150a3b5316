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
#include "granwave/study/output_folder.hpp"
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
  const WaveResult result = run_wave(packing, config, progress);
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
  run->add_option("--packing", packing_file, "start from this relaxed packing file instead of relaxing")->check(CLI::ExistingFile);

  std::string config_case;
  CLI::App* config = app.add_subcommand("config", "print every config key (unit, default, range), or a case file resolved");
  config->add_option("case", config_case, "case file to resolve (optional)");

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
