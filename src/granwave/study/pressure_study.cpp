#include "granwave/study/pressure_study.hpp"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <fmt/format.h>
#include <map>
#include <set>

#include "granwave/analysis/effective_medium.hpp"
#include "granwave/core/error.hpp"
#include "granwave/core/stop.hpp"
#include "granwave/io/analysis_file.hpp"
#include "granwave/io/atomic_file.hpp"
#include "granwave/io/results_file.hpp"
#include "granwave/study/analyse_case.hpp"
#include "granwave/study/child_process.hpp"
#include "granwave/study/figure_scripts.hpp"
#include "granwave/study/output_folder.hpp"
#include "granwave/study/relax_case.hpp"
#include "granwave/study/wave_experiment.hpp"

namespace granwave {

namespace fs = std::filesystem;

namespace {

constexpr const char* kCaseText = R"(name = "pressure"

[packing]
kind = "random"
nx = 6
ny = 6
layers = 30
radius = 0.5e-3
density = 2500.0
distribution = "uniform"
radius_spread = 0.1
target_pressure = 1e5
seed = 1

[contact]
model = "hertz"
youngs_modulus = 7e10
poisson_ratio = 0.22
tangential = "mindlin"
friction = 0.5

[wave]
velocity = 1e-5

[analysis]
reference_layer = 5
fit_first_layer = 5
fit_last_layer = 24
)";

std::string pressure_folder(double pressure) { return fmt::format("p-{:g}kPa", pressure / 1e3); }

fs::path realisation_folder(const fs::path& out, double pressure, int seed) {
  return out / pressure_folder(pressure) / fmt::format("seed-{}", seed);
}

double speed_of(const analysis::SpeedFit& f) { return f.ok ? f.speed : NAN; }
double error_of(const analysis::SpeedFit& f) { return f.ok ? f.speed_error : NAN; }

// One wave run of the realisation in dir/<mode>/: results, resolved case, analysis.
AnalysisResult run_mode(const RelaxedCase& relaxed, const Config& c, const fs::path& dir, const fs::path& packing_file,
                        bool force, Progress& progress) {
  OutputFolder::Settings s;
  s.command = "study-pressure";
  s.force = force;
  OutputFolder run(dir / c.wave.mode, {hdf5_output("results.h5", "granwave-results"), hdf5_output("analysis.h5", "granwave-analysis"),
                                       text_output(kResolvedCaseFile, kResolvedCaseHeader)}, s);
  const WaveResult wave = run_wave(relaxed.packing, c, progress);
  const fs::path results = run.stage("results.h5");
  write_results(results, c, wave, packing_file.string());
  write_text_atomically(run.stage(kResolvedCaseFile), resolved_case_text(c));
  CaseData data = read_case_data(results);
  data.source = (dir / c.wave.mode / "results.h5").string();
  AnalysisResult a = analyse(data, analysis_settings(c.analysis));
  write_analysis(run.stage("analysis.h5"), a);
  run.commit();
  return a;
}

PressureRealisation run_realisation(const Config& base, double target, int seed, const fs::path& dir, bool force,
                                    Progress& progress) {
  const auto start = std::chrono::steady_clock::now();
  const Config p_case = pressure_study_run_case(base, target, seed, "p");
  const Config s_case = pressure_study_run_case(base, target, seed, "s");
  OutputFolder::Settings s;
  s.command = "study-pressure";
  s.force = force;
  OutputFolder folder(dir, {hdf5_output("packing.h5", "granwave-packing")}, s);
  const RelaxedCase relaxed = relax_case(p_case, progress);
  save_packing(folder.stage("packing.h5"), relaxed.packing, relaxed.info);
  const AnalysisResult p = run_mode(relaxed, p_case, dir, dir / "packing.h5", force, progress);
  const AnalysisResult sw = run_mode(relaxed, s_case, dir, dir / "packing.h5", force, progress);
  folder.commit();

  PressureRealisation r;
  r.target = target;
  r.seed = seed;
  r.pressure = relaxed.info.pressure;
  r.volume_fraction = relaxed.info.volume_fraction;
  r.coordination = relaxed.info.coordination_number;
  r.coordination_nonrattlers = relaxed.info.coordination_nonrattlers;
  r.rattler_fraction = relaxed.info.rattler_fraction;
  r.v_p = speed_of(p.lobe_fit);
  r.v_p_error = error_of(p.lobe_fit);
  r.v_s = speed_of(sw.lobe_fit);
  r.v_s_error = error_of(sw.lobe_fit);
  // the network at rest is the same for both runs: its theories from the P run's analysis
  r.v_p_affine = p.theory.p_speed_z;
  r.v_s_affine = p.theory.s_speed_zx;
  r.v_p_relaxed = p.theory.p_speed_z_relaxed;
  r.v_s_relaxed = p.theory.s_speed_zx_relaxed;
  const SizeDistribution sizes = size_distribution(p_case);
  analysis::EffectiveMediumInput in;
  in.pressure = r.pressure;
  in.volume_fraction = r.volume_fraction;
  in.coordination = r.coordination;
  in.radius = sizes.mean_radius();
  in.grain_volume = sizes.mean_volume();
  in.particle_density = p_case.packing.density;
  const analysis::EffectiveMedium medium = analysis::effective_medium(contact_law(p_case), in);
  r.v_p_medium = medium.p_speed;
  r.v_s_medium = medium.s_speed;
  r.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  progress.note(fmt::format("{}: p = {:.4g} Pa, phi {:.4f}, Z {:.3f}: P {:.1f} m/s (affine {:.1f}, relaxed {:.1f}, Walton/Digby {:.1f}), "
                            "S {:.1f} m/s (affine {:.1f}, relaxed {:.1f}, Walton/Digby {:.1f}); {:.0f} s",
                            dir.string(), r.pressure, r.volume_fraction, r.coordination, r.v_p, r.v_p_affine, r.v_p_relaxed,
                            r.v_p_medium, r.v_s, r.v_s_affine, r.v_s_relaxed, r.v_s_medium, r.seconds));
  return r;
}

std::string csv_number(double v) { return std::isfinite(v) ? fmt::format("{:.8g}", v) : "nan"; }

}  // namespace

