#include "granwave/io/config.hpp"

#include <toml++/toml.h>

#include <algorithm>
#include <cmath>
#include <fmt/format.h>
#include <fstream>
#include <functional>
#include <limits>
#include <numbers>
#include <optional>
#include <sstream>
#include <vector>

#include "granwave/analysis/speed_fit.hpp"
#include "granwave/core/error.hpp"

namespace granwave {

namespace {

enum class Kind { Integer, Real, Text };

struct KeySpec {
  std::string section;  // "" for top level
  std::string key;
  Kind kind;
  std::string unit;
  std::string meaning;
  std::optional<double> min, max;
  bool min_exclusive = false;
  std::vector<std::string> choices;
  std::function<double&(Config&)> real;
  std::function<std::int64_t(const Config&)> get_integer;
  std::function<void(Config&, std::int64_t)> set_integer;
  std::function<std::string&(Config&)> text;
  std::string hint;  // added to out-of-range messages

  std::string name() const { return section.empty() ? key : section + "." + key; }
  std::string range() const {
    if (!choices.empty()) {
      std::string s;
      for (const auto& c : choices) s += (s.empty() ? "" : " | ") + fmt::format("\"{}\"", c);
      return s;
    }
    std::string lo = min ? fmt::format("{} {}", min_exclusive ? ">" : ">=", *min) : "";
    std::string hi = max ? fmt::format("<= {}", *max) : "";
    if (!lo.empty() && !hi.empty()) return lo + " and " + hi;
    return lo + hi;
  }
};

KeySpec real_key(std::string section, std::string key, std::string unit, std::string meaning,
                 std::function<double&(Config&)> field, std::optional<double> min, bool exclusive,
                 std::optional<double> max = std::nullopt) {
  KeySpec s{std::move(section), std::move(key), Kind::Real, std::move(unit), std::move(meaning), min, max, exclusive};
  s.real = std::move(field);
  return s;
}

template <class Int>
KeySpec integer_key(std::string section, std::string key, std::string meaning, std::function<Int&(Config&)> field,
                    double min, std::optional<double> max = std::nullopt) {
  KeySpec s{std::move(section), std::move(key), Kind::Integer, "", std::move(meaning), min, max, false};
  s.get_integer = [field](const Config& c) { return static_cast<std::int64_t>(field(const_cast<Config&>(c))); };
  s.set_integer = [field](Config& c, std::int64_t v) { field(c) = static_cast<Int>(v); };
  return s;
}

KeySpec text_key(std::string section, std::string key, std::string meaning, std::function<std::string&(Config&)> field,
                 std::vector<std::string> choices = {}) {
  KeySpec s{std::move(section), std::move(key), Kind::Text, "", std::move(meaning), std::nullopt, std::nullopt, false};
  s.choices = std::move(choices);
  s.text = std::move(field);
  return s;
}

const std::vector<KeySpec>& schema() {
  static const std::vector<KeySpec> keys = [] {
    std::vector<KeySpec> k;
    k.push_back(text_key("", "name", "case name, used in tables and file attributes", [](Config& c) -> std::string& { return c.name; }));
    k.push_back(integer_key<int>("packing", "nx", "spheres per layer along x (periodic)", [](Config& c) -> int& { return c.packing.nx; }, 3, 100000));
    k.push_back(integer_key<int>("packing", "ny", "spheres per layer along y (periodic)", [](Config& c) -> int& { return c.packing.ny; }, 3, 100000));
    k.push_back(integer_key<int>("packing", "layers", "mobile layers stacked along z", [](Config& c) -> int& { return c.packing.layers; }, 2, 1000000));
    k.push_back(real_key("packing", "radius", "m", "mean sphere radius a0", [](Config& c) -> double& { return c.packing.radius; }, 0.0, true));
    k.push_back(real_key("packing", "density", "kg/m^3", "particle (material) density", [](Config& c) -> double& { return c.packing.density; }, 0.0, true));
    k.push_back(real_key("packing", "overlap_ratio", "1", "pre-compression overlap delta / a0 of every lattice contact", [](Config& c) -> double& { return c.packing.overlap_ratio; }, 0.0, true, 0.5));
    k.back().hint = "the overlap delta = overlap_ratio x radius must stay well below the radius (>= 1: delta >= radius, the spheres sit inside each other)";
    k.push_back(real_key("packing", "polydispersity", "1", "half width da of the uniform radius distribution, in units of delta", [](Config& c) -> double& { return c.packing.polydispersity; }, 0.0, false));
    k.push_back(integer_key<std::int64_t>("packing", "seed", "seed of the radius generator", [](Config& c) -> std::int64_t& { return c.packing.seed; }, 0));
    k.push_back(text_key("packing", "boundary_z", "z boundary: one frozen layer at each end, periodic (tests), or free ends", [](Config& c) -> std::string& { return c.packing.boundary_z; }, {"frozen_layers", "periodic", "free"}));
    k.push_back(real_key("contact", "stiffness", "N/m", "normal spring k", [](Config& c) -> double& { return c.contact.stiffness; }, 0.0, true));
    k.push_back(real_key("contact", "damping", "kg/s", "normal viscous damping gamma_n (relaxation and wave run)", [](Config& c) -> double& { return c.contact.damping; }, 0.0, false));
    k.push_back(real_key("contact", "tangential_stiffness", "N/m", "tangential spring k_t (0: frictionless)", [](Config& c) -> double& { return c.contact.tangential_stiffness; }, 0.0, false));
    k.push_back(real_key("contact", "friction", "1", "Coulomb friction coefficient mu", [](Config& c) -> double& { return c.contact.friction; }, 0.0, false));
    k.push_back(real_key("relaxation", "force_tolerance", "1", "stop when max |F| <= this x mean contact force", [](Config& c) -> double& { return c.relaxation.force_tolerance; }, 0.0, true, 1.0));
    k.push_back(real_key("relaxation", "kinetic_tolerance", "1", "and kinetic energy per particle <= this x elastic energy of a mean contact", [](Config& c) -> double& { return c.relaxation.kinetic_tolerance; }, 0.0, true));
    k.push_back(integer_key<std::int64_t>("relaxation", "max_steps", "give up after this many FIRE steps", [](Config& c) -> std::int64_t& { return c.relaxation.max_steps; }, 1));
    k.push_back(real_key("relaxation", "time_step", "s", "initial FIRE step (0: auto, 0.03 sqrt(m_min/k)); grows up to 10x", [](Config& c) -> double& { return c.relaxation.time_step; }, 0.0, false));
    k.push_back(real_key("wave", "velocity", "m/s", "v_z given to every sphere of the excited layer at t = 0", [](Config& c) -> double& { return c.wave.velocity; }, std::nullopt, false));
    k.push_back(real_key("wave", "duration", "s", "simulated time (0: auto, 1.15 x the travel time over the packing at the theory speed)", [](Config& c) -> double& { return c.wave.duration; }, 0.0, false));
    k.push_back(real_key("wave", "time_step", "s", "velocity-Verlet step", [](Config& c) -> double& { return c.wave.time_step; }, 0.0, true));
    k.push_back(real_key("wave", "sample_interval", "s", "interval between recorded samples (a multiple of time_step)", [](Config& c) -> double& { return c.wave.sample_interval; }, 0.0, true));
    k.push_back(integer_key<int>("wave", "excited_layer", "index of the layer that is kicked (0: the first mobile layer)", [](Config& c) -> int& { return c.wave.excited_layer; }, 0));
    k.push_back(real_key("neighbours", "skin", "a0", "neighbour-list skin, in units of a0", [](Config& c) -> double& { return c.neighbours.skin; }, 0.0, true, 0.5));
    return k;
  }();
  return keys;
}

std::size_t edit_distance(const std::string& a, const std::string& b) {
  std::vector<std::size_t> prev(b.size() + 1), cur(b.size() + 1);
  for (std::size_t j = 0; j <= b.size(); ++j) prev[j] = j;
  for (std::size_t i = 1; i <= a.size(); ++i) {
    cur[0] = i;
    for (std::size_t j = 1; j <= b.size(); ++j)
      cur[j] = std::min({prev[j] + 1, cur[j - 1] + 1, prev[j - 1] + (a[i - 1] == b[j - 1] ? 0 : 1)});
    std::swap(prev, cur);
  }
  return prev[b.size()];
}

std::string nearest_key(const std::string& wanted) {
  std::string best;
  std::size_t best_d = std::numeric_limits<std::size_t>::max();
  for (const auto& s : schema()) {
    for (const std::string& candidate : {s.name(), s.key}) {
      const std::size_t d = edit_distance(wanted, candidate);
      if (d < best_d) {
        best_d = d;
        best = s.name();
      }
    }
  }
  return best;
}

std::string nearest_section(const std::string& wanted) {
  std::string best;
  std::size_t best_d = std::numeric_limits<std::size_t>::max();
  for (const auto& s : schema()) {
    if (s.section.empty()) continue;
    const std::size_t d = edit_distance(wanted, s.section);
    if (d < best_d) {
      best_d = d;
      best = s.section;
    }
  }
  return best;
}

std::string where(const std::string& origin, const toml::node& node) {
  const auto& src = node.source();
  if (src.begin.line > 0) return fmt::format("{}:{}", origin, src.begin.line);
  return origin;
}

std::string format_real(double v) {
  std::string s = fmt::format("{:.17g}", v);
  if (s.find_first_of(".eEn") == std::string::npos) s += ".0";
  return s;
}

// "e.g. key = default" for a key whose default is allowed.
std::string example_of(const KeySpec& spec) {
  Config defaults;
  switch (spec.kind) {
    case Kind::Text: return fmt::format("e.g. {} = \"{}\"", spec.key, spec.text(defaults));
    case Kind::Integer: return fmt::format("e.g. {} = {} (the default)", spec.key, spec.get_integer(defaults));
    case Kind::Real: return fmt::format("e.g. {} = {} (the default)", spec.key, format_real(spec.real(defaults)));
  }
  return "";
}

void assign(Config& config, const KeySpec& spec, const toml::node& node, const std::string& origin) {
  const std::string at = where(origin, node);
  const std::string hint = spec.hint.empty() ? "" : "; " + spec.hint;
  switch (spec.kind) {
    case Kind::Text: {
      const auto* v = node.as_string();
      if (!v) throw Error(fmt::format("{}: {} must be a string ({}), {}", at, spec.name(), spec.choices.empty() ? spec.meaning : spec.range(), example_of(spec)));
      const std::string value = v->get();
      if (!spec.choices.empty() && std::find(spec.choices.begin(), spec.choices.end(), value) == spec.choices.end())
        throw Error(fmt::format("{}: {} = \"{}\" is not allowed; use one of {}", at, spec.name(), value, spec.range()));
      spec.text(config) = value;
      return;
    }
    case Kind::Integer: {
      const auto* v = node.as_integer();
      if (!v) throw Error(fmt::format("{}: {} must be an integer ({}), e.g. {} = {}", at, spec.name(), spec.meaning, spec.key, spec.get_integer(Config{})));
      const std::int64_t value = v->get();
      if ((spec.min && value < *spec.min) || (spec.max && value > *spec.max))
        throw Error(fmt::format("{}: {} = {} is out of range; allowed: {} ({}); {}", at, spec.name(), value, spec.range(), spec.meaning, example_of(spec)));
      spec.set_integer(config, value);
      return;
    }
    case Kind::Real: {
      Config defaults;
      double value;
      if (const auto* f = node.as_floating_point()) value = f->get();
      else if (const auto* i = node.as_integer()) value = static_cast<double>(i->get());
      else throw Error(fmt::format("{}: {} must be a number in {} ({}), e.g. {} = {}", at, spec.name(), spec.unit, spec.meaning, spec.key, format_real(spec.real(defaults))));
      if (!std::isfinite(value)) throw Error(fmt::format("{}: {} must be a finite number in {}, {}", at, spec.name(), spec.unit, example_of(spec)));
      const bool below = spec.min && (spec.min_exclusive ? value <= *spec.min : value < *spec.min);
      const bool above = spec.max && value > *spec.max;
      if (below || above)
        throw Error(fmt::format("{}: {} = {} is out of range; allowed: {} [{}] ({}){}; {}", at, spec.name(), value, spec.range(), spec.unit,
                                spec.meaning, hint, example_of(spec)));
      spec.real(config) = value;
      return;
    }
  }
}

const KeySpec* find_spec(const std::string& section, const std::string& key) {
  for (const auto& s : schema())
    if (s.section == section && s.key == key) return &s;
  return nullptr;
}

bool is_section(const std::string& name) {
  for (const auto& s : schema())
    if (s.section == name && !name.empty()) return true;
  return false;
}

}  // namespace

Config parse_config(const std::string& text, const std::string& origin) {
  toml::table table;
  try {
    table = toml::parse(text, origin);
  } catch (const toml::parse_error& e) {
    const auto& src = e.source();
    throw Error(fmt::format("{}:{}:{}: TOML syntax error: {}; fix line {} (each line is `key = value`, strings in "
                            "double quotes, sections as [packing]; see configs/ for examples)",
                            origin, src.begin.line, src.begin.column, e.description(), src.begin.line));
  }
  Config config;
  for (const auto& [key_view, node] : table) {
    const std::string key(key_view.str());
    if (const auto* section = node.as_table()) {
      if (!is_section(key)) {
        throw Error(fmt::format("{}: unknown section [{}]; did you mean [{}]? Valid sections: packing, contact, relaxation, wave, neighbours",
                                where(origin, node), key, nearest_section(key)));
      }
      for (const auto& [sub_view, sub] : *section) {
        const std::string sub_key(sub_view.str());
        const KeySpec* spec = find_spec(key, sub_key);
        if (!spec) {
          throw Error(fmt::format("{}: unknown key {}.{}; did you mean {}? (granwave config lists every key)",
                                  where(origin, sub), key, sub_key, nearest_key(sub_key)));
        }
        assign(config, *spec, sub, origin);
      }
    } else {
      const KeySpec* spec = find_spec("", key);
      if (!spec && is_section(key)) {
        throw Error(fmt::format("{}: {} is a section, not a value; write its keys under a [{}] line (granwave config lists them)",
                                where(origin, node), key, key));
      }
      if (!spec) {
        throw Error(fmt::format("{}: unknown key {}; did you mean {}? (granwave config lists every key)",
                                where(origin, node), key, nearest_key(key)));
      }
      assign(config, *spec, node, origin);
    }
  }
  try {
    validate(config);
  } catch (const Error& e) {
    throw Error(fmt::format("{}: {}", origin, e.what()));  // name the file, as the key errors do
  }
  return config;
}

Config load_config(const std::filesystem::path& path) {
  std::error_code ec;
  if (!std::filesystem::exists(path, ec)) {
    throw Error(fmt::format("{}: no such case file; give the path of a TOML case file (examples in configs/)", path.string()));
  }
  if (std::filesystem::is_directory(path, ec)) {
    throw Error(fmt::format("{}: is a folder, not a case file; give the path of a TOML case file", path.string()));
  }
  std::ifstream in(path, std::ios::binary);
  if (!in) throw Error(fmt::format("{}: cannot be read (permissions?)", path.string()));
  std::stringstream buffer;
  buffer << in.rdbuf();
  return parse_config(buffer.str(), path.string());
}

double smallest_mass(const Config& c) {
  const double r = c.packing.radius - c.packing.half_width();
  return c.packing.density * 4.0 / 3.0 * std::numbers::pi * r * r * r;
}

double contact_duration(const Config& c) {
  return std::numbers::pi * std::sqrt(0.5 * smallest_mass(c) / c.contact.stiffness);
}

double stability_limit(const Config& c) {
  // Gershgorin bound on the highest angular frequency of 12 springs of stiffness k + k_t on the
  // lightest sphere: omega_max^2 <= 2 * 12 * (k + k_t) / m_min; velocity Verlet needs dt < 2/omega.
  const double omega = std::sqrt(24.0 * (c.contact.stiffness + c.contact.tangential_stiffness) / smallest_mass(c));
  return 2.0 / omega;
}

double relaxation_time_step(const Config& c) {
  if (c.relaxation.time_step > 0) return c.relaxation.time_step;
  return 0.03 * std::sqrt(smallest_mass(c) / c.contact.stiffness);
}

double theory_speed_monodisperse(const Config& c) {
  const double l = 2.0 * c.packing.radius - c.packing.overlap();
  const double m = c.packing.density * 4.0 / 3.0 * std::numbers::pi * std::pow(c.packing.radius, 3);
  return l * std::sqrt(c.contact.stiffness / m);
}

double wave_duration(const Config& c) {
  if (c.wave.duration > 0) return c.wave.duration;
  const double d = (2.0 * c.packing.radius - c.packing.overlap()) / std::numbers::sqrt2;
  return 1.15 * c.packing.layers * d / theory_speed_monodisperse(c);
}

double minimum_analysed_duration(const Config& c) {
  const analysis::SpeedFitSettings fit;
  const long nl = c.packing.layers, e = c.wave.excited_layer;
  const long entries = std::max(nl - e, e + 1);  // the far side of the source, source included
  const long first = std::clamp(fit.first < 0 ? entries + fit.first : fit.first, 0L, entries);
  const long last = std::clamp(fit.last < 0 ? entries + fit.last : fit.last, 0L, entries);
  if (last <= first) return 0.0;
  const double d = (2.0 * c.packing.radius - c.packing.overlap()) / std::numbers::sqrt2;
  return static_cast<double>(last - 1) * d / theory_speed_monodisperse(c);
}

std::string analysis_duration_problem(const Config& c) {
  if (!(c.wave.duration > 0.0)) return "";
  const double needed = minimum_analysed_duration(c);
  if (c.wave.duration >= needed) return "";
  const analysis::SpeedFitSettings fit;
  const long nl = c.packing.layers, e = c.wave.excited_layer;
  const bool upward = nl - 1 - e >= e;
  const long entries = upward ? nl - e : e + 1;
  const long first = fit.first < 0 ? entries + fit.first : fit.first;
  const long last = (fit.last < 0 ? entries + fit.last : fit.last) - 1;
  const long first_layer = upward ? e + first : e - first, last_layer = upward ? e + last : e - last;
  Config automatic = c;
  automatic.wave.duration = 0.0;
  return fmt::format("wave.duration = {:.4g} s is too short for the analysis: the wave front, at the theory speed "
                     "l sqrt(k/m) = {:.4g} m/s, needs {:.4g} s to reach layer {}, the last of the layers {} .. {} that the "
                     "speed fit uses ({} layer spacings from the excited layer {}); use wave.duration >= {:.4g} s, "
                     "or wave.duration = 0 (automatic: {:.4g} s)",
                     c.wave.duration, theory_speed_monodisperse(c), needed, last_layer, first_layer, last_layer, last, e,
                     needed, wave_duration(automatic));
}

void validate(const Config& c, Purpose purpose) {
  const auto& p = c.packing;
  if (p.half_width() >= p.radius) {
    throw Error(fmt::format("packing.polydispersity = {}: da = polydispersity x delta = {:.6g} m must be smaller than "
                            "radius = {:.6g} m, or some radii are zero or negative; use polydispersity < {:.6g}",
                            p.polydispersity, p.half_width(), p.radius, p.radius / p.overlap()));
  }
  if (p.boundary_z == "periodic" && p.layers % 2 != 0) {
    throw Error(fmt::format("packing.layers = {}: boundary_z = \"periodic\" needs an even number of layers; use layers = {}, "
                            "or boundary_z = \"frozen_layers\"", p.layers, p.layers + 1));
  }
  if (c.wave.excited_layer >= p.layers) {
    throw Error(fmt::format("wave.excited_layer = {}: must be below packing.layers = {}; use a layer 0 .. {} (0: the first mobile layer)",
                            c.wave.excited_layer, p.layers, p.layers - 1));
  }
  const double limit = stability_limit(c);
  const double safe = contact_duration(c) / 50.0;
  for (const auto& [key, dt] : {std::pair{"wave.time_step", c.wave.time_step}, std::pair{"relaxation.time_step", 10.0 * relaxation_time_step(c)}}) {
    if (dt >= limit) {
      throw Error(fmt::format("{} = {:.4g} s is above the stability limit of velocity Verlet ({:.4g} s for k = {:.4g} N/m "
                              "and the lightest sphere, m = {:.4g} kg){}; a safe value is {:.3g} s (1/50 of the contact duration)",
                              key, std::string(key) == "wave.time_step" ? dt : dt / 10.0, limit, c.contact.stiffness, smallest_mass(c),
                              std::string(key) == "wave.time_step" ? "" : " (FIRE grows it to 10x)", safe));
    }
  }
  if (c.wave.sample_interval < c.wave.time_step * (1.0 - 1e-9)) {
    throw Error(fmt::format("wave.sample_interval = {:.4g} s is shorter than wave.time_step = {:.4g} s; use a multiple of the time step, e.g. {:.4g} s",
                            c.wave.sample_interval, c.wave.time_step, 10.0 * c.wave.time_step));
  }
  if (purpose == Purpose::Analysis) {
    if (const std::string problem = analysis_duration_problem(c); !problem.empty()) throw Error(problem);
  }
}

namespace {

// A TOML basic string: quotes, backslashes and control characters escaped.
std::string toml_string(const std::string& text) {
  std::string out = "\"";
  for (const unsigned char ch : text) {
    switch (ch) {
      case '"': out += "\\\""; break;
      case '\\': out += "\\\\"; break;
      case '\n': out += "\\n"; break;
      case '\t': out += "\\t"; break;
      case '\r': out += "\\r"; break;
      default:
        if (ch < 0x20 || ch == 0x7f) out += fmt::format("\\u{:04X}", ch);
        else out += static_cast<char>(ch);
    }
  }
  return out + "\"";
}

}  // namespace

std::string to_toml(const Config& config) {
  std::string out;
  std::string current = "";
  Config& c = const_cast<Config&>(config);
  for (const auto& s : schema()) {
    if (s.section != current) {
      out += fmt::format("\n[{}]\n", s.section);
      current = s.section;
    }
    switch (s.kind) {
      case Kind::Text: out += fmt::format("{} = {}\n", s.key, toml_string(s.text(c))); break;
      case Kind::Integer: out += fmt::format("{} = {}\n", s.key, s.get_integer(c)); break;
      case Kind::Real: out += fmt::format("{} = {}\n", s.key, format_real(s.real(c))); break;
    }
  }
  return out;
}

std::string config_reference() {
  Config defaults;
  std::string out = "| key | type | unit | default | allowed | meaning |\n|---|---|---|---|---|---|\n";
  for (const auto& s : schema()) {
    std::string type, value;
    switch (s.kind) {
      case Kind::Text: type = "string"; value = fmt::format("\"{}\"", s.text(defaults)); break;
      case Kind::Integer: type = "integer"; value = fmt::format("{}", s.get_integer(defaults)); break;
      case Kind::Real: type = "number"; value = fmt::format("{}", s.real(defaults)); break;
    }
    out += fmt::format("| `{}` | {} | {} | {} | {} | {} |\n", s.name(), type, s.unit.empty() ? "-" : s.unit, value,
                       s.range().empty() ? "any" : s.range(), s.meaning);
  }
  return out;
}

}  // namespace granwave
