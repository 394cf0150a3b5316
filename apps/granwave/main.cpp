// granwave: the command line. Parses, calls study/, prints.
// Exit status: 0 done; 2 bad input (a bad option, case file, input file or output folder: the
// message on stderr names the key or file and the fix, and nothing already written is touched);
// 3 a run that blew up. Every input is checked before the output folder is created or written.
#include <CLI/CLI.hpp>
#include <fmt/format.h>
#include <unistd.h>

#include <atomic>
#include <csignal>
#include <filesystem>
#include <new>
#include <optional>
#include <system_error>
#include <string>

#include "granwave/core/error.hpp"
#include "granwave/core/progress.hpp"
#include "granwave/core/stop.hpp"
#include "granwave/core/version.hpp"
#include "granwave/io/atomic_file.hpp"
#include "granwave/io/config.hpp"
#include "granwave/io/file_info.hpp"
#include "granwave/io/hdf5_util.hpp"
#include "granwave/io/results_file.hpp"
#include "granwave/io/vtk_writer.hpp"
#include "granwave/packing/packing_file.hpp"
#include "granwave/packing/packing_import.hpp"
#include "granwave/parallel/communicator.hpp"
#include "granwave/io/analysis_file.hpp"
#include "granwave/study/analyse_case.hpp"
#include "granwave/study/export_lammps.hpp"
#include "granwave/study/figure_scripts.hpp"
#include "granwave/study/output_folder.hpp"
#include "granwave/study/paper.hpp"
#include "granwave/study/pressure_study.hpp"
#include "granwave/study/summary.hpp"
#include "granwave/study/sweep.hpp"
#include "granwave/study/relax_case.hpp"
#include "granwave/study/wave_experiment.hpp"

#ifdef GRANWAVE_HAVE_OPENMP
#include <omp.h>
#endif

namespace fs = std::filesystem;
using namespace granwave;

