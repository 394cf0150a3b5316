#include "granwave/packing/packing_import.hpp"

#include <algorithm>
#include <array>
#include <cctype>
#include <charconv>
#include <cmath>
#include <cstring>
#include <fmt/format.h>
#include <fstream>
#include <numeric>
#include <optional>
#include <sstream>
#include <string_view>
#include <vector>

#include "granwave/core/error.hpp"
#include "granwave/io/config.hpp"
#include "granwave/packing/fcc_lattice.hpp"
#include "granwave/packing/packing_file.hpp"

namespace granwave {

namespace {

constexpr char kHdf5Signature[8] = {'\x89', 'H', 'D', 'F', '\r', '\n', '\x1a', '\n'};
// A sphere farther than this fraction of the layer spacing from every layer of the case is refused.
constexpr double kLayerTolerance = 0.25;
// LAMMPS data: the header keywords granwave reads, and the sections it reads or skips.
const std::vector<std::string> kSkippedSections = {"Molecules", "Masses", "Pair Coeffs", "PairIJ Coeffs"};
const std::vector<std::string> kRefusedSections = {"Bonds", "Angles", "Dihedrals", "Impropers", "Ellipsoids", "Lines",
                                                   "Triangles", "Bodies", "Bond Coeffs", "Angle Coeffs",
                                                   "Dihedral Coeffs", "Improper Coeffs", "BondBond Coeffs",
                                                   "BondAngle Coeffs", "MiddleBondTorsion Coeffs", "EndBondTorsion Coeffs",
                                                   "AngleTorsion Coeffs", "AngleAngleTorsion Coeffs",
                                                   "BondBond13 Coeffs", "AngleAngle Coeffs"};

std::string_view trim(std::string_view s) {
  const auto b = s.find_first_not_of(" \t\r\n");
  if (b == std::string_view::npos) return {};
  const auto e = s.find_last_not_of(" \t\r\n");
  return s.substr(b, e - b + 1);
}

// The text of a line before its comment, and the comment (after '#'), both trimmed.
std::pair<std::string_view, std::string_view> split_comment(std::string_view line) {
  const auto hash = line.find('#');
  if (hash == std::string_view::npos) return {trim(line), {}};
  return {trim(line.substr(0, hash)), trim(line.substr(hash + 1))};
}

std::vector<std::string_view> words(std::string_view s) {
  std::vector<std::string_view> out;
  std::size_t i = 0;
  while (i < s.size()) {
    while (i < s.size() && (s[i] == ' ' || s[i] == '\t' || s[i] == '\r')) ++i;
    const std::size_t b = i;
    while (i < s.size() && !(s[i] == ' ' || s[i] == '\t' || s[i] == '\r')) ++i;
    if (i > b) out.push_back(s.substr(b, i - b));
  }
  return out;
}

std::optional<double> to_double(std::string_view w) {
  if (!w.empty() && w[0] == '+') w.remove_prefix(1);
  double v = 0.0;
  const auto [end, ec] = std::from_chars(w.data(), w.data() + w.size(), v);
  if (ec != std::errc() || end != w.data() + w.size() || !std::isfinite(v)) return std::nullopt;
  return v;
}

std::optional<long long> to_integer(std::string_view w) {
  if (!w.empty() && w[0] == '+') w.remove_prefix(1);
  long long v = 0;
  const auto [end, ec] = std::from_chars(w.data(), w.data() + w.size(), v);
  if (ec != std::errc() || end != w.data() + w.size()) return std::nullopt;
  return v;
}

std::vector<std::string_view> lines_of(const std::string& text) {
  std::vector<std::string_view> lines;
  std::string_view all(text);
  std::size_t start = 0;
  while (start <= all.size()) {
    const auto nl = all.find('\n', start);
    if (nl == std::string_view::npos) {
      if (start < all.size()) lines.push_back(all.substr(start));
      break;
    }
    lines.push_back(all.substr(start, nl - start));
    start = nl + 1;
  }
  return lines;
}

// One sphere as read, with where it was read.
struct Read {
  Vec3 x;
  double radius = 0.0;
  int frozen = -1;  // -1: not given (the layer decides)
  std::size_t line = 0;
  long long id = 0;  // LAMMPS atom ID (0 in tables)
};

// Reads the file as text for the importers.
std::string read_text(const std::filesystem::path& file) {
  std::ifstream in(file, std::ios::binary);
  if (!in) {
    throw Error(fmt::format("--packing {}: cannot be opened ({}); give an existing packing file: a granwave packing.h5, "
                            "a LAMMPS data file (atom_style sphere) or a table x y z r [frozen]",
                            file.string(), std::strerror(errno)));
  }
  std::stringstream text;
  text << in.rdbuf();
  return text.str();
}

// "is 1000 times the case's": a hint when a scale is off by a power of ten or more.
std::string unit_hint(double ratio) {
  if (!(ratio > 0.0) || std::abs(std::log10(ratio)) < 1.0) return "";
  return fmt::format(" (the file's values are {:.4g} times the case's: the file carries no units and granwave reads it as "
                     "SI, m and kg/m^3; convert it, e.g. a file in mm: divide lengths by 1000; in g/cm^3: multiply "
                     "densities by 1000)", ratio);
}

class Importer {
 public:
  Importer(const Config& config, std::string label) : config_(config), label_(std::move(label)) {
    spec_ = lattice_spec(config.packing);
    box_ = fcc_square_layers_box(spec_);
  }