Config pressure_study_case() { return parse_config(kCaseText, "granwave study pressure's default case"); }

Config pressure_study_run_case(const Config& base, double pressure, int seed, const std::string& mode) {
  if (!base.packing.random()) {
    throw Error(fmt::format("study pressure: the case '{}' has packing.kind = \"{}\"; the study compresses random packings: "
                            "set packing.kind = \"random\"", base.name, base.packing.kind));
  }
  if (contact_law(base).has_tangential() == false || !(base.contact.friction > 0.0)) {
    throw Error(fmt::format("study pressure: the case '{}' has no tangential spring with friction (contact.tangential = \"{}\", "
                            "contact.friction = {}), so no S wave; set contact.tangential = \"mindlin\" and contact.friction > 0",
                            base.name, base.contact.tangential, base.contact.friction));
  }
  if (!(pressure > 0.0) || !std::isfinite(pressure)) {
    throw Error(fmt::format("study pressure: --pressures: {} Pa; give positive pressures, e.g. --pressures 1e4,1e5,1e6", pressure));
  }
  Config c = base;
  c.packing.target_pressure = pressure;
  c.packing.target_volume_fraction = 0.0;
  c.packing.seed = seed;
  c.wave.mode = mode;
  c.wave.duration = 0.0;  // automatic: the travel over the packing at the pressure's speed
  c.wave.time_step = safe_time_step(c);
  // a tenth of the time the lattice-estimate P wave takes to cross one slab
  Config p = c;
  p.wave.mode = "p";
  const double crossing = layer_spacing(c) / mode_speed_monodisperse(p);
  const double every = std::max(1.0, std::floor(0.1 * crossing / c.wave.time_step));
  c.wave.sample_interval = every * c.wave.time_step;
  validate(c, Purpose::Analysis);
  return c;
}

