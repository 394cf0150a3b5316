#include "granwave/io/config.hpp"

#include <toml++/toml.h>

#include <algorithm>
#include <array>
#include <cctype>
#include <cmath>
#include <cstdlib>
#include <fmt/format.h>
#include <fstream>
#include <functional>
#include <limits>
#include <numbers>
#include <optional>
#include <sstream>
#include <vector>

#include <unistd.h>

#include "granwave/analysis/speed_fit.hpp"
#include "granwave/contact/restitution.hpp"
#include "granwave/core/error.hpp"
#include "granwave/core/lattice.hpp"
#include "granwave/core/sphere.hpp"

namespace granwave {

namespace {

enum class Kind { Integer, Real, Text };

// A short form that reads back as the same double: 1000, 1e+15, 1.5e-07, 0.001, 1e-320.
std::string shortest(double v) {
  if (std::string plain = fmt::format("{}", v); plain.size() <= 6) return plain;  // 1000, 0.001, 1e-09
  for (int digits = 1; digits < 17; ++digits) {
    const std::string s = fmt::format("{:.{}g}", v, digits);
    if (std::strtod(s.c_str(), nullptr) == v) return s;
  }
  return fmt::format("{:.17g}", v);
}

struct KeySpec {
  std::string section;  // "" for top level
  std::string key;
  Kind kind;
  std::string unit;
  std::string meaning;
  std::optional<double> min, max;
  bool min_exclusive = false;
  // Real keys: the plausible magnitudes of a non-zero value (zero, where min allows it, means
  // "off" or "automatic"). A value outside is an absurd magnitude (a typo in the exponent, a
  // denormal), refused with this range; the hard limits above are what the model allows at all.
  std::optional<double> plausible_lo, plausible_hi;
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
  bool zero_allowed() const { return !min || (*min <= 0.0 && !(min_exclusive && *min == 0.0)); }
  bool signed_values() const { return !min || *min < 0.0; }
  // "1e-09 .. 10 m", "0 or 1e-15 .. 1 s", "0 or 1e-15 .. 1000 m/s in magnitude"
  std::string plausible() const {
    if (!plausible_lo || !plausible_hi) return "";
    const std::string unit_text = unit.empty() || unit == "1" ? "" : " " + unit;
    return fmt::format("{}{} .. {}{}{}", zero_allowed() ? "0 or " : "", shortest(*plausible_lo), shortest(*plausible_hi),
                       unit_text, signed_values() ? " in magnitude" : "");
  }
};

KeySpec plausible(KeySpec spec, double lo, double hi) {
  spec.plausible_lo = lo;
  spec.plausible_hi = hi;
  return spec;
}

KeySpec real_key(std::string section, std::string key, std::string unit, std::string meaning,
                 std::function<double&(Config&)> field, std::optional<double> min, bool exclusive,
                 std::optional<double> max = std::nullopt) {
  KeySpec s{std::move(section), std::move(key), Kind::Real, std::move(unit), std::move(meaning), min, max, exclusive};
  s.real = std::move(field);
  return s;
}

// Every integer key has a maximum, which must fit its C++ type: the value is range-checked as the
// 64-bit integer TOML gives, and only then narrowed.
template <class Int>
KeySpec integer_key(std::string section, std::string key, std::string meaning, std::function<Int&(Config&)> field,
                    std::int64_t min, std::int64_t max) {
  if (min < static_cast<std::int64_t>(std::numeric_limits<Int>::min()) || max > static_cast<std::int64_t>(std::numeric_limits<Int>::max()) || min > max)
    throw std::logic_error("integer_key: range does not fit the type of " + section + "." + key);
  KeySpec s{std::move(section), std::move(key), Kind::Integer, "", std::move(meaning), static_cast<double>(min), static_cast<double>(max), false};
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
    k.push_back(integer_key<int>("packing", "nx", "spheres per layer along x (periodic)", [](Config& c) -> int& { return c.packing.nx; }, 3, 100'000));
    k.push_back(integer_key<int>("packing", "ny", "spheres per layer along y (periodic)", [](Config& c) -> int& { return c.packing.ny; }, 3, 100'000));
    k.push_back(integer_key<int>("packing", "layers", "mobile layers stacked along z", [](Config& c) -> int& { return c.packing.layers; }, 2, 1'000'000));
    // Plausible magnitudes (the third column of `granwave config`): wide enough for any granular
    // material and any lab or field scale, narrow enough that a typo in an exponent (1e300,
    // 1e-320) or a denormal is refused before any derived count or size overflows. The density
    // goes down to 1e-3 kg/m^3 (the light-sphere tests), the stiffness over 18 decades.
    k.push_back(plausible(real_key("packing", "radius", "m", "mean sphere radius a0", [](Config& c) -> double& { return c.packing.radius; }, 0.0, true), 1e-9, 10.0));
    k.push_back(plausible(real_key("packing", "density", "kg/m^3", "particle (material) density", [](Config& c) -> double& { return c.packing.density; }, 0.0, true), 1e-3, 1e5));
    k.push_back(plausible(real_key("packing", "overlap_ratio", "1", "pre-compression overlap delta / a0 of every lattice contact", [](Config& c) -> double& { return c.packing.overlap_ratio; }, 0.0, true, 0.5), 1e-10, 0.5));
    k.back().hint = "the overlap delta = overlap_ratio x radius must stay well below the radius (>= 1: delta >= radius, the spheres sit inside each other)";
    k.push_back(plausible(real_key("packing", "polydispersity", "1", "half width da of the uniform radius distribution, in units of delta", [](Config& c) -> double& { return c.packing.polydispersity; }, 0.0, false), 1e-6, 1e10));
    k.push_back(integer_key<std::int64_t>("packing", "seed", "seed of the radius generator (any 31-bit value)", [](Config& c) -> std::int64_t& { return c.packing.seed; }, 0, 2'147'483'647));
    k.push_back(text_key("packing", "boundary_z", "z boundary: one frozen layer at each end, periodic (tests), or free ends", [](Config& c) -> std::string& { return c.packing.boundary_z; }, {"frozen_layers", "periodic", "free"}));
    k.push_back(text_key("packing", "kind", "fcc: the square-layer FCC lattice (nx, ny spheres a layer); random: a disordered packing compressed isotropically to target_pressure or target_volume_fraction (nx, ny: lateral size and layers: mobile height, in mean diameters)", [](Config& c) -> std::string& { return c.packing.kind; }, {"fcc", "random"}));
    k.push_back(text_key("packing", "distribution", "radii of a random packing: uniform in a0 (1 -/+ radius_spread), lognormal with median a0 and sigma radius_spread of ln r (truncated at 2.5 sigma), or a sieving curve (sieve_curve)", [](Config& c) -> std::string& { return c.packing.distribution; }, {"uniform", "lognormal", "table"}));
    k.push_back(text_key("packing", "sieve_curve", "distribution = table: the sieving curve as \"d F, d F, ...\", diameters d [m] increasing, each with the cumulative mass fraction F passing it (0 at the first, 1 at the last); the mass spreads evenly over d within each sieve interval, and packing.radius is the curve's number-mean radius", [](Config& c) -> std::string& { return c.packing.sieve_curve; }));
    k.push_back(real_key("packing", "radius_spread", "1", "width of the radius distribution of a random packing (kind = random; uniform: half width / a0, below 1)", [](Config& c) -> double& { return c.packing.radius_spread; }, 0.0, false, 2.0));
    k.push_back(plausible(real_key("packing", "target_pressure", "Pa", "pressure the random packing is compressed to (kind = random; 0: target_volume_fraction instead)", [](Config& c) -> double& { return c.packing.target_pressure; }, 0.0, false), 1e-3, 1e11));
    k.push_back(integer_key<int>("packing", "copies", "random packings: the compressed box tiled copies x copies times across x and y (nx, ny: the size of one copy), for a wide packing at the cost of compressing one; its structure repeats with the period of one copy", [](Config& c) -> int& { return c.packing.copies; }, 1, 1000));
    k.push_back(real_key("packing", "target_volume_fraction", "1", "volume fraction the random packing is compressed to (kind = random, above jamming, about 0.64; 0: target_pressure instead)", [](Config& c) -> double& { return c.packing.target_volume_fraction; }, 0.0, false, 0.9));
    k.push_back(text_key("contact", "model", "normal law: linear spring k delta, or Hertz (4/3) E* sqrt(R*) delta^(3/2) from youngs_modulus and poisson_ratio", [](Config& c) -> std::string& { return c.contact.model; }, {"linear", "hertz"}));
    k.push_back(plausible(real_key("contact", "stiffness", "N/m", "normal spring k (model = linear)", [](Config& c) -> double& { return c.contact.stiffness; }, 0.0, true), 1e-3, 1e15));
    k.push_back(plausible(real_key("contact", "youngs_modulus", "Pa", "Young's modulus E of the grains (model = hertz, tangential = mindlin; required there)", [](Config& c) -> double& { return c.contact.youngs_modulus; }, 0.0, false), 1e-3, 1e13));
    k.push_back(real_key("contact", "poisson_ratio", "1", "Poisson ratio nu of the grains (model = hertz, tangential = mindlin)", [](Config& c) -> double& { return c.contact.poisson_ratio; }, -1.0, true, 0.5));
    k.back().hint = "a solid's Poisson ratio lies in (-1, 0.5]; sand and glass: 0.2 .. 0.3";
    k.push_back(plausible(real_key("contact", "damping", "kg/s", "normal viscous damping gamma_n, a constant dashpot (relaxation and wave run); at most the critical damping 2 sqrt(k_n m_red) of the lightest pair", [](Config& c) -> double& { return c.contact.damping; }, 0.0, false), 1e-15, 1e9));
    k.push_back(real_key("contact", "restitution", "1", "coefficient of restitution e of a head-on collision (1: undamped); < 1: a dashpot eta = alpha(e) sqrt(m* dF/ddelta), instead of damping", [](Config& c) -> double& { return c.contact.restitution; }, 0.0, true, 1.0));
    k.push_back(text_key("contact", "tangential", "tangential law: none, linear (k_t = tangential_stiffness) or mindlin (k_t = 8 G* sqrt(R* delta), model = hertz); unset: linear where tangential_stiffness > 0, else none", [](Config& c) -> std::string& { return c.contact.tangential; }, {"none", "linear", "mindlin"}));
    k.push_back(plausible(real_key("contact", "tangential_stiffness", "N/m", "tangential spring k_t (tangential = linear; 0: frictionless)", [](Config& c) -> double& { return c.contact.tangential_stiffness; }, 0.0, false), 1e-3, 1e15));
    k.push_back(plausible(real_key("contact", "friction", "1", "Coulomb friction coefficient mu of the tangential spring", [](Config& c) -> double& { return c.contact.friction; }, 0.0, false), 1e-6, 10.0));
    k.push_back(plausible(real_key("contact", "rolling_stiffness", "N/m", "rolling resistance spring k_r on the rolling displacement (0: none; as LAMMPS rolling sds)", [](Config& c) -> double& { return c.contact.rolling_stiffness; }, 0.0, false), 1e-3, 1e15));
    k.push_back(plausible(real_key("contact", "rolling_damping", "kg/s", "rolling dashpot gamma_r on the rolling velocity R* (w_i - w_j) x n", [](Config& c) -> double& { return c.contact.rolling_damping; }, 0.0, false), 1e-15, 1e9));
    k.push_back(plausible(real_key("contact", "rolling_friction", "1", "rolling friction coefficient mu_r: the rolling force stays below mu_r F_n (the torque below R* mu_r F_n)", [](Config& c) -> double& { return c.contact.rolling_friction; }, 0.0, false), 1e-6, 10.0));
    k.push_back(plausible(real_key("relaxation", "force_tolerance", "1", "stop when max |F| <= this x mean contact force", [](Config& c) -> double& { return c.relaxation.force_tolerance; }, 0.0, true, 1.0), 1e-16, 1.0));
    k.push_back(plausible(real_key("relaxation", "kinetic_tolerance", "1", "and kinetic energy per particle <= this x elastic energy of a mean contact", [](Config& c) -> double& { return c.relaxation.kinetic_tolerance; }, 0.0, true), 1e-30, 1.0));
    k.push_back(integer_key<std::int64_t>("relaxation", "max_steps", "give up after this many FIRE steps", [](Config& c) -> std::int64_t& { return c.relaxation.max_steps; }, 1, 1'000'000'000));
    k.push_back(plausible(real_key("relaxation", "time_step", "s", "initial FIRE step (0: auto, 0.03 sqrt(m_min/k), less with strong damping); grows up to 10x", [](Config& c) -> double& { return c.relaxation.time_step; }, 0.0, false), 1e-15, 1.0));
    k.push_back(plausible(real_key("wave", "velocity", "m/s", "v_z (mode = s: v_x) given to every sphere of the excited layer at t = 0 (0: no kick); for a ricker or burst pulse, its peak velocity", [](Config& c) -> double& { return c.wave.velocity; }, std::nullopt, false), 1e-15, 1e3));
    k.push_back(plausible(real_key("wave", "duration", "s", "simulated time (0: auto, 1.15 x the travel time over the packing at the theory speed)", [](Config& c) -> double& { return c.wave.duration; }, 0.0, false), 1e-12, 1e3));
    k.push_back(plausible(real_key("wave", "time_step", "s", "velocity-Verlet step", [](Config& c) -> double& { return c.wave.time_step; }, 0.0, true), 1e-15, 1.0));
    k.push_back(plausible(real_key("wave", "sample_interval", "s", "interval between recorded samples (a whole multiple of time_step, at most the duration)", [](Config& c) -> double& { return c.wave.sample_interval; }, 0.0, true), 1e-15, 1e3));
    k.push_back(integer_key<int>("wave", "excited_layer", "index of the layer that is kicked or driven (0: the first mobile layer; below packing.layers)", [](Config& c) -> int& { return c.wave.excited_layer; }, 0, 999'999));
    k.push_back(text_key("wave", "mode", "wave mode: p (the excited layer moves along z: a compressional wave, picked on sigma_zz), s (along x: a shear wave, picked on sigma_xz) or rotation (its spheres spin about y at velocity / radius: a rotational wave, picked on the layers' spin about y; needs a tangential or rolling spring)", [](Config& c) -> std::string& { return c.wave.mode; }, {"p", "s", "rotation"}));
    k.push_back(text_key("wave", "pulse", "source history: kick (v_z = velocity at t = 0, then free), ricker (the layer driven as a Ricker wavelet of peak frequency `frequency`) or burst (a Hann-windowed tone burst of `cycles` periods at `frequency`)", [](Config& c) -> std::string& { return c.wave.pulse; }, {"kick", "ricker", "burst"}));
    k.push_back(plausible(real_key("wave", "frequency", "Hz", "peak frequency of a ricker pulse, carrier of a burst (pulse = ricker or burst; 0 for a kick)", [](Config& c) -> double& { return c.wave.frequency; }, 0.0, false), 1e-3, 1e12));
    k.push_back(integer_key<int>("wave", "cycles", "periods of a burst (pulse = burst)", [](Config& c) -> int& { return c.wave.cycles; }, 1, 10'000));
    k.push_back(plausible(real_key("probe", "slab_thickness", "m", "thickness of the recording slabs of a random packing along z (0: the mean diameter); each sphere gives each slab it overlaps its share of its stress, by volume", [](Config& c) -> double& { return c.probe.slab_thickness; }, 0.0, false), 1e-9, 10.0));
    k.push_back(plausible(real_key("neighbours", "skin", "a0", "neighbour-list skin, in units of a0", [](Config& c) -> double& { return c.neighbours.skin; }, 0.0, true, 0.5), 1e-6, 0.5));
    k.push_back(integer_key<int>("analysis", "reference_layer", "layer (from the source) where the main lobe is taken: the largest compressive lobe there is tracked to the others", [](Config& c) -> int& { return c.analysis.reference_layer; }, 0, 999'999));
    k.push_back(integer_key<int>("analysis", "fit_first_layer", "first layer (from the source) of the speed fits and the attenuation", [](Config& c) -> int& { return c.analysis.fit_first_layer; }, 0, 999'999));
    k.push_back(integer_key<int>("analysis", "fit_last_layer", "last layer (from the source) of the speed fits and the attenuation (>= fit_first_layer + 2)", [](Config& c) -> int& { return c.analysis.fit_last_layer; }, 2, 999'999));
    k.push_back(real_key("analysis", "gate_margin", "1", "no pick earlier than distance / (gate_margin x the fastest theory speed)", [](Config& c) -> double& { return c.analysis.gate_margin; }, 1.0, false, 10.0));
    k.push_back(real_key("analysis", "reflection_margin", "1", "no pick after the earliest reflection, at reflection_margin x the fastest theory speed", [](Config& c) -> double& { return c.analysis.reflection_margin; }, 1.0, false, 10.0));
    k.push_back(real_key("analysis", "front_fraction", "1", "front pick: the onset of the first lobe at this fraction of its height", [](Config& c) -> double& { return c.analysis.front_fraction; }, 0.0, true, 1.0));
    k.push_back(real_key("analysis", "threshold_fraction", "1", "threshold pick: this fraction of the main lobe's height, on its rising flank", [](Config& c) -> double& { return c.analysis.threshold_fraction; }, 0.0, true, 1.0));
    k.push_back(real_key("analysis", "track_tolerance", "1", "the tracker takes the lobe top within this many travel times between layers of the predicted time", [](Config& c) -> double& { return c.analysis.track_tolerance; }, 0.0, true, 100.0));
    k.push_back(plausible(real_key("analysis", "attenuation_window", "s", "window of the main pulse's spectra (attenuation, cut-off, band peaks)", [](Config& c) -> double& { return c.analysis.attenuation_window; }, 0.0, true), 1e-12, 1e3));
    k.push_back(real_key("analysis", "cutoff_db", "dB", "cut-off frequency: where the pulse spectrum falls this far below its low-frequency level", [](Config& c) -> double& { return c.analysis.cutoff_db; }, 0.0, true, 200.0));
    k.push_back(text_key("output", "derived", "derived datasets in results.h5: none (the stress tensors and sigma_zz) or all (also sigma_zz_scaled = sigma_zz / sigma_zz0; readers derive it where absent)", [](Config& c) -> std::string& { return c.output.derived; }, {"none", "all"}));
    k.push_back(integer_key<int>("output", "deflate_level", "deflate (gzip) level of results.h5's datasets of 4 KiB and more, with byte shuffle (0: none; values are lossless at any level; the noise-like stress and layer_velocity are never deflated)", [](Config& c) -> int& { return c.output.deflate_level; }, 0, 9));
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

// Names users reach for, per section, and the key they mean (a contact "law" or "normal" is
// contact.model; k_n is contact.stiffness; v0 is wave.velocity).
const std::vector<std::array<const char*, 3>>& key_aliases() {
  static const std::vector<std::array<const char*, 3>> aliases = {
      {"contact", "law", "model"}, {"contact", "normal", "model"}, {"contact", "normal_model", "model"},
      {"contact", "normal_law", "model"}, {"contact", "contact_model", "model"}, {"contact", "contact_law", "model"},
      {"contact", "type", "model"}, {"contact", "force_model", "model"}, {"contact", "tangential_model", "tangential"},
      {"contact", "tangential_law", "tangential"}, {"contact", "friction_model", "tangential"}, {"contact", "k", "stiffness"},
      {"contact", "k_n", "stiffness"}, {"contact", "kn", "stiffness"}, {"contact", "normal_stiffness", "stiffness"},
      {"contact", "k_t", "tangential_stiffness"}, {"contact", "kt", "tangential_stiffness"}, {"contact", "mu", "friction"},
      {"contact", "friction_coefficient", "friction"}, {"contact", "e", "restitution"},
      {"contact", "coefficient_of_restitution", "restitution"}, {"contact", "cor", "restitution"},
      {"contact", "young", "youngs_modulus"}, {"contact", "young_modulus", "youngs_modulus"}, {"contact", "E", "youngs_modulus"},
      {"contact", "nu", "poisson_ratio"}, {"contact", "poisson", "poisson_ratio"}, {"contact", "gamma_n", "damping"},
      {"contact", "k_r", "rolling_stiffness"}, {"contact", "mu_r", "rolling_friction"}, {"contact", "gamma_r", "rolling_damping"},
      {"packing", "da", "polydispersity"}, {"packing", "a0", "radius"}, {"packing", "rho", "density"},
      {"packing", "delta", "overlap_ratio"}, {"packing", "overlap", "overlap_ratio"}, {"packing", "nz", "layers"},
      {"packing", "boundary", "boundary_z"}, {"wave", "v0", "velocity"}, {"wave", "kick", "velocity"},
      {"wave", "dt", "time_step"}, {"wave", "t_end", "duration"}, {"wave", "dt_sample", "sample_interval"},
      {"wave", "output_interval", "sample_interval"}, {"relaxation", "steps", "max_steps"},
      {"relaxation", "max_iterations", "max_steps"}, {"relaxation", "tolerance", "force_tolerance"},
      {"relaxation", "dt", "time_step"}};
  return aliases;
}

// A candidate is near a wanted name: a few edits away (a third of its length, at least 2), or
// one holds the other (youngs -> youngs_modulus).
bool near(const std::string& wanted, const std::string& candidate, std::size_t* distance) {
  *distance = edit_distance(wanted, candidate);
  if (*distance <= std::max<std::size_t>(2, wanted.size() / 3)) return true;
  return wanted.size() >= 4 && (candidate.find(wanted) != std::string::npos || wanted.find(candidate) != std::string::npos);
}

// What to suggest for an unknown key `wanted` of `section` ("" for the top level), as the end of
// "unknown key ...; " : "did you mean contact.model?". The keys of the same section first, then
// the names users reach for (key_aliases), then a key of another section written in the wrong
// place; for a name near nothing, the section's valid keys.
std::string key_suggestion(const std::string& section, const std::string& wanted) {
  auto best_of = [&](bool same_section) -> const KeySpec* {
    const KeySpec* best = nullptr;
    std::size_t best_d = std::numeric_limits<std::size_t>::max();
    for (const auto& s : schema()) {
      if ((s.section == section) != same_section) continue;
      std::size_t d = 0;
      if (near(wanted, s.key, &d) && d < best_d) best_d = d, best = &s;
    }
    return best;
  };
  auto lower = [](std::string t) {
    for (char& ch : t) ch = static_cast<char>(std::tolower(static_cast<unsigned char>(ch)));
    return t;
  };
  for (const auto& [alias_section, alias, key] : key_aliases()) {
    if (alias_section == section && (wanted == alias || lower(wanted) == lower(alias))) {
      return fmt::format("did you mean {}.{}?", section, key);
    }
  }
  if (const KeySpec* s = best_of(true)) return fmt::format("did you mean {}?", s->name());
  for (const auto& s : schema()) {  // the right key in the wrong section
    if (s.key == wanted && s.section != section) {
      return fmt::format("did you mean {}? (a key of {}, not of {})", s.name(), s.section.empty() ? "the top level" : "[" + s.section + "]",
                         section.empty() ? "the top level" : "[" + section + "]");
    }
  }
  for (const auto& [alias_section, alias, key] : key_aliases()) {
    if (alias_section != section && wanted == alias) return fmt::format("did you mean {}.{}? (a key of [{}])", alias_section, key, alias_section);
  }
  if (const KeySpec* s = best_of(false)) {
    return fmt::format("did you mean {}? (a key of {})", s->name(), s->section.empty() ? "the top level" : "[" + s->section + "]");
  }
  std::string keys;
  for (const auto& s : schema())
    if (s.section == section) keys += (keys.empty() ? "" : ", ") + s.key;
  return fmt::format("the keys of {} are {}", section.empty() ? "the top level" : "[" + section + "]", keys);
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

// A TOML float that reads back as exactly `v`, in its shortest form (1e-09, not
// 1.0000000000000001e-09; fmt's {} is the shortest round-trip form), with ".0" where it would
// read as an integer.
std::string format_real(double v) {
  std::string s = fmt::format("{}", v);
  if (s.find_first_of(".eEn") == std::string::npos) s += ".0";
  return s;
}

// "e.g. key = default" for a key whose default is allowed.
std::string example_of(const KeySpec& spec) {
  Config defaults;
  switch (spec.kind) {
    case Kind::Text: return fmt::format("e.g. {} = \"{}\"", spec.key, spec.text(defaults));
    case Kind::Integer: return fmt::format("e.g. {} = {} (the default)", spec.key, spec.get_integer(defaults));
    case Kind::Real: {
      // as short as reads back (1e-07, not 9.9999999999999995e-08), and a float to TOML (100000.0)
      std::string value = fmt::format("{}", spec.real(defaults));
      if (value.find_first_of(".eEn") == std::string::npos) value += ".0";
      return fmt::format("e.g. {} = {} (the default)", spec.key, value);
    }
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
      if (value != 0.0 && !std::isnormal(value))
        throw Error(fmt::format("{}: {} = {} is a subnormal number (smaller in magnitude than {:.3g}, where doubles lose precision), "
                                "not a meaningful value in {}; plausible: {} ({}); {}",
                                at, spec.name(), shortest(value), std::numeric_limits<double>::min(), spec.unit, spec.plausible(), spec.meaning,
                                example_of(spec)));
      const bool below = spec.min && (spec.min_exclusive ? value <= *spec.min : value < *spec.min);
      const bool above = spec.max && value > *spec.max;
      if (below || above)
        throw Error(fmt::format("{}: {} = {} is out of range; allowed: {} [{}] ({}){}; {}", at, spec.name(), value, spec.range(), spec.unit,
                                spec.meaning, hint, example_of(spec)));
      if (spec.plausible_lo && value != 0.0 && (std::abs(value) < *spec.plausible_lo || std::abs(value) > *spec.plausible_hi))
        throw Error(fmt::format("{}: {} = {} {} is outside the plausible range {} ({}); {}", at, spec.name(), shortest(value), spec.unit,
                                spec.plausible(), spec.meaning, example_of(spec)));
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

// The key a line of TOML text assigns (`key = value` under the last [section] line before it),
// as the schema knows it; nullptr if the line assigns none of the schema's keys.
const KeySpec* key_on_line(const std::string& text, std::size_t line_number, std::string* literal) {
  std::istringstream in(text);
  std::string line, section;
  auto trim = [](std::string s) {
    const auto b = s.find_first_not_of(" \t"), e = s.find_last_not_of(" \t\r");
    return b == std::string::npos ? std::string() : s.substr(b, e - b + 1);
  };
  for (std::size_t n = 1; std::getline(in, line); ++n) {
    const std::string t = trim(line);
    if (n < line_number) {
      if (t.size() > 2 && t.front() == '[' && t[1] != '[') section = trim(t.substr(1, t.find(']') - 1));
      continue;
    }
    const auto eq = t.find('=');
    if (eq == std::string::npos) return nullptr;
    std::string key = trim(t.substr(0, eq));
    std::string sect = section;
    if (const auto dot = key.rfind('.'); dot != std::string::npos) sect = trim(key.substr(0, dot)), key = trim(key.substr(dot + 1));
    if (literal) *literal = trim(t.substr(eq + 1, t.find('#', eq) == std::string::npos ? std::string::npos : t.find('#', eq) - eq - 1));
    return find_spec(sect, key);
  }
  return nullptr;
}

}  // namespace

Config parse_config(const std::string& text, const std::string& origin) {
  toml::table table;
  try {
    table = toml::parse(text, origin);
  } catch (const toml::parse_error& e) {
    const auto& src = e.source();
    // A number TOML cannot hold (an integer beyond 64 bits, a float beyond 1.8e308): name the key
    // the line sets and what it allows.
    std::string literal;
    if (const KeySpec* spec = key_on_line(text, src.begin.line, &literal);
        spec && spec->kind != Kind::Text && (e.description().find("not representable") != std::string_view::npos ||
                                             e.description().find("could not be interpreted") != std::string_view::npos)) {
      const bool integer = e.description().find("not representable") != std::string_view::npos;
      throw Error(fmt::format("{}:{}:{}: TOML syntax error: {}; {} = {} is {}; allowed: {}{}; fix line {}, {}", origin,
                              src.begin.line, src.begin.column, e.description(), spec->name(), literal,
                              integer ? "beyond the 64-bit integers of TOML (-2^63 .. 2^63 - 1)" : "beyond the largest double (1.8e308)",
                              spec->range().empty() ? "any finite number" : spec->range(),
                              spec->plausible().empty() ? "" : fmt::format(", plausible {}", spec->plausible()), src.begin.line,
                              example_of(*spec)));
    }
    throw Error(fmt::format("{}:{}:{}: TOML syntax error: {}; fix line {} (each line is `key = value`, strings in "
                            "double quotes, sections as [packing]; see configs/ for examples)",
                            origin, src.begin.line, src.begin.column, e.description(), src.begin.line));
  }
  Config config;
  for (const auto& [key_view, node] : table) {
    const std::string key(key_view.str());
    if (const auto* section = node.as_table()) {
      if (!is_section(key)) {
        throw Error(fmt::format("{}: unknown section [{}]; did you mean [{}]? Valid sections: packing, contact, relaxation, wave, probe, neighbours, analysis, output",
                                where(origin, node), key, nearest_section(key)));
      }
      for (const auto& [sub_view, sub] : *section) {
        const std::string sub_key(sub_view.str());
        const KeySpec* spec = find_spec(key, sub_key);
        if (!spec && sub.is_table() && is_section(sub_key)) {  // `contact.model = ...` under [wave]
          throw Error(fmt::format("{}: {}.{} is not a key: [{}] is a section of its own; write its keys under a [{}] line, "
                                  "or before the first [section] line as {}.KEY = VALUE",
                                  where(origin, sub), key, sub_key, sub_key, sub_key, sub_key));
        }
        if (!spec) {
          throw Error(fmt::format("{}: unknown key {}.{}; {} (granwave config lists every key)",
                                  where(origin, sub), key, sub_key, key_suggestion(key, sub_key)));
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
        throw Error(fmt::format("{}: unknown key {}; {} (granwave config lists every key)",
                                where(origin, node), key, key_suggestion("", key)));
      }
      assign(config, *spec, node, origin);
    }
  }
  // A sieving curve sets the mean radius: packing.radius, where given, must be it.
  if (config.packing.random() && config.packing.distribution == "table") {
    double mean = 0.0;
    try {
      mean = size_distribution(config).mean_radius();
    } catch (const Error& e) {
      throw Error(fmt::format("{}: {}", origin, e.what()));
    }
    if (table["packing"]["radius"] && std::abs(config.packing.radius - mean) > 1e-12 * mean)
      throw Error(fmt::format("{}: packing.radius = {} m, but with distribution = \"table\" the mean radius follows from "
                              "packing.sieve_curve: {} m; remove packing.radius (or set it to {})",
                              origin, config.packing.radius, shortest(mean), shortest(mean)));
    config.packing.radius = mean;
  }
  // contact.tangential, where unset, follows the keys of earlier releases: a tangential spring
  // is on where it has a stiffness.
  if (!table["contact"]["tangential"]) config.contact.tangential = config.contact.tangential_stiffness > 0.0 ? "linear" : "none";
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

namespace {

// "d F, d F, ..." as two columns; throws Error naming packing.sieve_curve, the entry and the fix.
void parse_sieve_curve(const std::string& text, std::vector<double>& diameter, std::vector<double>& passing) {
  const std::string example = "e.g. sieve_curve = \"0.5e-3 0, 1e-3 0.4, 2e-3 1\"";
  std::stringstream entries(text);
  std::string entry;
  int index = 0;
  while (std::getline(entries, entry, ',')) {
    ++index;
    std::istringstream in(entry);
    double d = 0.0, f = 0.0;
    std::string rest;
    if (!(in >> d >> f) || (in >> rest))
      throw Error(fmt::format("packing.sieve_curve: entry {} (\"{}\") is not two numbers `diameter fraction`; write the curve as "
                              "\"d F, d F, ...\", {}", index, entry, example));
    if (!(d > 0.0) || !std::isfinite(d) || !(f >= 0.0 && f <= 1.0))
      throw Error(fmt::format("packing.sieve_curve: entry {} has diameter {} m and fraction {}; diameters must be positive and fractions "
                              "lie in [0, 1]; {}", index, d, f, example));
    if (!diameter.empty() && !(d > diameter.back() && f >= passing.back()))
      throw Error(fmt::format("packing.sieve_curve: entry {} ({} m, {}) does not follow entry {} ({} m, {}): the diameters must "
                              "increase and the passing fractions not decrease; {}", index, d, f, index - 1, diameter.back(),
                              passing.back(), example));
    diameter.push_back(d);
    passing.push_back(f);
  }
  if (diameter.size() < 2 || passing.front() != 0.0 || passing.back() != 1.0)
    throw Error(fmt::format("packing.sieve_curve = \"{}\": a sieving curve needs at least two entries, starting at fraction 0 "
                            "and ending at 1 (all the mass passes the largest sieve); {}", text, example));
}

}  // namespace

SizeDistribution size_distribution(const Config& c) {
  SizeDistribution d;
  d.radius = c.packing.radius;
  if (c.packing.random()) {
    const std::string& kind = c.packing.distribution;
    d.kind = kind == "lognormal" ? SizeDistribution::Kind::Lognormal
             : kind == "table"   ? SizeDistribution::Kind::Table
                                 : SizeDistribution::Kind::Uniform;
    d.spread = c.packing.radius_spread;
    if (d.kind == SizeDistribution::Kind::Table) parse_sieve_curve(c.packing.sieve_curve, d.sieve_diameter, d.sieve_passing);
  }
  return d;
}

double layer_spacing(const Config& c) {
  if (!c.packing.random()) return lattice_layer_spacing(c.packing.radius, c.packing.overlap());
  return c.probe.slab_thickness > 0.0 ? c.probe.slab_thickness : size_distribution(c).mean_diameter();
}

namespace {

// The smallest and largest radius of the case: a0 -/+ da of the lattice, or the distribution's.
double smallest_radius(const Config& c) {
  return c.packing.random() ? size_distribution(c).smallest() : c.packing.radius - c.packing.half_width();
}
double largest_radius(const Config& c) {
  return c.packing.random() ? size_distribution(c).largest() : c.packing.radius + c.packing.half_width();
}

// What the estimates of a random packing assume: isostatic coordination and random close packing.
constexpr double kRandomCoordination = 6.0, kRandomVolumeFraction = 0.64;
// The densest the compressed packing is allowed to get when its box is sized (0.64 -> 0.74: the
// box shrinks by (0.64/0.74)^(1/3) = 0.953 at most).
constexpr double kRandomShrink = 0.95;

}  // namespace

double smallest_mass(const Config& c) { return sphere_mass(smallest_radius(c), c.packing.density); }

double typical_overlap(const Config& c) {
  const PackingConfig& p = c.packing;
  if (!p.random() || !(p.target_pressure > 0.0)) return p.overlap();
  // Love-Weber: p = (1/3V) sum_c f l = Z phi <f> / (4 pi a0^2) for N Z / 2 contacts of length 2 a0
  const double force = 4.0 * std::numbers::pi * p.radius * p.radius * p.target_pressure / (kRandomCoordination * kRandomVolumeFraction);
  return contact_law(c).normal_overlap_at_force(force, 0.5 * p.radius);
}

RandomPackingSize random_packing_size(const Config& c) {
  const SizeDistribution d = size_distribution(c);
  const double t = layer_spacing(c), d_max = 2.0 * d.largest();
  RandomPackingSize size;
  size.lx = c.packing.nx * d.mean_diameter();
  size.ly = c.packing.ny * d.mean_diameter();
  size.frozen_thickness = 2.0 * d_max;
  size.lz = (c.packing.layers * t + 2.0 * size.frozen_thickness) / kRandomShrink + t;
  const double count = std::round(kRandomVolumeFraction * size.lx * size.ly * size.lz / d.mean_volume());
  size.count = count < 9e18 ? static_cast<std::int64_t>(count) : std::numeric_limits<std::int64_t>::max();
  return size;
}

ContactLaw contact_law(const Config& c) {
  const ContactConfig& k = c.contact;
  ContactLaw law;
  const bool hertz = k.model == "hertz";
  if (hertz) law.normal = HertzSpring{HertzSpring::effective_modulus(k.youngs_modulus, k.poisson_ratio)};
  else law.normal = LinearSpring{k.stiffness};
  if (k.damping > 0.0) law.damping = ConstantViscous{k.damping};
  else if (k.restitution < 1.0)
    law.damping = RestitutionViscous{hertz ? restitution_alpha_hertz(k.restitution) : restitution_alpha_linear(k.restitution)};
  if (k.tangential == "linear" && k.tangential_stiffness > 0.0) law.tangential = LinearTangential{k.tangential_stiffness, k.friction};
  else if (k.tangential == "mindlin")
    law.tangential = MindlinTangential{MindlinTangential::effective_shear_modulus(k.youngs_modulus, k.poisson_ratio), k.friction};
  if (k.rolling_stiffness > 0.0) law.rolling = SdsRolling{k.rolling_stiffness, k.rolling_damping, k.rolling_friction};
  return law;
}

namespace {

// The lattice contact of the monodisperse packing: overlap delta, R* = a0 / 2, m* = m / 2 (a
// random packing: the typical overlap of its mean force between two spheres of radius a0).
ContactPair lattice_pair(const Config& c) {
  const double m = sphere_mass(c.packing.radius, c.packing.density);
  return {typical_overlap(c), 0.5 * c.packing.radius, 0.5 * m};
}

// The stiffest contact of the lattice: the largest radii, a0 + da, at the largest overlap,
// delta + 2 da (what bounds the highest frequency; the same as lattice_pair for a linear law). A
// random packing's: its largest radii at 3 x the typical overlap (a contact force of about 5 x
// the mean for Hertz: the far tail of a random packing's force distribution).
ContactPair stiffest_pair(const Config& c) {
  const double r = largest_radius(c);
  const double overlap = c.packing.random() ? 3.0 * typical_overlap(c) : c.packing.overlap() + 2.0 * c.packing.half_width();
  return {overlap, 0.5 * r, 0.5 * smallest_mass(c)};
}

double stiffest_normal(const Config& c) { return contact_law(c).normal_stiffness(stiffest_pair(c)); }

}  // namespace

double lattice_normal_stiffness(const Config& c) { return contact_law(c).normal_stiffness(lattice_pair(c)); }
double lattice_tangential_stiffness(const Config& c) { return contact_law(c).tangential_stiffness(lattice_pair(c)); }

double lattice_rolling_stiffness(const Config& c) { return contact_law(c).has_rolling() ? c.contact.rolling_stiffness : 0.0; }

std::string stiffness_summary(const Config& c) {
  if (c.contact.model != "hertz") return fmt::format("k = {:.4g} N/m", c.contact.stiffness);
  return fmt::format("Hertz, E = {:.4g} Pa, nu = {:.3g}: k_n = {:.4g} N/m at the stiffest lattice contact", c.contact.youngs_modulus,
                     c.contact.poisson_ratio, stiffest_normal(c));
}

double contact_duration(const Config& c) { return std::numbers::pi * std::sqrt(0.5 * smallest_mass(c) / stiffest_normal(c)); }

double stability_limit(const Config& c) {
  const ContactLaw law = contact_law(c);
  const ContactPair pair = stiffest_pair(c);
  const double k_n = law.normal_stiffness(pair), k_t = law.tangential_stiffness(pair);
  // Gershgorin bound on the highest angular frequency of 12 springs of stiffness k_n + k_t on the
  // lightest sphere: omega_max^2 <= 2 * 12 * (k_n + k_t) / m_min; velocity Verlet needs dt < 2/omega.
  double omega2 = 24.0 * (k_n + k_t) / smallest_mass(c);
  if (law.has_rolling()) {
    // The spin of the lightest sphere (I = 2/5 m r^2) under 12 tangential springs at arm r and
    // 12 rolling springs (torque R*^2 k_r per unit rotation): the same bound on M^-1 K.
    const double r = smallest_radius(c);
    const double inertia = sphere_inertia(smallest_mass(c), r);
    const double rolling = std::get<SdsRolling>(law.rolling).spring;
    omega2 = std::max(omega2, 24.0 * (k_t * r * r + rolling * pair.effective_radius * pair.effective_radius) / inertia);
  }
  const double eta = law.damping_coefficient({pair.overlap, pair.effective_radius, smallest_mass(c)});
  if (!(eta > 0.0)) return 2.0 / std::sqrt(omega2);
  // With the normal dashpots: the same Gershgorin bound on M^-1 C (12 dashpots eta on the
  // lightest sphere) bounds the damping rate of any mode, x'' + r x' + omega^2 x = 0, by
  // r_max = 24 eta / m_min. The force pass takes the dashpot force from the velocity it finds,
  // the half-step one: v+ = v_n + h a_n / 2, x_n+1 = x_n + h v+, a_n+1 = -omega^2 x_n+1 - r v+. In
  // x alone that is x_n+1 - 2 x_n + x_n-1 = -h^2 omega^2 x_n - r h (x_n - x_n-1), with the
  // characteristic polynomial z^2 - (2 - h^2 omega^2 - r h) z + (1 - r h); Jury's conditions
  // (|1 - r h| < 1, and P(-1) = 4 - h^2 omega^2 - 2 r h > 0) give
  //   h < 2 / (sqrt(omega^2 + r^2 / 4) + r / 2) = (2 / omega) (sqrt(1 + zeta^2) - zeta),  zeta = r / (2 omega),
  // which shrinks as omega or r grows: the two bounds give a safe limit (and 2/omega at r = 0).
  // (A restitution dashpot's eta is taken for m* = m_min, above that of any pair.)
  const double half_rate = 12.0 * eta / smallest_mass(c);
  return 2.0 / (std::sqrt(omega2 + half_rate * half_rate) + half_rate);
}

double critical_damping(const Config& c) { return 2.0 * std::sqrt(stiffest_normal(c) * 0.5 * smallest_mass(c)); }

double safe_time_step(const Config& c) { return std::min(0.5 * stability_limit(c), contact_duration(c) / 50.0); }

double relaxation_time_step(const Config& c) {
  if (c.relaxation.time_step > 0) return c.relaxation.time_step;
  const double step = 0.03 * std::sqrt(smallest_mass(c) / stiffest_normal(c));
  // FIRE grows the step to 10x: where that would pass the stability limit (strong damping, stiff
  // tangential springs), 9 % of the limit instead (the 0.03 rule is kept wherever it is stable).
  const double limit = stability_limit(c);
  return 10.0 * step < limit ? step : 0.09 * limit;
}

namespace {

// The affine long-wave speeds of an isotropic random packing with Z = 6 contacts a sphere of
// radius a0 (C_abgf = (1/V) sum_c l^2 (k_n n_a n_b n_g n_f + k_t (...)), isotropic averages
// <n_z^4> = 1/5, <n_z^2 - n_z^4> = 2/15, <n_x^2 n_z^2> = 1/15, <(n_x^2 + n_z^2)/4 - n_x^2 n_z^2> = 1/10):
//   C_zzzz = (3 Z phi / (2 pi a0)) (k_n / 5 + 2 k_t / 15),  C_xzxz = (3 Z phi / (2 pi a0)) (k_n / 15 + k_t / 10),
// rho = phi rho_s. An estimate (a random packing's relaxed moduli lie below the affine ones).
double random_affine_speed(const Config& c, bool shear) {
  const double k_n = lattice_normal_stiffness(c), k_t = lattice_tangential_stiffness(c);
  const double per_contact = shear ? k_n / 15.0 + k_t / 10.0 : k_n / 5.0 + 2.0 * k_t / 15.0;
  return std::sqrt(3.0 * kRandomCoordination * per_contact / (2.0 * std::numbers::pi * c.packing.radius * c.packing.density));
}

}  // namespace

double theory_speed_monodisperse(const Config& c) {
  if (c.packing.random()) return random_affine_speed(c, false);
  // Plane P wave along z of the square-layer FCC: C_zzzz = (l^2 / V) (k_n + k_t) per sphere
  // (8 inclined contacts, n_z^2 = 1/2: sum n_z^4 = 2, sum n_z^2 - n_z^4 = 2), rho = m / V.
  const double l = lattice_branch_length(c.packing.radius, c.packing.overlap());
  const double m = sphere_mass(c.packing.radius, c.packing.density);
  return l * std::sqrt((lattice_normal_stiffness(c) + lattice_tangential_stiffness(c)) / m);
}

Pulse wave_pulse(const Config& c) {
  Pulse pulse;
  pulse.shape = Pulse::shape_of(c.wave.pulse);
  pulse.amplitude = c.wave.velocity;
  pulse.frequency = c.wave.frequency;
  pulse.cycles = c.wave.cycles;
  return pulse;
}

int source_axis(const Config& c) { return c.wave.mode == "s" ? 0 : c.wave.mode == "rotation" ? 1 : 2; }
bool source_spins(const Config& c) { return c.wave.mode == "rotation"; }
bool shear_family(const Config& c) { return c.wave.mode != "p"; }

double mode_speed_monodisperse(const Config& c) {
  // S along z, polarised x: C_xzxz = (l^2 / V) (k_n + k_t) / 2 per sphere (the 8 inclined
  // contacts: sum n_x^2 n_z^2 = 1 and k_t sum ((n_x^2 + n_z^2) / 4 - n_x^2 n_z^2) = k_t / 2, the 2
  // in-layer ones along x: k_t / 2), half of C_zzzz
  if (c.packing.random()) return random_affine_speed(c, shear_family(c));
  return shear_family(c) ? theory_speed_monodisperse(c) / std::numbers::sqrt2 : theory_speed_monodisperse(c);
}

double wave_duration(const Config& c) {
  if (c.wave.duration > 0) return c.wave.duration;
  // a driven pulse: its length on top (it leaves the source over that time); a random packing:
  // travel at half the affine estimate (its relaxed speed is lower, much lower near jamming)
  const double pulse = wave_pulse(c).duration();
  const double speed = c.packing.random() ? 0.5 * mode_speed_monodisperse(c) : mode_speed_monodisperse(c);
  return 1.15 * c.packing.layers * layer_spacing(c) / speed + pulse;
}

double lattice_cutoff_frequency(const Config& c) { return mode_speed_monodisperse(c) / (std::numbers::pi * layer_spacing(c)); }

namespace {

// A run takes at most this many steps (at the reference case's 50 ns a step, two months) and
// samples: beyond, a count is a typo in wave.duration or wave.time_step.
constexpr double kMaxWaveSteps = 1e12;
// Peak memory of a wave run per particle (measured: 275 B on 320,000 spheres) with a margin [B].
constexpr double kBytesPerParticle = 320.0;

std::string format_bytes(long double bytes) {
  if (bytes >= 1e12L) return fmt::format("{:.3g} TB", static_cast<double>(bytes / 1e12L));
  if (bytes >= 1e9L) return fmt::format("{:.3g} GB", static_cast<double>(bytes / 1e9L));
  if (bytes >= 1e6L) return fmt::format("{:.3g} MB", static_cast<double>(bytes / 1e6L));
  return fmt::format("{:.0f} B", static_cast<double>(bytes));
}

// The run's counts in floating point (no overflow for any inputs).
double step_ratio(const Config& c) { return wave_duration(c) / c.wave.time_step; }
double sample_ratio(const Config& c) { return c.wave.sample_interval / c.wave.time_step; }
long double recording_bytes_exact(const Config& c) {
  const long double samples = static_cast<long double>(wave_samples(c));
  // per layer 9 stress + 3 velocity, and 3 spin where the law exerts torques
  const long double per_layer = contact_law(c).makes_torques() ? 15.0L : 12.0L;
  return samples * (per_layer * c.packing.layers + 3.0L) * 8.0L;
}
long double particle_bytes(const Config& c) { return static_cast<long double>(particle_count(c)) * kBytesPerParticle; }
std::size_t saturated(long double bytes) {
  return bytes >= static_cast<long double>(std::numeric_limits<std::size_t>::max()) ? std::numeric_limits<std::size_t>::max()
                                                                                   : static_cast<std::size_t>(bytes);
}

}  // namespace

std::int64_t wave_steps(const Config& c) {
  const double ratio = step_ratio(c);
  if (!(ratio <= kMaxWaveSteps))  // NaN, inf, or beyond: llround would overflow
    throw Error(fmt::format("wave.duration / wave.time_step = {:.4g} steps: more than {:.0e}; validate the configuration first", ratio, kMaxWaveSteps));
  return static_cast<std::int64_t>(std::llround(ratio));
}

std::int64_t sample_every(const Config& c) {
  const double ratio = sample_ratio(c);
  if (!(ratio <= kMaxWaveSteps))
    throw Error(fmt::format("wave.sample_interval / wave.time_step = {:.4g} steps: more than {:.0e}; validate the configuration first", ratio, kMaxWaveSteps));
  return std::max<std::int64_t>(1, std::llround(ratio));
}

std::int64_t wave_samples(const Config& c) { return wave_steps(c) / sample_every(c) + 1; }

std::int64_t particle_count(const Config& c) {
  if (c.packing.random()) {
    const std::int64_t one = random_packing_size(c).count, tiles = static_cast<std::int64_t>(c.packing.copies) * c.packing.copies;
    return one > std::numeric_limits<std::int64_t>::max() / tiles ? std::numeric_limits<std::int64_t>::max() : one * tiles;
  }
  const bool frozen = c.packing.boundary_z == "frozen_layers";
  return static_cast<std::int64_t>(c.packing.nx) * c.packing.ny * (c.packing.layers + (frozen ? 2 : 0));
}

std::size_t recording_bytes(const Config& c) { return saturated(recording_bytes_exact(c)); }

std::size_t run_memory_bytes(const Config& c) { return saturated(particle_bytes(c) + 2.0L * recording_bytes_exact(c)); }

std::size_t physical_memory_bytes() {
  const long pages = ::sysconf(_SC_PHYS_PAGES), page = ::sysconf(_SC_PAGESIZE);
  if (pages <= 0 || page <= 0) return 0;
  return static_cast<std::size_t>(pages) * static_cast<std::size_t>(page);
}

std::string instability_advice(const Config& c) {
  const double dt = c.wave.time_step, limit = stability_limit(c);
  if (dt < 0.5 * limit) {
    return fmt::format("wave.time_step = {:.3g} s is well below the stability limit ({:.3g} s for {}, "
                       "k_t = {:.3g} N/m, gamma_n = {:.3g} kg/s), so the time step is probably not the cause: check "
                       "that the packing was relaxed with this contact law (granwave relax), contact.damping (critical "
                       "damping {:.3g} kg/s) and the size of wave.velocity",
                       dt, limit, stiffness_summary(c), lattice_tangential_stiffness(c), c.contact.damping, critical_damping(c));
  }
  const double safe = std::min(0.5 * dt, safe_time_step(c));
  return fmt::format("Likely cause: wave.time_step = {:.3g} s is too large for {} (stability limit {:.3g} s); "
                     "try wave.time_step = {:.3g} s, or the packing was not relaxed with this contact law",
                     dt, stiffness_summary(c), limit, safe);
}

double minimum_analysed_duration(const Config& c) {
  const analysis::SpeedFitSettings fit;
  const long nl = c.packing.layers, e = c.wave.excited_layer;
  const long entries = std::max(nl - e, e + 1);  // the far side of the source, source included
  const long first = std::clamp(fit.first < 0 ? entries + fit.first : fit.first, 0L, entries);
  const long last = std::clamp(fit.last < 0 ? entries + fit.last : fit.last, 0L, entries);
  if (last <= first) return 0.0;
  const double d = layer_spacing(c);
  // a driven pulse's main lobe leaves the source at its centre (the Ricker's peak, the burst's middle)
  const double delay = wave_pulse(c).centre();
  return static_cast<double>(last - 1) * d / mode_speed_monodisperse(c) + delay;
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
                     "{} = {:.4g} m/s, needs {:.4g} s to reach layer {}, the last of the layers {} .. {} that the "
                     "speed fit uses ({} layer spacings from the excited layer {}); use wave.duration >= {:.4g} s, "
                     "or wave.duration = 0 (automatic: {:.4g} s)",
                     c.wave.duration, shear_family(c) ? "l sqrt((k_n + k_t) / (2 m)) of the S wave" : "l sqrt(k/m)",
                     mode_speed_monodisperse(c), needed, last_layer, first_layer, last_layer, last, e,
                     needed, wave_duration(automatic));
}

namespace {

// The contact keys that only make sense together: each combination the law cannot mean is
// refused with the keys to change.
void validate_contact_law(const Config& c) {
  const ContactConfig& k = c.contact;
  const bool hertz = k.model == "hertz";
  if (hertz && !(k.youngs_modulus > 0.0)) {
    throw Error("contact.model = \"hertz\" needs the grains' Young's modulus: set contact.youngs_modulus [Pa] (e.g. 7e10 for "
                "glass or quartz) and contact.poisson_ratio (default 0.25)");
  }
  if (k.tangential == "mindlin" && !hertz) {
    throw Error("contact.tangential = \"mindlin\" is the tangential law of Hertzian spheres: use contact.model = \"hertz\" "
                "(with youngs_modulus and poisson_ratio), or contact.tangential = \"linear\" with tangential_stiffness");
  }
  if (k.tangential == "none" && k.tangential_stiffness > 0.0) {
    throw Error(fmt::format("contact.tangential_stiffness = {:.4g} N/m but contact.tangential = \"none\": set "
                            "contact.tangential = \"linear\" for a tangential spring, or tangential_stiffness = 0",
                            k.tangential_stiffness));
  }
  if (k.tangential == "linear" && !(k.tangential_stiffness > 0.0)) {
    throw Error("contact.tangential = \"linear\" needs a spring: set contact.tangential_stiffness > 0 [N/m], or "
                "contact.tangential = \"none\"");
  }
  if (k.tangential == "mindlin" && k.tangential_stiffness > 0.0) {
    throw Error(fmt::format("contact.tangential_stiffness = {:.4g} N/m with contact.tangential = \"mindlin\": the Mindlin "
                            "stiffness 8 G* sqrt(R* delta) follows from youngs_modulus and poisson_ratio; remove "
                            "tangential_stiffness (or set it to 0), or use tangential = \"linear\"", k.tangential_stiffness));
  }
  if ((k.tangential == "linear" || k.tangential == "mindlin") && !(k.friction > 0.0)) {
    throw Error(fmt::format("contact.tangential = \"{}\" with contact.friction = 0: the spring's Coulomb limit mu F_n is then 0, "
                            "so it never carries a force (while the theory would count its stiffness); set "
                            "contact.friction > 0 (e.g. 0.5), or contact.tangential = \"none\"{}",
                            k.tangential, k.tangential == "linear" ? " and tangential_stiffness = 0" : ""));
  }
  if (!hertz && k.youngs_modulus > 0.0 && k.tangential != "mindlin") {
    throw Error(fmt::format("contact.youngs_modulus = {:.4g} Pa is not used by contact.model = \"linear\" (its stiffness is "
                            "contact.stiffness): set contact.model = \"hertz\", or remove youngs_modulus", k.youngs_modulus));
  }
  if (k.damping > 0.0 && k.restitution < 1.0) {
    throw Error(fmt::format("contact.damping = {:.4g} kg/s and contact.restitution = {:.4g} both set the normal dashpot: keep "
                            "one (damping: a constant coefficient; restitution: the rebound of a head-on collision)",
                            k.damping, k.restitution));
  }
  if (k.rolling_stiffness > 0.0 && !(k.rolling_friction > 0.0)) {
    throw Error("contact.rolling_stiffness > 0 needs contact.rolling_friction > 0 (mu_r: the rolling force stays below "
                "mu_r F_n; with 0 no rolling resistance acts); set rolling_friction, e.g. 0.1, or rolling_stiffness = 0");
  }
  if (!(k.rolling_stiffness > 0.0) && (k.rolling_damping > 0.0 || k.rolling_friction > 0.0)) {
    throw Error("contact.rolling_damping or rolling_friction is set but contact.rolling_stiffness = 0 (no rolling "
                "resistance): set rolling_stiffness > 0 [N/m], or remove the rolling keys");
  }
}

}  // namespace

// wave.pulse, wave.frequency, wave.cycles: a kick has no frequency; a driven pulse needs one that
// the time step resolves (50 steps a period: the midpoint rule of the drive then errs by 1e-3 of
// the displacement) and the samples resolve (4 a period).
void validate_pulse(const Config& c) {
  const WaveConfig& w = c.wave;
  const double cutoff = lattice_cutoff_frequency(c);
  if (w.pulse == "kick") {
    if (w.frequency != 0.0) {
      throw Error(fmt::format("wave.frequency = {} Hz is for a driven pulse, but wave.pulse = \"kick\" (an impulse has no "
                              "frequency); set wave.pulse = \"ricker\" or \"burst\", or remove wave.frequency",
                              shortest(w.frequency)));
    }
    return;
  }
  if (!(w.frequency > 0.0)) {
    throw Error(fmt::format("wave.pulse = \"{}\" needs wave.frequency [Hz] > 0 ({}); e.g. wave.frequency = {:.3g} "
                            "(a quarter of the lattice's cut-off frequency v / (pi d) = {:.4g} Hz)",
                            w.pulse, w.pulse == "ricker" ? "its peak frequency" : "its carrier", 0.25 * cutoff, cutoff));
  }
  if (w.frequency * w.time_step > 0.02) {
    throw Error(fmt::format("wave.frequency = {:.4g} Hz has a period of {:.4g} wave.time_step = {:.4g} s: the drive needs "
                            "at least 50 steps a period; use wave.frequency <= {:.4g} Hz or wave.time_step <= {:.4g} s",
                            w.frequency, 1.0 / (w.frequency * w.time_step), w.time_step, 0.02 / w.time_step, 0.02 / w.frequency));
  }
  if (w.frequency * w.sample_interval > 0.25) {
    throw Error(fmt::format("wave.frequency = {:.4g} Hz is not resolved by wave.sample_interval = {:.4g} s (4 samples a "
                            "period at least); use wave.sample_interval <= {:.4g} s or wave.frequency <= {:.4g} Hz",
                            w.frequency, w.sample_interval, 0.25 / w.frequency, 0.25 / w.sample_interval));
  }
  if (w.duration > 0.0 && w.duration < wave_pulse(c).duration()) {
    throw Error(fmt::format("wave.duration = {:.4g} s ends before the {} pulse does ({:.4g} s); use wave.duration >= {:.4g} s, "
                            "or 0 (automatic)", w.duration, w.pulse, wave_pulse(c).duration(), wave_pulse(c).duration()));
  }
}

namespace {

void validate_random_packing(const Config& c) {
  const PackingConfig& p = c.packing;
  if (p.polydispersity > 0.0)
    throw Error(fmt::format("packing.polydispersity = {} is the lattice's radius spread (in units of delta); a random packing takes "
                            "packing.radius_spread (e.g. radius_spread = 0.1 for radii a0 (1 -/+ 0.1)); remove polydispersity",
                            p.polydispersity));
  if (p.boundary_z != "frozen_layers")
    throw Error(fmt::format("packing.boundary_z = \"{}\": a random packing is held by frozen slabs at both ends of z; use "
                            "boundary_z = \"frozen_layers\" (the default)", p.boundary_z));
  if (p.distribution == "table" && p.radius_spread > 0.0)
    throw Error(fmt::format("packing.radius_spread = {}: with distribution = \"table\" the sizes come from packing.sieve_curve alone; "
                            "remove radius_spread", p.radius_spread));
  if (p.distribution != "table" && !p.sieve_curve.empty())
    throw Error(fmt::format("packing.sieve_curve is set, but distribution = \"{}\"; set distribution = \"table\" to use the curve, "
                            "or remove it", p.distribution));
  if (p.distribution == "uniform" && !(p.radius_spread < 1.0))
    throw Error(fmt::format("packing.radius_spread = {}: uniform radii a0 (1 -/+ radius_spread) need radius_spread < 1, or some radii "
                            "are zero or negative; use e.g. radius_spread = 0.2", p.radius_spread));
  if (p.distribution == "lognormal" && !(p.radius_spread <= 1.0))
    throw Error(fmt::format("packing.radius_spread = {}: a lognormal sigma of ln r above 1 spans more than 150x in radius; use "
                            "radius_spread <= 1 (sands: 0.1 .. 0.5)", p.radius_spread));
  const bool by_pressure = p.target_pressure > 0.0, by_fraction = p.target_volume_fraction > 0.0;
  if (by_pressure == by_fraction)
    throw Error(fmt::format("packing.target_pressure = {} Pa and target_volume_fraction = {}: a random packing needs exactly one of them; "
                            "set e.g. target_pressure = 1e5 (and target_volume_fraction = 0), or target_volume_fraction = 0.66",
                            p.target_pressure, p.target_volume_fraction));
  if (by_fraction && !(p.target_volume_fraction >= 0.5 && p.target_volume_fraction <= 0.74))
    throw Error(fmt::format("packing.target_volume_fraction = {}: a jammed random packing lies between 0.64 (random close packing) and "
                            "about 0.74; use 0.64 .. 0.74 (below 0.64 it is not jammed), or target_pressure", p.target_volume_fraction));
  const double t = layer_spacing(c), d_max = 2.0 * size_distribution(c).largest();
  if (!(t >= 0.25 * d_max))
    throw Error(fmt::format("probe.slab_thickness = {:.4g} m{}: below a quarter of the largest diameter ({:.4g} m) most slabs hold no "
                            "centre, and a sphere's stress would reach beyond the two slabs on either side it is shared with; "
                            "set probe.slab_thickness >= {:.4g} m (or narrow the size distribution)",
                            t, c.probe.slab_thickness > 0.0 ? "" : " (0: the mean diameter)", d_max, 0.25 * d_max));
  if (static_cast<double>(p.nx) * size_distribution(c).mean_diameter() <= 2.5 * d_max ||
      static_cast<double>(p.ny) * size_distribution(c).mean_diameter() <= 2.5 * d_max)
    throw Error(fmt::format("packing.nx = {}, ny = {}: the periodic sides must exceed 2.5 largest diameters ({:.4g} m) for every "
                            "pair to have one nearest image; raise nx and ny", p.nx, p.ny, 2.5 * d_max));
}

}  // namespace

void validate(const Config& c, Purpose purpose) {
  const auto& p = c.packing;
  if (c.analysis.fit_last_layer < c.analysis.fit_first_layer + 2) {
    throw Error(fmt::format("analysis.fit_last_layer = {} must be at least analysis.fit_first_layer + 2 = {} (a speed fit needs "
                            "three layers); raise fit_last_layer or lower fit_first_layer",
                            c.analysis.fit_last_layer, c.analysis.fit_first_layer + 2));
  }
  if (p.half_width() >= p.radius) {
    throw Error(fmt::format("packing.polydispersity = {}: da = polydispersity x delta = {:.6g} m must be smaller than "
                            "radius = {:.6g} m, or some radii are zero or negative; use polydispersity < {:.6g}",
                            p.polydispersity, p.half_width(), p.radius, p.radius / p.overlap()));
  }
  if (p.random()) validate_random_packing(c);
  else if (p.radius_spread > 0.0 || p.target_pressure > 0.0 || p.target_volume_fraction > 0.0 || c.probe.slab_thickness > 0.0 ||
           !p.sieve_curve.empty() || p.copies != 1) {
    throw Error("packing.radius_spread, sieve_curve, target_pressure, target_volume_fraction, copies and probe.slab_thickness describe a random packing; "
                "set packing.kind = \"random\", or remove them (the FCC lattice takes packing.polydispersity and overlap_ratio)");
  }
  if (p.boundary_z == "periodic" && p.layers % 2 != 0) {
    throw Error(fmt::format("packing.layers = {}: boundary_z = \"periodic\" needs an even number of layers; use layers = {}, "
                            "or boundary_z = \"frozen_layers\"", p.layers, p.layers + 1));
  }
  if (c.wave.excited_layer >= p.layers) {
    throw Error(fmt::format("wave.excited_layer = {}: must be below packing.layers = {}; use a layer 0 .. {} (0: the first mobile layer)",
                            c.wave.excited_layer, p.layers, p.layers - 1));
  }
  validate_pulse(c);
  validate_contact_law(c);
  if (source_spins(c) && !contact_law(c).makes_torques())
    throw Error("wave.mode = \"rotation\" spins the excited layer, but this contact law exerts no torque: the spins would not couple "
                "to anything; give the contacts a tangential spring (contact.tangential_stiffness, or tangential = \"mindlin\") "
                "or rolling resistance (contact.rolling_stiffness)");
  // Damping: above the critical damping of a contact, 2 sqrt(k m_red) of the lightest pair, the
  // contacts are overdamped (no wave crosses them) and the explicit step turns unstable.
  if (c.contact.damping > critical_damping(c)) {
    throw Error(fmt::format("contact.damping = {:.4g} kg/s is above the critical damping of a contact, 2 sqrt(k m_red) = {:.4g} kg/s "
                            "({}, m_red = {:.4g} kg of the lightest pair): the contacts would be overdamped; use "
                            "contact.damping <= {:.4g} kg/s, e.g. {:.3g} kg/s (10 % of critical), or 0 (undamped)",
                            c.contact.damping, critical_damping(c), stiffness_summary(c), 0.5 * smallest_mass(c), critical_damping(c),
                            0.1 * critical_damping(c)));
  }
  const double limit = stability_limit(c);
  const WaveConfig& w = c.wave;
  const double wave_safe = safe_time_step(c);
  const std::string wave_safe_why = contact_duration(c) / 50.0 <= 0.5 * limit ? "1/50 of the contact duration" : "half the stability limit";
  const KeySpec& step_spec = *find_spec("wave", "time_step");
  for (const auto& [key, dt] : {std::pair{"wave.time_step", w.time_step}, std::pair{"relaxation.time_step", 10.0 * relaxation_time_step(c)}}) {
    if (dt >= limit) {
      const bool wave = std::string(key) == "wave.time_step";
      const double safe = wave ? wave_safe : 0.09 * limit;
      const std::string damping = c.contact.damping > 0 ? fmt::format(", gamma_n = {:.4g} kg/s", c.contact.damping) : "";
      // No stable step in the plausible range: the material, not the step, is to change.
      const std::string out_of_reach =
          safe < *step_spec.plausible_lo
              ? fmt::format(", below the plausible steps (>= {:.0e} s): use softer contacts (contact.stiffness) or heavier "
                            "spheres (packing.radius, packing.density)", *step_spec.plausible_lo)
              : "";
      throw Error(fmt::format("{} = {:.4g} s is above the stability limit of velocity Verlet ({:.4g} s for {}{} "
                              "and the lightest sphere, m = {:.4g} kg){}; a safe value is {:.3g} s ({}){}",
                              key, wave ? dt : dt / 10.0, limit, stiffness_summary(c), damping, smallest_mass(c),
                              wave ? "" : " (FIRE grows it to 10x)", safe,
                              wave ? wave_safe_why : "9 % of the stability limit", out_of_reach));
    }
  }
  // The run's length: a whole number of steps, 1 .. kMaxWaveSteps.
  const double duration = wave_duration(c);
  const std::string duration_text = w.duration > 0 ? fmt::format("wave.duration = {:.4g} s", duration)
                                                   : fmt::format("wave.duration = 0 (automatic: {:.4g} s)", duration);
  const double steps = step_ratio(c);
  if (!(steps <= kMaxWaveSteps)) {
    throw Error(fmt::format("{} with wave.time_step = {:.4g} s makes {:.4g} steps, more than the {:.0e} a run may take; "
                            "use a shorter wave.duration or a larger wave.time_step (a safe one here: {:.3g} s)",
                            duration_text, w.time_step, steps, kMaxWaveSteps, wave_safe));
  }
  if (wave_steps(c) < 1) {
    throw Error(fmt::format("{} is shorter than half a wave.time_step = {:.4g} s: the run would take no step; use "
                            "wave.duration >= {:.4g} s, or wave.duration = 0 (automatic)",
                            duration_text, w.time_step, w.time_step));
  }
  if (w.sample_interval < w.time_step * (1.0 - 1e-9)) {
    throw Error(fmt::format("wave.sample_interval = {:.4g} s is shorter than wave.time_step = {:.4g} s; use a multiple of the time step, e.g. {:.4g} s",
                            w.sample_interval, w.time_step, 10.0 * w.time_step));
  }
  // Samples fall on steps: the interval is a whole number of steps (the run would round it).
  const double every = sample_ratio(c);
  if (std::abs(every - std::round(every)) > 1e-9 * every) {
    const double below = std::max(1.0, std::floor(every)), above = std::ceil(every);
    throw Error(fmt::format("wave.sample_interval = {:.12g} s is not a whole multiple of wave.time_step = {:.12g} s "
                            "({:.6g} steps); use {:.12g} s or {:.12g} s",
                            w.sample_interval, w.time_step, every, below * w.time_step, above * w.time_step));
  }
  if (every > kMaxWaveSteps || sample_every(c) > wave_steps(c)) {
    const double fix = std::max<std::int64_t>(1, wave_steps(c) / 100) * w.time_step;
    throw Error(fmt::format("wave.sample_interval = {:.4g} s is longer than the run ({}): nothing but t = 0 would be "
                            "recorded; use wave.sample_interval <= {:.4g} s, e.g. {:.4g} s (about 100 samples)",
                            w.sample_interval, duration_text, static_cast<double>(wave_steps(c)) * w.time_step, fix));
  }
  // Sizes: indices, and the memory the run holds (allocated before the first step).
  const std::int64_t particles = particle_count(c);
  if (particles > std::numeric_limits<std::uint32_t>::max()) {
    throw Error(fmt::format("packing.nx x packing.ny x (packing.layers + frozen layers) = {} spheres: more than the "
                            "{} that 32-bit particle indices allow; use fewer spheres (packing.nx, packing.ny, packing.layers)",
                            particles, std::numeric_limits<std::uint32_t>::max()));
  }
  if (const std::size_t memory = physical_memory_bytes(); memory > 0 && run_memory_bytes(c) > memory) {
    const long double recording = recording_bytes_exact(c), spheres = particle_bytes(c);
    std::string fix;
    if (spheres < 0.5L * memory) {
      // a sample interval whose recording (twice) fits in the memory the particles leave, halved
      const long double factor = std::ceil(2.0L * recording / (0.5L * memory - spheres));
      fix = fmt::format("use a longer wave.sample_interval (e.g. {:.4g} s), a shorter wave.duration, or fewer layers",
                        static_cast<double>(factor * sample_every(c)) * w.time_step);
    } else {
      fix = "use fewer spheres (packing.nx, packing.ny, packing.layers)";
    }
    throw Error(fmt::format("the wave run would need about {} of memory ({} spheres: {}; a recording of {} samples x {} "
                            "layers: {}, held twice) but this machine has {}; {}",
                            format_bytes(spheres + 2.0L * recording), particles, format_bytes(spheres), wave_samples(c),
                            c.packing.layers, format_bytes(recording), format_bytes(memory), fix));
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

Config with_assignments(const Config& config, const std::vector<std::string>& assignments, const std::string& default_section,
                        const std::string& origin) {
  if (assignments.empty()) return config;
  toml::table table;
  try {
    table = toml::parse(to_toml(config));
  } catch (const toml::parse_error& e) {
    throw Error(fmt::format("{}: the configuration does not read back ({}); this is a bug", origin, e.description()));
  }
  for (const std::string& a : assignments) {
    const auto eq = a.find('=');
    std::string key = eq == std::string::npos ? a : a.substr(0, eq);
    while (!key.empty() && key.back() == ' ') key.pop_back();
    while (!key.empty() && key.front() == ' ') key.erase(key.begin());
    if (eq == std::string::npos || key.empty()) {
      throw Error(fmt::format("{} \"{}\": give key=value, e.g. --set gate_margin=1.1 or --set analysis.fit_last_layer=120", origin, a));
    }
    const auto dot = key.find('.');
    const std::string section = dot == std::string::npos ? default_section : key.substr(0, dot);
    const std::string name = dot == std::string::npos ? key : key.substr(dot + 1);
    if (!find_spec(section, name)) {
      throw Error(fmt::format("{} \"{}\": unknown key {}{}{}; {} (granwave config lists every key)", origin, a,
                              section, section.empty() ? "" : ".", name, key_suggestion(section, name)));
    }
    toml::table value;
    try {
      value = toml::parse(fmt::format("v = {}", a.substr(eq + 1)));
    } catch (const toml::parse_error& e) {
      throw Error(fmt::format("{} \"{}\": the value is not a TOML value ({}); numbers as 1.1 or 2e-4, strings in double quotes",
                              origin, a, e.description()));
    }
    toml::table* target = section.empty() ? &table : table[section].as_table();
    if (!target) throw Error(fmt::format("{} \"{}\": no section [{}]", origin, a, section));
    target->insert_or_assign(name, *value.get("v"));
  }
  std::ostringstream text;
  text << table;
  return parse_config(text.str(), origin);
}

std::vector<KeyInfo> schema_keys() {
  std::vector<KeyInfo> keys;
  for (const auto& s : schema())
    keys.push_back({s.name(), s.kind == Kind::Integer ? KeyKind::Integer : s.kind == Kind::Real ? KeyKind::Real : KeyKind::Text});
  return keys;
}

namespace {
// A Markdown table cell: a '|' would end it.
std::string markdown_cell(const std::string& text) {
  std::string out;
  for (const char ch : text) out += ch == '|' ? std::string("\\|") : std::string(1, ch);
  return out;
}
}  // namespace

std::string config_reference() {
  Config defaults;
  std::string out = "| key | type | unit | default | allowed | plausible | meaning |\n|---|---|---|---|---|---|---|\n";
  for (const auto& s : schema()) {
    std::string type, value;
    switch (s.kind) {
      case Kind::Text: type = "string"; value = fmt::format("\"{}\"", s.text(defaults)); break;
      case Kind::Integer: type = "integer"; value = fmt::format("{}", s.get_integer(defaults)); break;
      case Kind::Real: type = "number"; value = fmt::format("{}", s.real(defaults)); break;
    }
    std::string plausible = s.plausible().empty() ? "-" : s.plausible();
    if (s.kind == Kind::Integer) plausible = "(allowed)";
    out += fmt::format("| `{}` | {} | {} | {} | {} | {} | {} |\n", s.name(), type, s.unit.empty() ? "-" : markdown_cell(s.unit), markdown_cell(value),
                       s.range().empty() ? "any" : markdown_cell(s.range()), markdown_cell(plausible), markdown_cell(s.meaning));
  }
  return out;
}

}  // namespace granwave