  [[noreturn]] void fail(std::size_t line, const std::string& what) const {
    if (line > 0) throw Error(fmt::format("{}: line {}: {}", label_, line, what));
    throw Error(fmt::format("{}: {}", label_, what));
  }

  const Box& box() const { return box_; }
  const LatticeSpec& spec() const { return spec_; }

  // Who a sphere is in messages: "atom 12 (line 40)" or "line 40".
  static std::string who(const Read& r) {
    return r.id > 0 ? fmt::format("atom {} (line {})", r.id, r.line) : fmt::format("the sphere of line {}", r.line);
  }

  // The packing of the spheres read: layers by z, frozen flags, masses from the case's density.
  Packing assemble(const std::vector<Read>& spheres) const {
    const PackingConfig& c = config_.packing;
    const double a0 = c.radius, d = spec_.layer_spacing();
    const int first = spec_.first_layer(), last = spec_.last_layer();
    const std::size_t per_layer = static_cast<std::size_t>(c.nx) * static_cast<std::size_t>(c.ny);
    const std::size_t layers_total = static_cast<std::size_t>(last - first + 1);
    if (spheres.empty()) fail(0, "holds no spheres; is this a packing file?");
    // the scale first: a file in other units fails every later check for that reason
    {
      std::vector<double> r;
      r.reserve(spheres.size());
      for (const auto& s : spheres) r.push_back(s.radius);
      std::nth_element(r.begin(), r.begin() + r.size() / 2, r.end());
      const double median = r[r.size() / 2];
      if (std::abs(std::log10(median / a0)) >= 0.5) {
        fail(0, fmt::format("the median radius is {:.6g} m, but the case has packing.radius = {:.6g} m{}; or give the case "
                            "of this packing", median, a0, unit_hint(median / a0)));
      }
    }
    if (spheres.size() != per_layer * layers_total) {
      fail(0, fmt::format("holds {} spheres, but the case has nx x ny = {} x {} spheres in each of its {} layers ({} .. {}{}) "
                          "= {}; is this the packing of this case (packing.nx, ny, layers, boundary_z)?",
                          spheres.size(), c.nx, c.ny, layers_total, first, last,
                          spec_.boundary_layers() ? ", the frozen boundary layers -1 and packing.layers included" : "",
                          per_layer * layers_total));
    }
    Packing packing;
    packing.layers = c.layers;
    packing.layer_spacing = d;
    packing.density = c.density;
    packing.box = box_;
    std::vector<std::vector<std::size_t>> members(layers_total);
    std::vector<int> layer_of(spheres.size());
    for (std::size_t i = 0; i < spheres.size(); ++i) {
      const Read& s = spheres[i];
      if (s.radius > a0 * 1.5 || s.radius < a0 * 0.5) {
        fail(s.line, fmt::format("{} has radius {:.17g} m, far from the case's packing.radius = {:.6g} m (and its "
                                 "polydispersity da = {:.6g} m); is this the packing of this case?",
                                 who(s), s.radius, a0, c.half_width()));
      }
      const double coordinate = s.x.z / d - 0.5;  // layer k at z = (k + 1/2) d
      if (!(coordinate > first - 1.0 && coordinate < last + 1.0)) {
        fail(s.line, fmt::format("{} at z = {:.17g} m is outside the case's layers {} .. {} (z = {:.6g} .. {:.6g} m, layer spacing "
                                 "{:.6g} m){}; is this the packing of this case (packing.layers, radius, boundary_z)?",
                                 who(s), s.x.z, first, last, spec_.layer_height(first), spec_.layer_height(last), d,
                                 unit_hint(std::abs(s.x.z) / spec_.layer_height(last))));
      }
      long long k = std::llround(coordinate);
      const double off = coordinate - static_cast<double>(k);
      if (std::abs(off) > kLayerTolerance) {
        const long long below = static_cast<long long>(std::floor(coordinate));
        fail(s.line, fmt::format("{} at z = {:.17g} m is between layers {} and {} of the case (layer k at z = (k + 1/2) d, "
                                 "layer spacing d = (2 a0 - delta)/sqrt(2) = {:.6g} m; it is {:.3f} d from the nearest, at "
                                 "most {} d is accepted); is this the packing of this case (packing.radius, overlap_ratio)?",
                                 who(s), s.x.z, below, below + 1, d, std::abs(off), kLayerTolerance));
      }
      if (spec_.periodic_z) k = ((k % spec_.nz) + spec_.nz) % spec_.nz;
      if (k < first || k > last) {
        fail(s.line, fmt::format("{} at z = {:.17g} m is at layer {}, outside the case's layers {} .. {} (z = {:.6g} .. {:.6g} m, "
                                 "layer spacing {:.6g} m); is this the packing of this case (packing.layers, boundary_z)?",
                                 who(s), s.x.z, k, first, last, spec_.layer_height(first), spec_.layer_height(last), d));
      }
      const bool boundary = k < 0 || k >= c.layers;
      if (s.frozen >= 0 && (s.frozen == 1) != boundary) {
        fail(s.line, boundary
                         ? fmt::format("frozen = 0, but {} is in the boundary layer {}, which the case (boundary_z = "
                                       "\"{}\") holds frozen; set frozen to 1 there, or leave the column out (granwave "
                                       "then freezes the boundary layers)", who(s), k, c.boundary_z)
                         : fmt::format("frozen = 1, but {} is in the mobile layer {} of the case; only the boundary layers "
                                       "-1 and packing.layers are frozen; set frozen to 0 there, or leave the column out",
                                       who(s), k));
      }
      for (int a = 0; a < 2; ++a) {
        const double x = s.x[a];
        if (x < box_.lo[a] - a0 || x > box_.hi[a] + a0) {
          fail(s.line, fmt::format("{} has {} = {:.17g} m, outside the case's box along {} ({:.6g} .. {:.6g} m = nx l, "
                                   "l = 2 a0 - delta){}; is this the packing of this case?",
                                   who(s), "xyz"[a], x, "xyz"[a], box_.lo[a], box_.hi[a],
                                   unit_hint(std::abs(x) / box_.hi[a])));
        }
      }
      layer_of[i] = static_cast<int>(k);
      members[static_cast<std::size_t>(k - first)].push_back(i);
    }
    for (int k = first; k <= last; ++k) {
      const auto& m = members[static_cast<std::size_t>(k - first)];
      if (m.size() == per_layer) continue;
      std::string list;
      for (std::size_t j = 0; j < std::min<std::size_t>(m.size(), 4); ++j)
        list += (j ? ", " : "") + who(spheres[m[j]]);
      fail(0, fmt::format("layer {} (z = {:.6g} m) holds {} spheres{}{}, but the case has nx x ny = {} x {} = {} in every layer; "
                          "is this the packing of this case? (each sphere is put in the layer nearest its z)",
                          k, spec_.layer_height(k), m.size(), m.empty() ? "" : ": ", list + (m.size() > 4 ? ", ..." : ""),
                          c.nx, c.ny, per_layer));
    }
    packing.particles.reserve(spheres.size());
    for (std::size_t i = 0; i < spheres.size(); ++i) {
      const int k = layer_of[i];
      packing.particles.add(spheres[i].x, spheres[i].radius, c.density, k, k < 0 || k >= c.layers);
    }
    validate_packing(packing, config_, label_,
                     "is this the packing of this case? (the file is checked like a granwave packing file against the case)");
    return packing;
  }