PowerLaw power_law(const std::vector<double>& pressures, const std::vector<double>& speeds) {
  std::vector<std::pair<double, double>> points;
  for (std::size_t i = 0; i < std::min(pressures.size(), speeds.size()); ++i)
    if (pressures[i] > 0.0 && speeds[i] > 0.0 && std::isfinite(pressures[i]) && std::isfinite(speeds[i]))
      points.emplace_back(std::log(pressures[i]), std::log(speeds[i]));
  PowerLaw law;
  law.points = static_cast<int>(points.size());
  if (points.size() < 2) return {NAN, NAN, law.points};
  double mx = 0.0, my = 0.0;
  for (const auto& [x, y] : points) mx += x, my += y;
  mx /= points.size();
  my /= points.size();
  double sxx = 0.0, sxy = 0.0;
  for (const auto& [x, y] : points) sxx += (x - mx) * (x - mx), sxy += (x - mx) * (y - my);
  if (!(sxx > 0.0)) return {NAN, NAN, law.points};
  law.exponent = sxy / sxx;
  if (points.size() < 3) {
    law.error = NAN;
    return law;
  }
  double ss = 0.0;
  for (const auto& [x, y] : points) {
    const double residual = y - my - law.exponent * (x - mx);
    ss += residual * residual;
  }
  law.error = std::sqrt(ss / (points.size() - 2) / sxx);
  return law;
}

PressureStudy summarise_pressure_study(std::vector<PressureRealisation> realisations) {
  std::stable_sort(realisations.begin(), realisations.end(),
                   [](const PressureRealisation& a, const PressureRealisation& b) { return a.target < b.target; });
  PressureStudy study;
  study.realisations = realisations;
  for (std::size_t i = 0; i < realisations.size();) {
    std::size_t j = i;
    while (j < realisations.size() && realisations[j].target == realisations[i].target) ++j;
    auto stat = [&](double PressureRealisation::*field) {
      std::vector<double> v;
      for (std::size_t k = i; k < j; ++k) v.push_back(realisations[k].*field);
      return statistic(finite(v));
    };
    PressureRow row;
    row.target = realisations[i].target;
    using R = PressureRealisation;
    using W = PressureRow;
    const std::pair<double R::*, Statistic W::*> fields[] = {
        {&R::pressure, &W::pressure},         {&R::volume_fraction, &W::volume_fraction},
        {&R::coordination, &W::coordination}, {&R::coordination_nonrattlers, &W::coordination_nonrattlers},
        {&R::rattler_fraction, &W::rattler_fraction},
        {&R::v_p, &W::v_p},                   {&R::v_s, &W::v_s},
        {&R::v_p_affine, &W::v_p_affine},     {&R::v_s_affine, &W::v_s_affine},
        {&R::v_p_relaxed, &W::v_p_relaxed},   {&R::v_s_relaxed, &W::v_s_relaxed},
        {&R::v_p_medium, &W::v_p_medium},     {&R::v_s_medium, &W::v_s_medium}};
    for (const auto& [from, to] : fields) row.*to = stat(from);
    study.rows.push_back(row);
    i = j;
  }
  const std::pair<const char*, std::pair<double PressureRealisation::*, Statistic PressureRow::*>> series[] = {
      {"P measured", {&PressureRealisation::v_p, &PressureRow::v_p}},
      {"P affine", {&PressureRealisation::v_p_affine, &PressureRow::v_p_affine}},
      {"P relaxed", {&PressureRealisation::v_p_relaxed, &PressureRow::v_p_relaxed}},
      {"P Walton/Digby", {&PressureRealisation::v_p_medium, &PressureRow::v_p_medium}},
      {"S measured", {&PressureRealisation::v_s, &PressureRow::v_s}},
      {"S affine", {&PressureRealisation::v_s_affine, &PressureRow::v_s_affine}},
      {"S relaxed", {&PressureRealisation::v_s_relaxed, &PressureRow::v_s_relaxed}},
      {"S Walton/Digby", {&PressureRealisation::v_s_medium, &PressureRow::v_s_medium}}};
  for (const auto& [name, fields] : series) {
    SpeedExponent e;
    e.name = name;
    std::vector<double> p, v;
    for (const auto& r : realisations) {
      p.push_back(r.pressure);
      v.push_back(r.*fields.first);
    }
    e.overall = power_law(p, v);
    for (std::size_t k = 0; k + 1 < study.rows.size(); ++k) {
      const PressureRow &a = study.rows[k], &b = study.rows[k + 1];
      e.local.push_back(power_law({a.pressure.mean, b.pressure.mean}, {(a.*fields.second).mean, (b.*fields.second).mean}).exponent);
    }
    study.exponents.push_back(e);
  }
  return study;
}