namespace {

// threads 0: all cores, shared among the MPI ranks on this machine.
void set_threads(int threads) {
#ifdef GRANWAVE_HAVE_OPENMP
  if (threads > 0) omp_set_num_threads(threads);
  else if (ranks_on_this_machine() > 1) omp_set_num_threads(std::max(1, omp_get_num_procs() / ranks_on_this_machine()));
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

// --threads N: a whole number >= 0, with a message that says so.
const CLI::Validator kThreadCount(
    [](std::string& value) -> std::string {
      try {
        std::size_t used = 0;
        const long n = std::stol(value, &used);
        if (used == value.size() && n >= 0 && n <= 100000) return "";
      } catch (const std::exception&) {
      }
      return fmt::format("'{}' is not a thread count; give a whole number >= 0 (0: all cores), e.g. --threads 4", value);
    },
    "INT>=0");

void add_common(CLI::App* cmd, Common& c) {
  cmd->add_option("case", c.case_file, "case file (TOML), e.g. configs/monodisperse.toml")->required();
  cmd->add_option("--out,-o", c.out, "output folder")->capture_default_str();
  cmd->add_flag("--force", c.force, "replace results already in the output folder");
  cmd->add_flag("--quiet,-q", c.quiet, "no progress lines: the results and errors only");
  cmd->add_option("--threads", c.threads, "OpenMP threads (default: all cores)")->check(kThreadCount);
}

// Every rank relaxes (the same packing, deterministically); the root stages it in `folder`.
RelaxedCase relax_and_stage(const Config& config, OutputFolder* folder, Progress& progress, const Communicator& comm) {
  RelaxedCase relaxed = relax_case(config, progress);
  on_root(comm, [&] {
    save_packing(folder->stage("packing.h5"), relaxed.packing, relaxed.info);
    progress.note(fmt::format("relaxed packing: coordination number {:.4f}, sigma_zz0 = {:.6g} Pa", relaxed.info.coordination_number,
                              relaxed.stress[8]));
  });
  return relaxed;
}

// Where the studies take a figure script from, for --help (study/figure_scripts.hpp).
std::string default_figure_script(const std::string& name) {
  try {
    return figure_script_path(name).string();
  } catch (const Error& e) {
    return fmt::format("none found: {}", e.what());
  }
}

// An imported packing (run --packing FILE.data|table): relaxed from its positions (FIRE, the
// case's tolerances; one already at equilibrium is not moved) unless `relax` is false, then staged
// as the run's packing.h5 (relaxed = 0 when it was not relaxed).
Packing import_and_stage(Packing packing, const Config& config, const std::string& file, bool relax, OutputFolder* folder,
                         Progress& progress, const Communicator& comm, std::string* summary) {
  RelaxedCase relaxed;
  if (relax) {
    relaxed = relax_packing(std::move(packing), config, progress);
  } else {
    relaxed.packing = std::move(packing);
    relaxed.info.config_toml = to_toml(config);
    relaxed.info.stiffness = lattice_normal_stiffness(config);
    relaxed.info.relaxed = false;
  }
  *summary = fmt::format("packing imported from {} ({}), {}", file, packing_format_name(detect_packing_format(file)),
                         relax ? fmt::format("relaxed in {} FIRE steps (residual {:.3g} x mean contact force)", relaxed.report.steps,
                                             relaxed.report.residual_ratio)
                               : std::string("not relaxed (--no-relax)"));
  on_root(comm, [&] {
    save_packing(folder->stage("packing.h5"), relaxed.packing, relaxed.info);
    progress.note(*summary);
  });
  return std::move(relaxed.packing);
}

OutputFolder::Settings folder_settings(const std::string& command, bool force) {
  OutputFolder::Settings s;
  s.command = command;
  s.force = force;
  return s;
}

int cmd_relax(const Common& c) {
  set_threads(c.threads);
  install_stop_handlers();
  const Config config = load_config(c.case_file);
  OutputFolder folder(c.out, {hdf5_output("packing.h5", "granwave-packing")}, folder_settings("relax", c.force));
  Progress progress(c.quiet);
  const RelaxedCase relaxed = relax_and_stage(config, &folder, progress, Communicator{});
  folder.commit();
  const auto& s = relaxed.stress;
  fmt::print("case {}: {} FIRE steps, residual {:.3g} x mean contact force, coordination number {:.4f} -> {}\n",
             config.name, relaxed.report.steps, relaxed.report.residual_ratio, relaxed.info.coordination_number,
             (folder.folder() / "packing.h5").string());
  fmt::print("equilibrium stress [Pa] (compression positive):\n");
  for (int a = 0; a < 3; ++a) fmt::print("  {:12.6g} {:12.6g} {:12.6g}\n", s[3 * a], s[3 * a + 1], s[3 * a + 2]);
  return 0;
}

// A record too short for `granwave analyse` is fine for a timing run: warn, do not refuse.
void warn_if_too_short_for_analysis(const Config& config) {
  const std::string problem = analysis_duration_problem(config);
  if (!problem.empty()) {
    fmt::print(stderr, "granwave: warning: {}. Fine for a timing run, but `granwave analyse` will refuse this record\n", problem);
  }
}

// --vtk-times, --vtk-every, --vtk-contacts of `granwave run`.
struct VtkRequest {
  std::vector<double> times;
  double every = 0.0;
  double contacts = -1.0;
};

// The highest rank + 1 of the VTK pieces (NAME_r<rank>.vtu) in `dir`: those an interrupted run
// on more ranks left staged for a resumed one. 0 when there are none.
int staged_vtk_ranks(const fs::path& dir) {
  int ranks = 0;
  std::error_code ec;
  if (!fs::is_directory(dir, ec)) return 0;
  for (auto it = fs::directory_iterator(dir, ec); !ec && it != fs::directory_iterator(); it.increment(ec)) {
    const std::string name = it->path().filename().string();
    const std::size_t at = name.rfind("_r");
    if (at == std::string::npos || name.size() < at + 7 || name.substr(name.size() - 4) != ".vtu") continue;
    const std::string digits = name.substr(at + 2, name.size() - 4 - (at + 2));
    if (digits.empty() || digits.size() > 6 || digits.find_first_not_of("0123456789") != std::string::npos) continue;
    ranks = std::max(ranks, std::stoi(digits) + 1);
  }
  return ranks;
}

// What `granwave run` writes into its folder: the packing when it relaxes one, the results, the
// resolved case and the VTK frames asked for (an upper bound of their names). One process writes
// a .vtu per frame; `ranks` > 1 ranks write a .pvtu per frame and a piece of it per rank. A
// resumed run may finish the frames of the interrupted one, written on another number of ranks:
// with `resume`, both kinds, and pieces of up to max(ranks, staged_ranks) ranks.
std::vector<OutputFile> run_outputs(bool relaxes, const VtkOptions& vtk, int ranks, bool resume, int staged_ranks) {
  std::vector<OutputFile> outputs = {hdf5_output("results.h5", "granwave-results")};
  const bool plain = ranks == 1 || resume;
  const int pieces = std::max(ranks > 1 ? ranks : 0, resume ? staged_ranks : 0);
  auto frame = [&](const std::string& base) {
    if (plain) outputs.push_back(vtk_output(fmt::format("vtk/{}.vtu", base)));
    if (pieces > 0) {
      outputs.push_back(vtk_output(fmt::format("vtk/{}.pvtu", base)));
      for (int r = 0; r < pieces; ++r) outputs.push_back(vtk_output(fmt::format("vtk/{}_r{}.vtu", base, r)));
    }
  };
  for (std::size_t k = 0; k < vtk.times.size(); ++k) frame(fmt::format("particles_{:04d}", k));
  if (!vtk.times.empty()) outputs.push_back(vtk_output("vtk/particles.pvd"));
  if (vtk.contacts_time >= 0.0) frame("contacts");
  if (relaxes) outputs.push_back(hdf5_output("packing.h5", "granwave-packing"));
  outputs.push_back(text_output(kResolvedCaseFile, kResolvedCaseHeader));
  return outputs;
}

int cmd_run(const Common& c, const Communicator& comm, std::string packing_file, bool resume, double checkpoint_interval,
            const VtkRequest& vtk, bool no_relax) {
  set_threads(c.threads);
  install_stop_handlers();
  const Config config = load_config(c.case_file);
  warn_if_too_short_for_analysis(config);
  VtkOptions vtk_options;  // checked before the output folder is touched
  vtk_options.times = vtk_frame_times(vtk.times, vtk.every, wave_duration(config));
  vtk_options.contacts_time = vtk.contacts;
  check_vtk_options(vtk_options, wave_duration(config));
  const fs::path out(c.out);
  std::error_code ec;
  if (fs::exists(out / kResolvedCaseFile, ec) && fs::equivalent(out / kResolvedCaseFile, c.case_file, ec)) {
    throw Error(fmt::format("{}: is where `granwave run` writes the resolved case of the run in --out {}; keep your case "
                            "file under another name, or use another --out", c.case_file, c.out));
  }
  // The interrupted run's state lives in the folder's staging area (study/output_folder.hpp).
  const fs::path partial = out / kPartialFolder / "run";
  const fs::path checkpoint = partial / "checkpoint.h5";
  // --packing FILE: a granwave packing.h5 (relaxed, used as it is), or a LAMMPS data file or a
  // table (packing/packing_import.hpp), imported as the case's packing, relaxed (unless
  // --no-relax) and saved as the run's packing.h5 like a packing the run built.
  const bool imports = !packing_file.empty() && detect_packing_format(packing_file) != PackingFormat::Granwave;
  if (no_relax && !imports) {
    throw Error(fmt::format("--no-relax: applies to a packing imported from a LAMMPS data file or a table (--packing FILE); {}",
                            packing_file.empty() ? "a run without --packing relaxes the packing it builds"
                                                 : "a granwave packing file is used as it was relaxed"));
  }
  // A resumed run continues from the packing the interrupted one relaxed or imported (staged with
  // its checkpoint), or from the one it was given.
  const bool makes_packing = packing_file.empty() || imports;
  const bool relaxes = makes_packing && (!resume || fs::exists(partial / "packing.h5", ec));
  Packing packing;
  std::string packing_path;  // the file the packing is read from
  auto load_input_packing = [&](const std::string& file, bool own) {
    PackingInfo info;
    packing = load_packing(file, &info);
    if (!own || info.relaxed) check_packing_matches(info, config, file);
    packing_path = file;
  };
  // inputs first: a bad packing leaves the folder alone
  if (imports && !resume) packing = import_packing(packing_file, config);
  else if (!packing_file.empty() && !imports) {
    try {
      load_input_packing(packing_file, false);
    } catch (const Error& e) {
      const std::string ext = fs::path(packing_file).extension().string();
      std::error_code ec;
      if (ext == ".h5" || ext == ".hdf5" || !fs::is_regular_file(packing_file, ec) || has_hdf5_signature(packing_file)) throw;
      throw Error(fmt::format("{}; granwave also reads LAMMPS data files (atom_style sphere, with an 'N atoms' header line) and "
                              "tables of x y z r [frozen] (a row of numbers a line), and this is neither", e.what()));
    }
  }

  OutputFolder::Settings settings = folder_settings("run", c.force);
  settings.resume = resume;
  settings.checkpoint = "checkpoint.h5";
  settings.resumable = {"packing.h5", "vtk/"};
  settings.stale = {hdf5_output("analysis.h5", "granwave-analysis")};  // of the results replaced
  std::optional<OutputFolder> folder;
  on_root(comm, [&] {
    // a resumed run: the frames written before may be of another number of ranks
    const int staged = resume ? staged_vtk_ranks(partial / "vtk") : 0;
    folder.emplace(out, run_outputs(relaxes, vtk_options, comm.size(), resume, staged), settings);
  });
  if (resume && makes_packing) {
    if (relaxes) {
      load_input_packing((partial / "packing.h5").string(), true);
    } else if (imports) {
      packing = import_packing(packing_file, config);  // an interrupted run that had not staged it (none)
      packing_path = packing_file;
    } else {
      const H5::H5File file = h5::open_checked(checkpoint.string(), "granwave-checkpoint");
      load_input_packing(h5::read_string_attribute(file, "packing_file", checkpoint.string()), false);
    }
  }
  Progress progress(c.quiet || !comm.root());
  std::string import_summary;  // what was imported, printed with the results
  if (relaxes && !resume) {
    if (imports) {
      packing = import_and_stage(std::move(packing), config, packing_file, !no_relax, folder ? &*folder : nullptr, progress, comm,
                                 &import_summary);
    } else {
      packing = relax_and_stage(config, folder ? &*folder : nullptr, progress, comm).packing;
    }
    packing_path = (partial / "packing.h5").string();
  }
  on_root(comm, [&] { folder->stage("checkpoint.h5"); });  // its folder, before the first checkpoint
  WaveOptions options;
  options.contact_network = !c.no_contact_network;
  options.checkpoint = checkpoint;
  options.resume = resume;
  options.packing_file = packing_path;
  options.stop = &stop_flag();
  options.vtk = vtk_options;
  options.vtk.dir = partial / "vtk";  // created only when a frame is asked for
  options.comm = &comm;
  // default: four checkpoints a run
  const double every = checkpoint_interval > 0 ? checkpoint_interval : wave_duration(config) / 4.0;
  options.checkpoint_every = checkpoint_interval < 0 ? 0 : std::max<std::int64_t>(1, std::llround(every / config.wave.time_step));
  const WaveResult result = run_wave(std::move(packing), config, progress, options);
  const fs::path file = out / "results.h5";
  on_root(comm, [&] {
    // the packing as the folder will name it once committed
    write_results(folder->stage("results.h5"), config, result, relaxes ? (out / "packing.h5").string() : packing_path);
    write_text_atomically(folder->stage(kResolvedCaseFile), resolved_case_text(config));
    folder->commit();
  });
  if (!comm.root()) return 0;
  if (comm.distributed()) {
    fmt::print("{} MPI ranks: {:.3g} s stepping, of which {:.3g} s communicating on rank 0\n", comm.size(),
               result.stepping_seconds, result.communication_seconds);
  }
  fmt::print("case {}: {} layers, {} samples every {:.3g} s, sigma_zz0 = {:.6g} Pa, coordination {:.4f}\n", config.name,
             result.recording.layers, result.recording.samples(), result.sample_interval, result.sigma_zz0,
             result.coordination_number);
  fmt::print("wave energy at the end: {:.6g} J (injected {:.6g} J); results -> {}\n",
             result.recording.kinetic.back() + result.recording.elastic.back() - result.elastic_energy0,
             result.injected_energy, file.string());
  if (!import_summary.empty()) fmt::print("{} -> {}\n", import_summary, (out / "packing.h5").string());
  return 0;
}

int cmd_analyse(const std::string& folder_name, bool force, const std::vector<std::string>& set) {
  install_stop_handlers();
  const fs::path results = fs::path(folder_name) / "results.h5";
  std::error_code ec;
  if (fs::is_regular_file(folder_name, ec)) {
    const fs::path parent = fs::path(folder_name).has_parent_path() ? fs::path(folder_name).parent_path() : fs::path(".");
    throw Error(fmt::format("{}: is a file; give the output folder of `granwave run`, e.g. `granwave analyse {}`", folder_name,
                            parent.string()));
  }
  if (!fs::is_directory(folder_name, ec)) {
    throw Error(fmt::format("{}: no such folder; give the output folder of `granwave run CASE --out DIR`", folder_name));
  }
  if (!fs::exists(results)) {
    throw Error(fmt::format("{}: no results.h5 there; run `granwave run CASE --out {}` first", folder_name, folder_name));
  }
  OutputFolder::Settings settings = folder_settings("analyse", force);
  settings.option = "";
  settings.create = false;
  // the analysis settings: the case's [analysis] section, with --set key=value on top (checked
  // before anything is written)
  AnalysisSettings analysis;
  {
    H5::H5File file = h5::open_checked(results.string(), "granwave-results");
    const Config recorded = parse_config(h5::read_string_attribute(file, "config", results.string()),
                                         results.string() + " (config attribute)");
    analysis = analysis_settings(recorded, set, "--set");
  }
  OutputFolder folder(folder_name, {hdf5_output("analysis.h5", "granwave-analysis")}, settings);
  {
    // The record must reach the layers the speed fit uses (io/config.hpp, Purpose::Analysis).
    H5::H5File file = h5::open_checked(results.string(), "granwave-results");
    const std::string origin = results.string() + " (config attribute)";
    const Config recorded = parse_config(h5::read_string_attribute(file, "config", results.string()), origin);
    try {
      validate(recorded, Purpose::Analysis);
    } catch (const Error& e) {
      throw Error(fmt::format("{}: cannot be analysed: {}; run the case again with a long enough wave.duration "
                              "(granwave run CASE --out {} --force), then analyse", results.string(), e.what(), folder_name));
    }
  }
  const AnalysisResult a = analyse_results(results, analysis);
  write_analysis(folder.stage("analysis.h5"), a);
  folder.commit();
  auto speed = [](const analysis::SpeedFit& f) { return f.ok ? fmt::format("{:.2f} +- {:.2f} m/s", f.speed, f.speed_error) : std::string("n/a"); };
  const bool shear = a.data.mode != "p";
  const double relaxed_speed = a.theory.mode_speed_relaxed;
  const std::string relaxed = a.theory.relaxed.computed ? fmt::format("{:.2f} m/s", relaxed_speed)
                                                       : fmt::format("n/a ({})", a.theory.relaxed.why_not);
  fmt::print("case {}: theory: affine {} = {:.2f} m/s, relaxed (non-affine) {}\n"
             "  layers {}-{} from the source: {}main lobe {}, front {}, 10 % of the main lobe {}; {} layers not reached\n"
             "  first peak (diagnostic) {}{}\n",
             a.data.name, shear ? "S speed sqrt(C_xzxz/rho)" : "sqrt(C_zzzz/rho)", a.theory.mode_speed, relaxed, a.settings.lobe_fit.first, a.settings.lobe_fit.last - 1, a.data.mode == "rotation" ? "rotational wave on the spin about y, " : shear ? "S wave on sigma_xz, " : "", speed(a.lobe_fit),
             speed(a.front_fit), speed(a.lobe_threshold_fit), a.tracked.not_reached, speed(a.peak_fit),
             a.peak_fit.step_detected ? " (its picks jump lobes)" : "");
  fmt::print("analysis -> {}\n", (fs::path(folder_name) / "analysis.h5").string());
  return 0;
}

// export-lammps DIR: the packing of a run (or of `granwave relax`) as a LAMMPS data file, and the
// LAMMPS input of the same wave run (study/export_lammps.hpp), into DIR or --out.
int cmd_export_lammps(const std::string& dir, const std::string& out_option, bool force) {
  install_stop_handlers();
  std::error_code ec;
  if (!fs::is_directory(dir, ec)) {
    throw Error(fmt::format("{}: no such folder; give the output folder of `granwave run CASE --out DIR` (or of `granwave relax`)",
                            dir));
  }
  const fs::path folder_path(dir);
  fs::path packing_file = folder_path / "packing.h5";
  if (!fs::exists(packing_file, ec)) {
    const fs::path results = folder_path / "results.h5";
    if (!fs::exists(results, ec)) {
      throw Error(fmt::format("{}: no packing.h5 and no results.h5 there; give the output folder of `granwave run CASE --out DIR` "
                              "or of `granwave relax CASE --out DIR`", dir));
    }
    const H5::H5File file = h5::open_checked(results.string(), "granwave-results");
    packing_file = h5::read_string_attribute(file, "packing_file", results.string());
    if (!fs::exists(packing_file, ec)) {
      throw Error(fmt::format("{}: the run started from {} (results.h5 packing_file), which is not there any more; export that "
                              "packing's folder, or run the case again", dir, packing_file.string()));
    }
  }
  PackingInfo info;
  const Packing packing = load_packing(packing_file, &info);
  const fs::path resolved = folder_path / kResolvedCaseFile;
  const bool has_case = fs::exists(resolved, ec);
  const Config config = has_case ? load_config(resolved) : parse_config(info.config_toml, packing_file.string() + " (config attribute)");
  try {
    if (info.relaxed) check_packing_matches(info, config, packing_file.string());
  } catch (const Error& e) {
    throw Error(fmt::format("export-lammps {}: the packing does not belong to the case in {} ({}); export the folder of one run",
                            dir, resolved.string(), e.what()));
  }
  LammpsExport files = lammps_export(packing, config,
                                     fmt::format("{}, {}", packing_file.string(), info.relaxed ? "relaxed by granwave" : "NOT relaxed (run --no-relax)"));
  OutputFolder::Settings settings = folder_settings("export-lammps", force);
  if (out_option.empty()) {
    settings.option = "";
    settings.create = false;
  }
  OutputFolder folder(out_option.empty() ? folder_path : fs::path(out_option),
                      {text_output(kLammpsDataFile, kLammpsDataHeader), text_output(kLammpsScriptFile, kLammpsScriptHeader)}, settings);
  write_text_atomically(folder.stage(kLammpsDataFile), files.data);
  write_text_atomically(folder.stage(kLammpsScriptFile), files.script);
  folder.commit();
  fmt::print("case {}: {} spheres of {}{} -> {} and {}\n  run it: cd {} && lmp -in {}\n", config.name, packing.particles.size(),
             packing_file.string(), has_case ? "" : " (case: its config attribute, no resolved.toml there)",
             (folder.folder() / kLammpsDataFile).string(), (folder.folder() / kLammpsScriptFile).string(), folder.folder().string(),
             kLammpsScriptFile);
  if (!info.relaxed) fmt::print("  note: this packing was not relaxed (run --no-relax); LAMMPS starts from it as it is\n");
  throw_if_stop_requested("granwave export-lammps");
  return 0;
}

int cmd_sweep(const std::string& case_file, const SweepSettings& settings, bool quiet, int threads) {
  set_threads(threads);
  install_stop_handlers();
  const Config config = load_config(case_file);
  Progress progress(quiet);
  const auto rows = run_sweep(config, settings, progress);
  fmt::print("\n{}", sweep_table_markdown(rows));
  fmt::print("\ntable -> {} and {}{}\n", (settings.out / "sweep.md").string(), (settings.out / "sweep.csv").string(),
             settings.figures ? fmt::format("; figure -> {}", (settings.out / "sweep.png").string()) : "");
  return 0;
}

int cmd_paper(const PaperSettings& settings, bool quiet, int threads, const Communicator& comm) {
  set_threads(threads);
  install_stop_handlers();
  Progress progress(quiet || !comm.root());
  const auto rows = run_paper(settings, progress, &comm);
  if (!comm.root()) return 0;
  fmt::print("\n{}", paper_table_markdown(rows));
  double seconds = 0.0;
  for (const auto& r : rows) seconds += r.seconds;
  fmt::print("\ntable -> {} and {}{}; {:.1f} s of simulation and analysis\n", (settings.out / "table.md").string(),
             (settings.out / "table.csv").string(),
             settings.figures ? fmt::format("; figures -> {}", (settings.out / "figures").string()) : std::string(" (no figures)"),
             seconds);
  return 0;
}

int cmd_study_pressure(const std::string& case_file, const PressureStudySettings& settings, bool quiet, int threads) {
  set_threads(threads);
  install_stop_handlers();
  const Config base = case_file.empty() ? pressure_study_case() : load_config(case_file);
  Progress progress(quiet);
  const PressureStudy study = run_pressure_study(base, settings, progress);
  fmt::print("\n{}", pressure_table_markdown(study));
  double seconds = 0.0;
  for (const auto& r : study.realisations) seconds += r.seconds;
  fmt::print("\ntables -> {}, {} and {}{}; {:.1f} s of simulation and analysis\n", (settings.out / "pressure.md").string(),
             (settings.out / "pressure.csv").string(), (settings.out / "realisations.csv").string(),
             settings.figures ? fmt::format("; figures -> {}", (settings.out / "figures").string()) : std::string(" (no figures)"),
             seconds);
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

int cmd_summary(const std::string& folder) {
  fmt::print("{}", format_case_summary(read_case_summary(folder)));
  throw_if_stop_requested("granwave summary");  // (it writes nothing)
  return 0;
}

}  // namespace

int main(int argc, char** argv) {
  // From the first instruction: a SIGINT or SIGTERM during the start-up (MPI, the command line)
  // is honoured at the first safe point, with exit 130, instead of killing the process.
  install_stop_handlers();
  const MpiSession mpi(argc, argv);  // MPI only when started by mpirun
  const Communicator& world = mpi.world();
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
  // (no CLI::ExistingFile check: load_packing names the file and the fix, and exits 2)
  bool resume = false;
  double checkpoint_interval = 0.0;
  run->add_flag("--resume", resume, "continue an interrupted run from OUT/checkpoint.h5 (same case, same --out)");
  run->add_option("--checkpoint-every", checkpoint_interval,
                  "simulated time between checkpoints [s] (default: a quarter of the run; negative: none)");
  run->add_option("--packing", packing_file,
                  "start from this packing instead of building one: a granwave packing.h5 (relaxed; used as it is), a LAMMPS "
                  "data file (atom_style sphere: 'N atoms' header, 'Atoms # sphere' id type diameter density x y z [ix iy iz]; "
                  "the case's box; no velocities) or a table 'x y z r [frozen]' (# comments). The format is told by content. "
                  "LAMMPS data and tables are read as SI (m, kg/m^3), each sphere put in the case's layer nearest its z "
                  "(k at (k + 1/2) d), checked against the case, relaxed (FIRE; unless --no-relax) and saved as OUT/packing.h5");
  bool no_relax = false;
  run->add_flag("--no-relax", no_relax,
                "with --packing FILE.data or a table: start the wave run from the imported positions as they are (no relaxation)");
  bool accept_unchecked = false;  // files without a checksum (h5::accept_files_without_checksum)
  run->add_flag("--accept-unchecked", accept_unchecked, "read input files that carry no checksum");
  VtkRequest vtk_request;
  run->add_option("--vtk-times", vtk_request.times,
                  "VTK particle frames for ParaView at these simulated times [s] (0: just after the kick), e.g. "
                  "--vtk-times 0,2e-4,4e-4: OUT/vtk/particles_NNNN.vtu (binary: positions, id, radius, velocity, "
                  "stress, layer, frozen) + particles.pvd; under mpirun -np N: particles_NNNN.pvtu, and one piece "
                  "particles_NNNN_rR.vtu per rank of the particles it owns")
      ->delimiter(',');
  run->add_option("--vtk-every", vtk_request.every, "a VTK particle frame every DT of simulated time [s], from t = 0");
  run->add_option("--vtk-contacts", vtk_request.contacts,
                  "the contact network (forces as lines) at this simulated time [s] -> OUT/vtk/contacts.vtu (under "
                  "mpirun: contacts.pvtu + contacts_rR.vtu, each pair in the piece of the rank that owns its lower id)");

  std::string config_case;
  CLI::App* config = app.add_subcommand("config", "print every config key (unit, default, range), or a case file resolved");
  config->add_option("case", config_case, "case file to resolve (optional)");

  std::string analyse_folder;
  bool analyse_force = false;
  std::vector<std::string> analyse_set;
  CLI::App* analyse = app.add_subcommand("analyse", "arrival picks, speeds, theory, spectra, dispersion: DIR/results.h5 -> DIR/analysis.h5");
  analyse->add_option("folder", analyse_folder, "output folder of `granwave run`")->required();
  analyse->add_flag("--force", analyse_force, "replace an existing analysis.h5");
  analyse->add_option("--set", analyse_set,
                      "override an [analysis] key of the case, e.g. --set fit_last_layer=120 (repeatable; `granwave config` lists them)");
  analyse->add_flag("--accept-unchecked", accept_unchecked, "read a results.h5 that carries no checksum");

  SweepSettings sweep_settings;
  std::string sweep_case, sweep_out;
  bool sweep_quiet = false, sweep_no_figures = false;
  int sweep_threads = 0;
  CLI::App* sweep = app.add_subcommand("sweep", "one case at several kick velocities: speeds and opened contacts against v0; table + figure");
  sweep->add_option("case", sweep_case, "case file (TOML)")->required();
  sweep->add_option("--velocity", sweep_settings.velocities, "kick velocities v0 [m/s], comma-separated, e.g. 1e-5,1e-4,1e-3")
      ->required()
      ->delimiter(',');
  sweep->add_option("--out,-o", sweep_out, "output folder")->required();
  sweep->add_flag("--force", sweep_settings.force, "replace an earlier sweep in the output folder (granwave's own files only)");
  sweep->add_flag("--no-figures", sweep_no_figures, "skip the figure (python)");
  sweep->add_option("--python", sweep_settings.python, "python interpreter with numpy and matplotlib")->capture_default_str();
  sweep->add_flag("--quiet,-q", sweep_quiet, "no progress lines and no figure-script output: the results and errors only");
  sweep->add_option("--threads", sweep_threads, "OpenMP threads (default: all cores)")->check(kThreadCount);

  PaperSettings paper_settings;
  bool paper_quiet = false, no_figures = false;
  int paper_threads = 0;
  std::string paper_out = "out/paper";
  CLI::App* paper = app.add_subcommand("paper", "the reference study: four packings relaxed, excited, recorded, analysed; table + figures");
  paper->add_option("--out,-o", paper_out, "output folder")->capture_default_str();
  paper->add_option("--seeds", paper_settings.seeds, "realisations of each polydisperse packing (mean and std in the table)")->check(CLI::PositiveNumber)->capture_default_str();
  paper->add_flag("--force", paper_settings.force, "replace an earlier study in the output folder (granwave's own files only)");
  paper->add_flag("--resume", paper_settings.resume,
                  "continue an interrupted study: keep its complete, verified realisations, run the rest, then the table and figures");
  paper->add_flag("--no-figures", no_figures, "skip the figures (python)");
  paper->add_option("--python", paper_settings.python, "python interpreter with numpy, h5py, matplotlib")->capture_default_str();
  paper->add_option("--figures-script", paper_settings.figures_script,
                    fmt::format("figure script (default: {})", default_figure_script("figures.py")));
  paper->add_flag("--quiet,-q", paper_quiet, "no progress lines and no figure-script output: the results and errors only");
  paper->add_option("--threads", paper_threads, "OpenMP threads (default: all cores)")->check(kThreadCount);

  PressureStudySettings pressure_settings;
  std::string pressure_case, pressure_out = "out/pressure";
  bool pressure_quiet = false, pressure_no_figures = false;
  int pressure_threads = 0;
  CLI::App* study = app.add_subcommand("study", "a study beyond the reference one: `granwave study pressure`");
  CLI::App* pressure = study->add_subcommand(
      "pressure", "random Hertz-Mindlin packings at several pressures: P and S speeds against p, with the affine, relaxed and "
                  "Walton/Digby theories and the exponent of v(p); tables + figures");
  pressure->add_option("--case", pressure_case,
                       "the packing and law to compress: a random packing with a tangential spring and friction (default: glass "
                       "beads, E = 70 GPa, nu = 0.22, radii 0.5 mm -/+ 10 %, 6 x 6 diameters x 30 slabs, Hertz + Mindlin, "
                       "friction 0.5; study/pressure_study.hpp)");
  pressure->add_option("--pressures", pressure_settings.pressures, "target pressures [Pa], comma-separated")
      ->delimiter(',')
      ->default_str("1e4,5.62e4,3.16e5,1.78e6,1e7 (10 kPa .. 10 MPa, even in log p)");
  pressure->add_option("--seeds", pressure_settings.seeds, "realisations of each pressure")->check(CLI::PositiveNumber)->capture_default_str();
  pressure->add_option("--out,-o", pressure_out, "output folder")->capture_default_str();
  pressure->add_flag("--force", pressure_settings.force, "replace an earlier study in the output folder (granwave's own files only)");
  pressure->add_flag("--no-figures", pressure_no_figures, "skip the figures (python)");
  pressure->add_option("--python", pressure_settings.python, "python interpreter with numpy and matplotlib")->capture_default_str();
  pressure->add_option("--figures-script", pressure_settings.figure_script,
                       fmt::format("figure script (default: {})", default_figure_script("pressure_figure.py")));
  pressure->add_flag("--quiet,-q", pressure_quiet, "no progress lines and no figure-script output: the results and errors only");
  pressure->add_option("--threads", pressure_threads, "OpenMP threads (default: all cores)")->check(kThreadCount);

  std::string export_folder, export_out;
  bool export_force = false;
  CLI::App* export_lammps = app.add_subcommand(
      "export-lammps",
      "the packing of a run as a LAMMPS data file (atom_style sphere) and the LAMMPS input of the same wave run: "
      "DIR/packing.h5 + resolved.toml -> packing.data, in.granwave");
  export_lammps->add_option("folder", export_folder, "output folder of `granwave run` (or `granwave relax`)")->required();
  export_lammps->add_option("--out,-o", export_out, "write the two files here instead of into the folder");
  export_lammps->add_flag("--force", export_force, "replace packing.data and in.granwave written earlier by export-lammps");
  export_lammps->add_flag("--accept-unchecked", accept_unchecked, "read a packing.h5 that carries no checksum");

  std::string info_file;
  CLI::App* info = app.add_subcommand("info", "print what a granwave file (results, packing, analysis) holds");
  info->add_option("file", info_file, "an HDF5 file written by granwave")->required();
  info->add_flag("--accept-unchecked", accept_unchecked, "read a file that carries no checksum");

  std::string summary_folder;
  CLI::App* summary = app.add_subcommand("summary", "a case's headline numbers: particles, coordination, speeds measured and theory");
  summary->add_option("folder", summary_folder, "output folder of `granwave run` (analysed by `granwave analyse` for the speeds)")->required();
  summary->add_flag("--accept-unchecked", accept_unchecked, "read files that carry no checksum");

  H5::Exception::dontPrint();  // HDF5 problems become granwave errors, never an error stack
  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    if (!world.root()) return e.get_exit_code() == 0 ? 0 : 2;  // the root prints it
    const int code = app.exit(e);  // prints help, the version, or the problem and "Run with --help"
    return code == 0 ? 0 : 2;      // a bad command line is bad input
  }
  // Errors are printed once, by the root: every rank meets the same ones (the set-up is the same
  // on every rank, and the root's file errors are shared by on_root).
  const bool speak = world.root();
  // Only run and paper are shared among ranks; the other commands run on the root alone.
  if (world.distributed() && !*run && !*paper && !world.root()) return 0;
  h5::accept_files_without_checksum(accept_unchecked);

  try {
    throw_if_stop_requested("the start-up");
    if (*relax) return cmd_relax(relax_opts);
    if (*run) return cmd_run(run_opts, world, packing_file, resume, checkpoint_interval, vtk_request, no_relax);
    if (*export_lammps) return cmd_export_lammps(export_folder, export_out, export_force);
    if (*config) {
      const int code = cmd_config(config_case);
      throw_if_stop_requested("granwave config");  // (it writes nothing: a request just ends it with 130)
      return code;
    }
    if (*analyse) return cmd_analyse(analyse_folder, analyse_force, analyse_set);
    if (*sweep) {
      sweep_settings.out = sweep_out;
      sweep_settings.figures = !sweep_no_figures;
      return cmd_sweep(sweep_case, sweep_settings, sweep_quiet, sweep_threads);
    }
    if (*paper) {
      paper_settings.out = paper_out;
      paper_settings.figures = !no_figures;
      return cmd_paper(paper_settings, paper_quiet, paper_threads, world);
    }
    if (*study && !*pressure) throw Error("study: name the study, e.g. `granwave study pressure` (`granwave study --help` lists them)");
    if (*pressure) {
      pressure_settings.out = pressure_out;
      pressure_settings.figures = !pressure_no_figures;
      return cmd_study_pressure(pressure_case, pressure_settings, pressure_quiet, pressure_threads);
    }
    if (*summary) return cmd_summary(summary_folder);
    if (*info) {
      fmt::print("{}", describe_file(info_file));
      throw_if_stop_requested("granwave info");
      return 0;
    }
  } catch (const Interrupted& e) {
    if (speak) fmt::print(stderr, "granwave: {}\n", e.what());
    return 130;
  } catch (const InstabilityError& e) {
    if (speak) fmt::print(stderr, "granwave: run stopped: {}\n", e.what());
    return 3;
  } catch (const Error& e) {
    if (speak) fmt::print(stderr, "granwave: error: {}\n", e.what());
    return 2;
  } catch (const H5::Exception& e) {  // a reader that missed one: still a clear message
    const std::string inner = h5::hdf5_error_detail();
    fmt::print(stderr, "granwave: error: HDF5: {} ({}); an input file is truncated or corrupted, or the output cannot be written\n",
               e.getDetailMsg(), inner);
    if (world.distributed()) mpi.abort(2);  // may have struck this rank alone: end them all
    return 2;
  } catch (const fs::filesystem_error& e) {  // a file or folder the checks above did not foresee
    fmt::print(stderr, "granwave: error: {}; check the paths given and their permissions\n", e.what());
    if (world.distributed()) mpi.abort(2);
    return 2;
  } catch (const std::bad_alloc&) {
    fmt::print(stderr, "granwave: error: out of memory; use a smaller case (packing.layers, nx, ny) or a shorter wave.duration\n");
    if (world.distributed()) mpi.abort(2);
    return 2;
  }
  return 0;
}
