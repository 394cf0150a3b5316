#include "granwave/study/summary.hpp"

#include <cmath>
#include <fmt/format.h>
#include <limits>
#include <optional>
#include <system_error>

#include "granwave/core/error.hpp"
#include "granwave/io/config.hpp"
#include "granwave/io/hdf5_util.hpp"

namespace granwave {

namespace fs = std::filesystem;

namespace {

constexpr double kNan = std::numeric_limits<double>::quiet_NaN();

void take_case(CaseSummary& s, const std::string& config_toml, const std::string& origin) {
  const Config c = parse_config(config_toml, origin);
  s.name = c.name;
  s.nx = c.packing.nx;
  s.ny = c.packing.ny;
  s.layers = c.packing.layers;
  s.random = c.packing.random();
  s.copies = c.packing.copies;
  if (s.random) {
    s.mobile_particles = s.frozen_particles = -1;  // until a file counts them
  } else {
    s.mobile_particles = static_cast<std::int64_t>(c.packing.nx) * c.packing.ny * c.packing.layers;
    s.frozen_particles = c.packing.boundary_z == "frozen_layers" ? 2 * static_cast<std::int64_t>(c.packing.nx) * c.packing.ny : 0;
  }
  s.polydispersity = c.packing.polydispersity;
  s.seed = c.packing.seed;
  s.contact_law = contact_law(c).describe();
  const char* axis = c.wave.mode == "s" ? "x" : c.wave.mode == "rotation" ? "y (spin)" : "z";
  s.source = c.wave.pulse == "kick"
                 ? fmt::format("kick v0 = {:.4g} m/s along {}", c.wave.velocity, axis)
                 : fmt::format("{} pulse along {}, {:.4g} Hz, peak {:.4g} m/s", c.wave.pulse, axis, c.wave.frequency, c.wave.velocity);
}

double attribute_or_nan(const H5::H5Object& object, const std::string& name, const std::string& file) {
  return h5::has_attribute(object, name) ? h5::read_double_attribute(object, name, file) : kNan;
}

SpeedSummary speed_of(const H5::Group& speed, const std::string& fit, const std::string& label, const std::string& file) {
  SpeedSummary s;
  s.label = label;
  if (!speed.nameExists(fit)) return s;
  const H5::Group g = speed.openGroup(fit);
  s.ok = h5::read_int_attribute(g, "ok", file) != 0;
  s.speed = h5::read_double_attribute(g, "speed", file);
  s.error = h5::read_double_attribute(g, "speed_error", file);
  s.used = h5::read_int_attribute(g, "used", file);
  s.lobe_jumps = h5::read_int_attribute(g, "step_detected", file) != 0;
  return s;
}

void read_analysis(CaseSummary& s, const fs::path& path, const std::string& results_checksum) {
  const std::string file = path.string();
  const H5::H5File a = h5::open_checked(file, "granwave-analysis");
  if (!results_checksum.empty() && h5::has_attribute(a, "results_checksum") &&
      h5::read_string_attribute(a, "results_checksum", file) != results_checksum) {
    s.analysis_problem = fmt::format("{} is the analysis of other results (the run was repeated after it); analyse again: "
                                     "`granwave analyse {} --force`", file, s.folder.string());
    return;
  }
  s.has_analysis = true;
  const H5::Group settings = a.openGroup("settings");
  s.fit_first = h5::read_int_attribute(settings, "lobe_fit_first", file);
  s.fit_last = h5::read_int_attribute(settings, "lobe_fit_last", file) - 1;  // (an end: one past the last)
  const H5::Group speed = a.openGroup("speed");
  s.speeds = {speed_of(speed, "main_lobe", "main lobe", file), speed_of(speed, "peak", "first peak (diagnostic)", file),
              speed_of(speed, "front", "front", file), speed_of(speed, "lobe_threshold", "10 % of the main lobe", file)};
  s.not_reached = h5::read_int_attribute(a.openGroup("picks"), "not_reached", file);
  const H5::Group theory = a.openGroup("theory");
  // an S wave's analysis (mode = "s"): its speeds against the S theory (no Born S speed is kept)
  s.shear = h5::has_attribute(a, "mode") && h5::read_string_attribute(a, "mode", file) != "p";
  const char* speed_key = s.shear ? "s_speed_zx" : "p_speed_z";
  s.v_affine = h5::read_double_attribute(theory, speed_key, file);
  s.v_born = s.v_relaxed = kNan;
  if (theory.nameExists("relaxed")) {
    const H5::Group relaxed = theory.openGroup("relaxed");
    if (!s.shear) s.v_born = attribute_or_nan(relaxed, "p_speed_z_born", file);
    const bool computed = h5::read_int_attribute(relaxed, "computed", file) != 0;
    s.v_relaxed = computed ? h5::read_double_attribute(relaxed, speed_key, file) : kNan;
    if (!computed) s.relaxed_why_not = h5::read_string_attribute(relaxed, "why_not", file);
  } else {
    s.relaxed_why_not = "not in this analysis.h5";
  }
  s.alpha_10khz = kNan;
  if (a.nameExists("attenuation")) {
    const H5::Group att = a.openGroup("attenuation");
    s.alpha_10khz = attribute_or_nan(att, "alpha_10khz", file);
    if (h5::has_attribute(att, "why_not")) s.attenuation_why_not = h5::read_string_attribute(att, "why_not", file);
    if (s.attenuation_why_not.empty() && !std::isfinite(s.alpha_10khz) && h5::has_attribute(att, "used")) {
      s.attenuation_why_not = fmt::format("none at 10 kHz; {} layers entered its fit", h5::read_int_attribute(att, "used", file));
    }
  } else {
    s.attenuation_why_not = "no /attenuation in this analysis.h5";
  }
  if (a.nameExists("contact_changes")) {
    const H5::Group cc = a.openGroup("contact_changes");
    s.opened_contacts = h5::read_double_attribute(cc, "opened_max_total", file);
    s.contact_ends = h5::read_double_attribute(cc, "rest_total", file);
  }
}

struct ParticleCounts {
  std::int64_t mobile = 0, frozen = 0;
};

// The mobile and frozen particles of a file's per-particle `frozen` flags.
ParticleCounts count_particles(const H5::Group& group, const std::string& file) {
  const auto flags = h5::read_bytes(group, "frozen", file);
  ParticleCounts n;
  for (const std::uint8_t f : flags.data) n.frozen += f != 0 ? 1 : 0;
  n.mobile = static_cast<std::int64_t>(flags.data.size()) - n.frozen;
  return n;
}

// "3" for 3.0, "0.5" for 0.5: the polydispersity as the case file writes it.
std::string number(double v) { return fmt::format("{}", v); }

}  // namespace

CaseSummary read_case_summary(const fs::path& folder) {
  CaseSummary s;
  s.folder = folder;
  std::error_code ec;
  if (fs::is_regular_file(folder, ec)) {
    const fs::path parent = folder.has_parent_path() ? folder.parent_path() : fs::path(".");
    throw Error(fmt::format("{}: is a file; give the output folder of `granwave run`, e.g. `granwave summary {}`", folder.string(),
                            parent.string()));
  }
  if (!fs::is_directory(folder, ec)) {
    throw Error(fmt::format("{}: no such folder; give the output folder of `granwave run CASE --out DIR`", folder.string()));
  }
  const fs::path packing = folder / "packing.h5", results = folder / "results.h5", analysis = folder / "analysis.h5";
  s.has_packing = fs::exists(packing, ec);
  s.has_results = fs::exists(results, ec);
  if (!s.has_packing && !s.has_results) {
    std::string hint;  // the folder of a study: name one of its cases
    for (const auto& entry : fs::directory_iterator(folder, ec)) {
      if (fs::exists(entry.path() / "seed-1" / "results.h5", ec)) {
        hint = fmt::format("; for a study of `granwave paper`, give one of its case folders, e.g. `granwave summary {}`",
                           (entry.path() / "seed-1").string());
        break;
      }
      if (fs::exists(entry.path() / "results.h5", ec)) {
        hint = fmt::format("; for a sweep, give one of its runs, e.g. `granwave summary {}`", entry.path().string());
        break;
      }
    }
    throw Error(fmt::format("{}: no results.h5 or packing.h5 there; run `granwave run CASE --out {}` first{}", folder.string(),
                            folder.string(), hint));
  }
  std::optional<ParticleCounts> counted;  // from the files; else the case's own count (take_case)
  if (s.has_packing) {
    const std::string file = packing.string();
    const H5::H5File p = h5::open_checked(file, "granwave-packing");
    if (!s.has_results) take_case(s, h5::read_string_attribute(p, "config", file), file + " (config attribute)");
    counted = count_particles(p, file);
    s.relaxation_steps = h5::read_int_attribute(p, "relaxation_steps", file);
    s.residual_ratio = h5::read_double_attribute(p, "residual_ratio", file);
    s.coordination_number = h5::read_double_attribute(p, "coordination_number", file);
    s.has_state = h5::has_attribute(p, "pressure");
    if (s.has_state) {
      s.pressure = h5::read_double_attribute(p, "pressure", file);
      s.volume_fraction = h5::read_double_attribute(p, "volume_fraction", file);
      s.coordination_nonrattlers = h5::read_double_attribute(p, "coordination_nonrattlers", file);
      s.rattler_fraction = h5::read_double_attribute(p, "rattler_fraction", file);
    }
  }
  std::string checksum;
  if (s.has_results) {
    const std::string file = results.string();
    const H5::H5File r = h5::open_checked(file, "granwave-results");
    take_case(s, h5::read_string_attribute(r, "config", file), file + " (config attribute)");
    s.coordination_number = h5::read_double_attribute(r, "coordination_number", file);
    s.sigma_zz0 = h5::read_double_attribute(r, "sigma_zz0", file);
    s.steps = h5::read_int_attribute(r, "steps", file);
    s.time_step = h5::read_double_attribute(r, "time_step", file);
    s.sample_interval = h5::read_double_attribute(r, "sample_interval", file);
    s.velocity = h5::read_double_attribute(r, "velocity", file);
    s.samples = static_cast<std::int64_t>(h5::read_doubles(r, "time", file).data.size());
    if (!counted && r.nameExists("contacts") && r.openGroup("contacts").nameExists("frozen"))
      counted = count_particles(r.openGroup("contacts"), file);
    if (h5::has_attribute(r, "checksum")) checksum = h5::read_string_attribute(r, "checksum", file);
    if (fs::exists(analysis, ec)) read_analysis(s, analysis, checksum);
  }
  if (counted) s.mobile_particles = counted->mobile, s.frozen_particles = counted->frozen;
  return s;
}

std::string format_case_summary(const CaseSummary& s) {
  std::string out = fmt::format("case {} ({})\n", s.name, s.folder.string());
  const std::string counts =
      s.mobile_particles < 0 ? std::string("particles counted in the packing it ran from")
                             : fmt::format("{} mobile particles{}", s.mobile_particles,
                                           s.frozen_particles > 0 ? fmt::format(" (+ {} in the frozen {})", s.frozen_particles,
                                                                                s.random ? "slabs" : "layers")
                                                                  : "");
  if (s.random) {
    out += fmt::format("  packing: random, {} x {} diameters x {} slabs{}: {}, seed {}\n", s.nx, s.ny, s.layers,
                       s.copies > 1 ? fmt::format(", tiled {} x {} across x and y", s.copies, s.copies) : "", counts, s.seed);
  } else {
    out += fmt::format("  packing: {} x {} x {} layers: {}, da/delta = {}, seed {}\n", s.nx, s.ny, s.layers, counts,
                       number(s.polydispersity), s.seed);
  }
  out += fmt::format("  contact law: {}\n", s.contact_law);
  if (s.has_packing) {
    out += fmt::format("  relaxation: {} FIRE steps, residual {:.3g} x mean contact force\n", s.relaxation_steps, s.residual_ratio);
    if (s.has_state) {
      out += fmt::format("  static state: pressure {:.6g} Pa, volume fraction {:.4f}, coordination {:.4f} without rattlers "
                         "({:.2f} % rattlers)\n",
                         s.pressure, s.volume_fraction, s.coordination_nonrattlers, 100.0 * s.rattler_fraction);
    }
  }
  out += fmt::format("  coordination number {:.4f}", s.coordination_number);
  if (s.has_results) out += fmt::format(", sigma_zz0 = {:.6g} Pa", s.sigma_zz0);
  out += "\n";
  if (!s.has_results) {
    out += fmt::format("  no results.h5: run the wave with `granwave run CASE --packing {} --out {}`\n",
                       (s.folder / "packing.h5").string(), s.folder.string());
    return out;
  }
  out += fmt::format("  wave run: {} steps of {:.4g} s, {} samples every {:.4g} s, {}\n", s.steps, s.time_step,
                     s.samples, s.sample_interval, s.source);
  if (!s.has_analysis) {
    if (!s.analysis_problem.empty()) out += fmt::format("  no speeds: {}\n", s.analysis_problem);
    else out += fmt::format("  no analysis.h5: run `granwave analyse {}` for the speeds\n", s.folder.string());
    return out;
  }
  auto speed_text = [](double v) { return std::isfinite(v) ? fmt::format("{:.2f} m/s", v) : std::string("n/a"); };
  out += fmt::format("  theory: affine v_{} = {}, with the stress term (Born) {}, relaxed (non-affine) {}\n",
                     s.shear ? "s" : "p", speed_text(s.v_affine),
                     speed_text(s.v_born), std::isfinite(s.v_relaxed) ? speed_text(s.v_relaxed) : fmt::format("n/a ({})", s.relaxed_why_not));
  out += fmt::format("  measured over layers {}-{} from the source (speed +- standard error of the fit):\n", s.fit_first, s.fit_last);
  for (const auto& v : s.speeds) {
    if (v.ok) {
      out += fmt::format("    {:<24} {:8.2f} +- {:.2f} m/s ({} layers){}\n", v.label, v.speed, v.error, v.used,
                         v.lobe_jumps ? ", its picks jump lobes" : "");
    } else {
      out += fmt::format("    {:<24} {:>8} (no fit)\n", v.label, "n/a");
    }
  }
  out += fmt::format("    layers not reached: {}\n", s.not_reached);
  if (std::isfinite(s.alpha_10khz)) out += fmt::format("  attenuation: alpha(10 kHz) = {:.4g} 1/m\n", s.alpha_10khz);
  else out += fmt::format("  attenuation: alpha(10 kHz) n/a{}\n", s.attenuation_why_not.empty() ? "" : " (" + s.attenuation_why_not + ")");
  if (s.opened_contacts && s.contact_ends) {
    out += fmt::format("  contacts: {:g} of {:g} contact ends opened during the wave\n", *s.opened_contacts, *s.contact_ends);
  }
  return out;
}

}  // namespace granwave