PressureStudy run_pressure_study(const Config& base, const PressureStudySettings& settings, Progress& progress) {
  if (settings.pressures.empty()) throw Error("study pressure: --pressures: give at least one pressure in Pa, e.g. --pressures 1e4,1e5,1e6");
  if (settings.seeds < 1) throw Error(fmt::format("study pressure: --seeds {}: give at least 1 realisation", settings.seeds));
  std::set<std::string> names;
  for (double p : settings.pressures) {
    pressure_study_run_case(base, p, 1, "p");  // refuses a bad pressure or case before anything is written
    if (!names.insert(pressure_folder(p)).second)
      throw Error(fmt::format("study pressure: --pressures: {:g} Pa is given twice", p));
  }
  if (!settings.force) {
    for (double p : settings.pressures)
      for (int seed = 1; seed <= settings.seeds; ++seed) {
        std::error_code ec;
        const fs::path dir = realisation_folder(settings.out, p, seed);
        if (fs::exists(dir / "packing.h5", ec) || fs::exists(dir / kPartialFolder, ec)) {
          throw Error(fmt::format("--out {}: holds a pressure study already ({}); use --force to replace it, or another --out",
                                  settings.out.string(), dir.string()));
        }
      }
  }
  OutputFolder::Settings s;
  s.command = "study-pressure";
  s.force = settings.force;
  OutputFolder folder(settings.out,
                      {text_output("pressure.md", "# Wave speeds against pressure"), text_output("pressure.csv", "target_pressure,"),
                       text_output("realisations.csv", "target_pressure,seed,"), png_output("figures/pressure_speeds.png"),
                       png_output("figures/pressure_state.png")},
                      s);
  std::vector<PressureRealisation> done;
  for (double p : settings.pressures)
    for (int seed = 1; seed <= settings.seeds; ++seed) {
      throw_if_stop_requested(fmt::format("the pressure study (the {} realisation(s) finished are kept)", done.size()));
      done.push_back(run_realisation(base, p, seed, realisation_folder(settings.out, p, seed), settings.force, progress));
    }
  const PressureStudy study = summarise_pressure_study(done);
  write_text_atomically(folder.stage("pressure.md"), pressure_table_markdown(study));
  write_text_atomically(folder.stage("pressure.csv"), pressure_table_csv(study));
  write_text_atomically(folder.stage("realisations.csv"), pressure_realisations_csv(study));
  if (settings.figures) {
    const fs::path script = settings.figure_script.empty() ? figure_script_path("pressure_figure.py") : settings.figure_script;
    const std::vector<std::string> command = {settings.python, script.string(), "--table", folder.stage("pressure.csv").string(),
                                              "--realisations", folder.stage("realisations.csv").string(),
                                              "--speeds", folder.stage("figures/pressure_speeds.png").string(),
                                              "--state", folder.stage("figures/pressure_state.png").string()};
    const int status = run_figure_script(command, progress);
    if (status != 0) {
      folder.commit();  // the tables and the runs stay
      throw Error(fmt::format("study pressure: the figure script failed (exit {}; command: {}); the tables and runs are written",
                              status, shell_words(command)));
    }
  }
  folder.commit();
  return study;
}