 private:
  const Config& config_;
  std::string label_;
  LatticeSpec spec_;
  Box box_;
};

Packing read_table(const std::string& text, const Config& config, const std::string& label) {
  Importer importer(config, label);
  std::vector<Read> spheres;
  std::size_t columns = 0, columns_line = 0;
  const auto lines = lines_of(text);
  for (std::size_t n = 0; n < lines.size(); ++n) {
    const std::size_t line = n + 1;
    const auto [body, comment] = split_comment(lines[n]);
    if (body.empty()) continue;
    const auto w = words(body);
    if (w.size() != 4 && w.size() != 5) {
      importer.fail(line, fmt::format("{} columns, expected x y z r [frozen] (positions and radius in m, frozen 0 or 1)", w.size()));
    }
    if (columns == 0) {
      columns = w.size(), columns_line = line;
    } else if (w.size() != columns) {
      importer.fail(line, fmt::format("{} columns, but line {} has {}: give the frozen column on every line or on none",
                                      w.size(), columns_line, columns));
    }
    Read r;
    r.line = line;
    const char* names[5] = {"x", "y", "z", "r", "frozen"};
    double v[5] = {};
    for (std::size_t c = 0; c < w.size(); ++c) {
      const auto value = to_double(w[c]);
      if (!value) {
        importer.fail(line, fmt::format("column {} ({}) is '{}', not a finite number", c + 1, names[c], w[c]));
      }
      v[c] = *value;
    }
    if (!(v[3] > 0.0)) {
      importer.fail(line, fmt::format("column 4 (r) is {}: a radius must be positive (the columns are x y z r [frozen], r the "
                                      "radius in m, not the diameter)", v[3]));
    }
    if (w.size() == 5) {
      if (v[4] != 0.0 && v[4] != 1.0) importer.fail(line, fmt::format("column 5 (frozen) is '{}': give 0 (mobile) or 1 (frozen)", w[4]));
      r.frozen = static_cast<int>(v[4]);
    }
    r.x = {v[0], v[1], v[2]};
    r.radius = v[3];
    spheres.push_back(r);
  }
  return importer.assemble(spheres);
}

bool is_section(std::string_view body, std::string* name) {
  static const std::vector<std::string> known = [] {
    std::vector<std::string> all = {"Atoms", "Velocities"};
    all.insert(all.end(), kSkippedSections.begin(), kSkippedSections.end());
    all.insert(all.end(), kRefusedSections.begin(), kRefusedSections.end());
    return all;
  }();
  for (const auto& k : known)
    if (body == k) {
      *name = k;
      return true;
    }
  // an unknown section: a word starting with a capital letter and no number
  if (!body.empty() && std::isupper(static_cast<unsigned char>(body[0])) && !to_double(words(body)[0])) {
    *name = std::string(body);
    return true;
  }
  return false;
}

Packing read_lammps(const std::string& text, const Config& config, const std::string& label) {
  Importer importer(config, label);
  const auto lines = lines_of(text);
  const Box& box = importer.box();
  long long atoms = -1;
  std::size_t atoms_line = 0;
  std::optional<std::array<double, 2>> extent[3];
  std::size_t extent_line[3] = {0, 0, 0};
  std::size_t n = 1;  // line 1 is the title (LAMMPS skips it)
  // header
  for (; n < lines.size(); ++n) {
    const auto [body, comment] = split_comment(lines[n]);
    if (body.empty()) continue;
    std::string section;
    if (is_section(body, &section)) break;
    const auto w = words(body);
    const std::size_t line = n + 1;
    auto ends_with = [&](std::initializer_list<const char*> keys) {
      if (w.size() < keys.size() + 1) return false;
      std::size_t i = w.size() - keys.size();
      for (const char* k : keys)
        if (w[i++] != k) return false;
      return true;
    };
    if (ends_with({"atoms"}) && w.size() == 2) {
      const auto v = to_integer(w[0]);
      if (!v || *v <= 0) importer.fail(line, fmt::format("'{}': the atom count must be a positive whole number", body));
      atoms = *v, atoms_line = line;
    } else if (ends_with({"xy", "xz", "yz"})) {
      importer.fail(line, "a triclinic box (xy xz yz); granwave's box is orthogonal: write the data file of an orthogonal box");
    } else if (ends_with({"xlo", "xhi"}) || ends_with({"ylo", "yhi"}) || ends_with({"zlo", "zhi"})) {
      const int a = w[w.size() - 2][0] - 'x';
      const auto lo = to_double(w[0]), hi = to_double(w[1]);
      if (w.size() != 4 || !lo || !hi) importer.fail(line, fmt::format("'{}': expected two numbers, then {}", body, w[w.size() - 2]));
      extent[a] = std::array<double, 2>{*lo, *hi};
      extent_line[a] = line;
    } else if (w.size() >= 2 && to_integer(w[0])) {
      // other counts (atom types, bonds, ...): fine when there are none of a kind granwave lacks
      const std::string key(trim(body.substr(w[0].size())));
      if (key != "atom types" && *to_integer(w[0]) != 0) {
        importer.fail(line, fmt::format("'{}': granwave reads spheres only (atom_style sphere, no bonds, angles, ...); "
                                        "write the data file without them", body));
      }
    } else {
      importer.fail(line, fmt::format("'{}' is not a header line granwave knows (N atoms, N atom types, xlo xhi, ylo yhi, "
                                      "zlo zhi) nor a section (Atoms, Velocities, Molecules, Masses)", body));
    }
  }
  if (atoms < 0) importer.fail(0, "no 'N atoms' line in the header: is this a LAMMPS data file?");
  for (int a = 0; a < 3; ++a) {
    const char axis = "xyz"[a];
    if (!extent[a]) importer.fail(0, fmt::format("no '{}lo {}hi' line in the header; give the box", axis, axis));
    const double length = box.hi[a] - box.lo[a];
    const auto [lo, hi] = *extent[a];
    if (std::abs(lo - box.lo[a]) > 1e-9 * length || std::abs(hi - box.hi[a]) > 1e-9 * length) {
      importer.fail(extent_line[a],
                    fmt::format("{}lo {}hi = {:.17g} {:.17g} m, but the case's box along {} is {:.17g} .. {:.17g} m ({}){}; is "
                                "this the packing of this case (packing.nx, ny, layers, radius, overlap_ratio, boundary_z)?",
                                axis, axis, lo, hi, axis, box.lo[a], box.hi[a],
                                a < 2 ? fmt::format("n{} l, l = 2 a0 - delta", axis)
                                      : "half a layer spacing beyond the first and last layer",
                                unit_hint((hi - lo) / length)));
    }
  }
  // sections
  std::vector<Read> spheres;
  std::size_t atoms_section = 0;
  while (n < lines.size()) {
    const auto [body, comment] = split_comment(lines[n]);
    const std::size_t header_line = n + 1;
    ++n;
    if (body.empty()) continue;
    std::string section;
    if (!is_section(body, &section)) importer.fail(header_line, fmt::format("'{}': expected a section name (Atoms, Velocities, ...)", body));
    if (std::find(kRefusedSections.begin(), kRefusedSections.end(), section) != kRefusedSections.end()) {
      importer.fail(header_line, fmt::format("section {}: granwave reads spheres only (atom_style sphere); write the data file "
                                             "without it", section));
    }
    const bool known = section == "Atoms" || section == "Velocities" ||
                       std::find(kSkippedSections.begin(), kSkippedSections.end(), section) != kSkippedSections.end();
    if (!known) {
      importer.fail(header_line, fmt::format("unknown section '{}'; granwave reads Atoms (atom_style sphere) and Velocities, and "
                                             "skips Molecules, Masses, Pair Coeffs and PairIJ Coeffs", section));
    }
    if (section == "Atoms" && !comment.empty() && comment != "sphere") {
      importer.fail(header_line, fmt::format("Atoms # {}: granwave reads atom_style sphere (atom-ID atom-type diameter density "
                                             "x y z [ix iy iz]); write the data file with atom_style sphere", comment));
    }
    if (section == "Atoms") atoms_section = header_line;
    // the section's lines: up to the next line that is not a row of numbers
    for (; n < lines.size(); ++n) {
      const auto [row, row_comment] = split_comment(lines[n]);
      if (row.empty()) continue;
      const auto w = words(row);
      if (!to_double(w[0]) && !to_integer(w[0])) break;
      const std::size_t line = n + 1;
      if (section == "Atoms") {
        if (w.size() != 7 && w.size() != 10) {
          importer.fail(line, fmt::format("{} columns, expected atom_style sphere: atom-ID atom-type diameter density x y z "
                                          "[ix iy iz]", w.size()));
        }
        Read r;
        r.line = line;
        const auto id = to_integer(w[0]);
        if (!id || *id <= 0) importer.fail(line, fmt::format("column 1 (atom-ID) is '{}', not a positive whole number", w[0]));
        if (!to_integer(w[1])) importer.fail(line, fmt::format("column 2 (atom-type) is '{}', not a whole number", w[1]));
        r.id = *id;
        const char* names[7] = {"atom-ID", "atom-type", "diameter", "density", "x", "y", "z"};
        double v[7] = {};
        for (int c = 2; c < 7; ++c) {
          const auto value = to_double(w[c]);
          if (!value) importer.fail(line, fmt::format("column {} ({}) of atom {} is '{}', not a finite number", c + 1, names[c], r.id, w[c]));
          v[c] = *value;
        }
        for (std::size_t c = 7; c < w.size(); ++c)
          if (!to_integer(w[c])) importer.fail(line, fmt::format("column {} (image flag) of atom {} is '{}', not a whole number", c + 1, r.id, w[c]));
        if (!(v[2] > 0.0)) {
          importer.fail(line, fmt::format("column 3 (diameter) of atom {} is {}: a diameter must be positive", r.id, v[2]));
        }
        const double rho = config.packing.density;
        if (std::abs(v[3] - rho) > 1e-9 * rho) {
          importer.fail(line, fmt::format("column 4 (density) of atom {} is {:.17g}, but the case has packing.density = {:.17g} "
                                          "kg/m^3 (one density for all grains){}; give the case's density in the file or the "
                                          "file's in the case", r.id, v[3], rho, unit_hint(v[3] / rho)));
        }
        r.radius = 0.5 * v[2];
        r.x = {v[4], v[5], v[6]};
        spheres.push_back(r);
      } else if (section == "Velocities") {
        if (w.size() != 7) {
          importer.fail(line, fmt::format("{} columns in Velocities, expected atom_style sphere: atom-ID vx vy vz wx wy wz", w.size()));
        }
        for (int c = 1; c < 7; ++c) {
          const auto value = to_double(w[c]);
          if (!value || *value != 0.0) {
            importer.fail(line, fmt::format("atom {} has a velocity '{}' (column {}): granwave starts a wave run from a packing "
                                            "at rest (the kick is the case's [wave] section); remove the Velocities section "
                                            "or set it to zero", w[0], w[c], c + 1));
          }
        }
      }
    }
  }
  if (atoms_section == 0) importer.fail(0, "no Atoms section; give the spheres in 'Atoms # sphere'");
  if (static_cast<long long>(spheres.size()) != atoms) {
    importer.fail(atoms_section, fmt::format("the Atoms section has {} lines, but the header (line {}) says {} atoms", spheres.size(),
                                             atoms_line, atoms));
  }
  std::stable_sort(spheres.begin(), spheres.end(), [](const Read& a, const Read& b) { return a.id < b.id; });
  for (std::size_t i = 1; i < spheres.size(); ++i)
    if (spheres[i].id == spheres[i - 1].id) {
      importer.fail(spheres[i].line, fmt::format("atom-ID {} is given twice (also on line {}); atom IDs must be unique",
                                                 spheres[i].id, spheres[i - 1].line));
    }
  return importer.assemble(spheres);
}

// The label of messages: "FILE (LAMMPS data file (atom_style sphere), read as SI units: m, kg/m^3)".
std::string label_of(const std::string& name, PackingFormat format) {
  return fmt::format("--packing {} ({}, read as SI units: m, kg/m^3)", name, packing_format_name(format));
}

}  // namespace

std::string packing_format_name(PackingFormat format) {
  switch (format) {
    case PackingFormat::Granwave: return "granwave packing (HDF5)";
    case PackingFormat::LammpsData: return "LAMMPS data file (atom_style sphere)";
    case PackingFormat::Table: return "table x y z r [frozen]";
  }
  return "?";
}

bool has_hdf5_signature(const std::filesystem::path& file) {
  std::ifstream in(file, std::ios::binary);
  char head[8] = {};
  in.read(head, 8);
  return in.gcount() == 8 && std::memcmp(head, kHdf5Signature, 8) == 0;
}

PackingFormat detect_packing_format(const std::filesystem::path& file) {
  const std::string ext = file.extension().string();
  if (ext == ".h5" || ext == ".hdf5") return PackingFormat::Granwave;
  std::error_code ec;
  if (!std::filesystem::is_regular_file(file, ec)) return PackingFormat::Granwave;  // load_packing names the problem and the fix
  std::ifstream in(file, std::ios::binary);
  if (!in) return PackingFormat::Granwave;
  std::string head(std::size_t{1} << 16, '\0');
  in.read(head.data(), static_cast<std::streamsize>(head.size()));
  head.resize(static_cast<std::size_t>(in.gcount()));
  if (head.size() >= 8 && std::memcmp(head.data(), kHdf5Signature, 8) == 0) return PackingFormat::Granwave;
  // binary (a PNG, ...): not a text format; the HDF5 reader says what it is
  if (head.find('\0') != std::string::npos) return PackingFormat::Granwave;
  const auto lines = lines_of(head);
  // LAMMPS: a header line "N atoms" after the title, before the first section
  for (std::size_t n = 1; n < lines.size(); ++n) {
    const auto [body, comment] = split_comment(lines[n]);
    if (body.empty()) continue;
    const auto w = words(body);
    if (w.size() == 2 && w[1] == "atoms" && to_integer(w[0])) return PackingFormat::LammpsData;
    std::string section;
    if (is_section(body, &section)) break;
  }
  // a table: its first line that is not a comment is a row of numbers
  for (const auto& line : lines) {
    const auto [body, comment] = split_comment(line);
    if (body.empty()) continue;
    const auto w = words(body);
    const bool numbers = std::all_of(w.begin(), w.end(), [](std::string_view x) { return to_double(x).has_value(); });
    return numbers ? PackingFormat::Table : PackingFormat::Granwave;  // anything else: the HDF5 reader explains
  }
  return PackingFormat::Table;  // empty or only comments: the table reader says it holds no spheres
}

Packing import_packing_text(const std::string& text, PackingFormat format, const Config& config, const std::string& name) {
  const std::string label = label_of(name, format);
  if (config.packing.random())
    throw Error(fmt::format("{}: the case has packing.kind = \"random\", whose packing granwave makes itself (compression, slabs); "
                            "a foreign packing is read into the FCC lattice's layers only: run this case without --packing, or "
                            "give it packing.kind = \"fcc\" and the lattice's nx, ny, layers", label));
  if (format == PackingFormat::LammpsData) return read_lammps(text, config, label);
  if (format == PackingFormat::Table) return read_table(text, config, label);
  throw Error(fmt::format("{}: import_packing_text reads LAMMPS data files and tables only", label));
}

Packing import_packing(const std::filesystem::path& file, const Config& config) {
  const PackingFormat format = detect_packing_format(file);
  return import_packing_text(read_text(file), format, config, file.string());
}

std::string lammps_data_text(const Packing& packing, const std::string& title) {
  const auto& p = packing.particles;
  const Box& b = packing.box;
  std::string out;
  out.reserve(120 * p.size() + 1024);
  auto put = [&](const std::string& s) { out += s; };
  put(title + "\n\n");
  put(fmt::format("{} atoms\n2 atom types\n\n", p.size()));
  put(fmt::format("{:.17g} {:.17g} xlo xhi\n{:.17g} {:.17g} ylo yhi\n{:.17g} {:.17g} zlo zhi\n\n", b.lo.x, b.hi.x, b.lo.y, b.hi.y,
                  b.lo.z, b.hi.z));
  put("Atoms # sphere\n\n");
  for (std::size_t i = 0; i < p.size(); ++i) {
    put(fmt::format("{} {} {:.17g} {:.17g} {:.17g} {:.17g} {:.17g}\n", i + 1, p.frozen[i] ? 2 : 1, 2.0 * p.radius[i],
                    packing.density, p.position[i].x, p.position[i].y, p.position[i].z));
  }
  put("\nMolecules\n\n");
  for (std::size_t i = 0; i < p.size(); ++i) put(fmt::format("{} {}\n", i + 1, p.layer[i] + 2));
  return out;
}

}  // namespace granwave