std::string pressure_table_markdown(const PressureStudy& study) {
  std::string out = "# Wave speeds against pressure\n\n";
  out += "Main-lobe speeds along z of random Hertz-Mindlin packings (mean ± standard deviation over the seeds), beside the "
         "affine theory of each packing's contact network, its relaxed (non-affine) moduli and the Walton / Digby effective "
         "medium of its pressure, volume fraction and coordination.\n\n";
  out += "| target p [Pa] | p [Pa] | phi | Z | Z without rattlers | rattlers [%] | v_P [m/s] | v_P affine | v_P relaxed | "
         "v_P Walton/Digby | v_S [m/s] | v_S affine | v_S relaxed | v_S Walton/Digby |\n";
  out += "|---|---|---|---|---|---|---|---|---|---|---|---|---|---|\n";
  for (const auto& r : study.rows) {
    Statistic rattlers = r.rattler_fraction;
    rattlers.mean *= 100.0;
    rattlers.std *= 100.0;
    out += fmt::format("| {:.4g} | {} | {} | {} | {} | {} | {} | {} | {} | {} | {} | {} | {} | {} |\n", r.target,
                       std::isfinite(r.pressure.mean) ? fmt::format("{:.4g}", r.pressure.mean) : "n/a", cell(r.volume_fraction, 4),
                       cell(r.coordination, 3), cell(r.coordination_nonrattlers, 3), cell(rattlers, 2), cell(r.v_p, 1),
                       cell(r.v_p_affine, 1), cell(r.v_p_relaxed, 1), cell(r.v_p_medium, 1), cell(r.v_s, 1), cell(r.v_s_affine, 1),
                       cell(r.v_s_relaxed, 1), cell(r.v_s_medium, 1));
  }
  out += "\n## Exponent n of v ~ p^n (Hertz at a fixed contact network: 1/6 = 0.1667)\n\n| speed | n (all realisations) |";
  for (std::size_t k = 0; k + 1 < study.rows.size(); ++k)
    out += fmt::format(" {:.3g} - {:.3g} Pa |", study.rows[k].target, study.rows[k + 1].target);
  out += "\n|---|---|";
  for (std::size_t k = 0; k + 1 < study.rows.size(); ++k) out += "---|";
  out += "\n";
  for (const auto& e : study.exponents) {
    out += fmt::format("| {} | {} |", e.name,
                       !std::isfinite(e.overall.exponent) ? std::string("n/a")
                       : std::isfinite(e.overall.error)   ? fmt::format("{:.4f} ± {:.4f}", e.overall.exponent, e.overall.error)
                                                          : fmt::format("{:.4f}", e.overall.exponent));
    for (double n : e.local) out += std::isfinite(n) ? fmt::format(" {:.4f} |", n) : std::string(" n/a |");
    out += "\n";
  }
  return out;
}

std::string pressure_table_csv(const PressureStudy& study) {
  std::string out = "target_pressure,realisations";
  const char* columns[] = {"pressure", "volume_fraction", "coordination", "coordination_nonrattlers", "rattler_fraction",
                           "v_p", "v_p_affine", "v_p_relaxed", "v_p_medium", "v_s", "v_s_affine", "v_s_relaxed", "v_s_medium"};
  for (const char* c : columns) out += fmt::format(",{0},{0}_std", c);
  out += "\n";
  for (const auto& r : study.rows) {
    out += fmt::format("{:.8g},{}", r.target, r.pressure.count);
    for (const Statistic* s : {&r.pressure, &r.volume_fraction, &r.coordination, &r.coordination_nonrattlers, &r.rattler_fraction,
                               &r.v_p, &r.v_p_affine, &r.v_p_relaxed, &r.v_p_medium, &r.v_s, &r.v_s_affine, &r.v_s_relaxed,
                               &r.v_s_medium})
      out += fmt::format(",{},{}", csv_number(s->mean), csv_number(s->std));
    out += "\n";
  }
  return out;
}

std::string pressure_realisations_csv(const PressureStudy& study) {
  std::string out =
      "target_pressure,seed,pressure,volume_fraction,coordination,coordination_nonrattlers,rattler_fraction,v_p,v_p_error,v_s,"
      "v_s_error,v_p_affine,v_s_affine,v_p_relaxed,v_s_relaxed,v_p_medium,v_s_medium,seconds\n";
  for (const auto& r : study.realisations) {
    out += fmt::format("{:.8g},{}", r.target, r.seed);
    for (double v : {r.pressure, r.volume_fraction, r.coordination, r.coordination_nonrattlers, r.rattler_fraction, r.v_p, r.v_p_error,
                     r.v_s, r.v_s_error, r.v_p_affine, r.v_s_affine, r.v_p_relaxed, r.v_s_relaxed, r.v_p_medium, r.v_s_medium,
                     r.seconds})
      out += fmt::format(",{}", csv_number(v));
    out += "\n";
  }
  return out;
}

}  // namespace granwave
