#include "granwave/io/file_schema.hpp"

#include <algorithm>
#include <fmt/format.h>
#include <map>

#include "granwave/core/error.hpp"

namespace granwave::schema {

namespace {

using T = Type;

Entry attr(const std::string& path, Type type) {
  // "name" is a root attribute, "group/name" an attribute of /group
  const auto slash = path.rfind('/');
  std::string full = "/";
  if (slash == std::string::npos) {
    full += '@';
    full += path;
  } else {
    full += path.substr(0, slash);
    full += '@';
    full += path.substr(slash + 1);
  }
  return {full, Kind::Attribute, type, 0};
}
Entry data(const std::string& path, Type type, int rank) { return {"/" + path, Kind::Dataset, type, rank}; }
Entry group(const std::string& path) { return {"/" + path, Kind::Group}; }

// Root attributes of every format.
std::vector<Entry> common() {
  return {attr("format", T::String), attr("format_version", T::Int64), attr("granwave_version", T::String),
          attr("checksum", T::String)};
}

std::vector<Entry> packing() {
  auto e = common();
  e.insert(e.end(), {
      attr("config", T::String), attr("layers", T::Int64), attr("layer_spacing", T::Float64),
      attr("density", T::Float64), attr("stiffness", T::Float64), attr("relaxed", T::Int64),
      attr("relaxation_steps", T::Int64), attr("residual_ratio", T::Float64), attr("kinetic_ratio", T::Float64),
      attr("coordination_number", T::Float64),
      data("position", T::Float64, 2), data("radius", T::Float64, 1), data("layer", T::Int32, 1),
      data("frozen", T::UInt8, 1),
      group("box"), data("box/lo", T::Float64, 1), data("box/hi", T::Float64, 1), data("box/periodic", T::UInt8, 1),
  });
  return e;
}

std::vector<Entry> results() {
  auto e = common();
  for (const char* s : {"name", "config", "packing_file"}) e.push_back(attr(s, T::String));
  for (const char* s : {"seed", "excited_layer", "steps", "layers", "mpi_ranks"}) e.push_back(attr(s, T::Int64));
  for (const char* s : {"polydispersity", "radius", "overlap", "density", "stiffness", "tangential_stiffness", "velocity", "time_step",
                        "sample_interval", "layer_spacing", "sigma_zz0", "coordination_number", "elastic_energy0",
                        "injected_energy", "stepping_seconds", "output_seconds", "communication_seconds"})
    e.push_back(attr(s, T::Float64));
  e.insert(e.end(), {
      data("time", T::Float64, 1), data("layer_z", T::Float64, 1), data("sigma_zz", T::Float64, 2),
      data("sigma_zz_scaled", T::Float64, 2), data("stress", T::Float64, 4), data("layer_velocity", T::Float64, 3),
      data("layer_contacts", T::Float64, 2),
      group("energy"), data("energy/kinetic", T::Float64, 1), data("energy/elastic", T::Float64, 1),
      group("equilibrium"), data("equilibrium/stress", T::Float64, 2), data("equilibrium/layer_stress", T::Float64, 3),
      group("contacts"), data("contacts/branch", T::Float64, 2), data("contacts/weight", T::Float64, 1),
      attr("contacts/stiffness", T::Float64), attr("contacts/volume", T::Float64), attr("contacts/mass", T::Float64),
      data("contacts/normal_stiffness", T::Float64, 1), data("contacts/tangential_stiffness", T::Float64, 1),
      data("contacts/first", T::Int32, 1), data("contacts/second", T::Int32, 1), data("contacts/force", T::Float64, 1),
      data("contacts/arm_first", T::Float64, 1), data("contacts/arm_second", T::Float64, 1),
      data("contacts/frozen", T::UInt8, 1),
      attr("contact_law", T::String),
  });
  return e;
}

std::vector<Entry> analysis() {
  auto e = common();
  for (const char* s : {"name", "results_file", "results_checksum"}) e.push_back(attr(s, T::String));
  for (const char* s : {"layers", "samples", "excited_layer"}) e.push_back(attr(s, T::Int64));
  for (const char* s : {"sample_interval", "layer_spacing"}) e.push_back(attr(s, T::Float64));
  e.push_back(group("settings"));
  for (const char* s : {"peak_fraction", "prominence_fraction", "threshold_fraction", "noise_fraction", "noise_floor",
                        "jump_factor", "reflection_margin", "noise_multiple", "track_tolerance_steps",
                        "track_min_height_ratio", "lobe_threshold_fraction", "gate_margin", "front_fraction", "attenuation_window", "cutoff_db"})
    e.push_back(attr(std::string("settings/") + s, T::Float64));
  for (const char* s : {"fit_first", "fit_last", "noise_min_layers", "time_window", "dispersion_before_reflection",
                        "time_padding", "space_window", "reference_layer", "track_max_gap", "lobe_fit_first",
                        "lobe_fit_last"})
    e.push_back(attr(std::string("settings/") + s, T::Int64));
  for (const char* s : {"layer_z", "rest_sigma_zz", "distance", "t_reflect"}) e.push_back(data(s, T::Float64, 1));
  e.insert(e.end(), {group("picks"), attr("picks/noise_level", T::Float64), attr("picks/noise_floor", T::Float64)});
  for (const char* s : {"gated_picks", "reference_layer", "not_reached", "lost"})
    e.push_back(attr(std::string("picks/") + s, T::Int64));
  for (const char* s : {"peak_time", "peak_height", "threshold_time", "precursor_time", "precursor_height",
                        "max_compression", "noise_floor", "earliest", "main_lobe_time", "main_lobe_height",
                        "lobe_threshold_time", "front_time"})
    e.push_back(data(std::string("picks/") + s, T::Float64, 1));
  for (const char* s : {"peak_found", "threshold_found", "precursor_found", "main_lobe_status"})
    e.push_back(data(std::string("picks/") + s, T::UInt8, 1));
  e.insert(e.end(), {group("speed"), data("speed/fit_layers", T::Int32, 1)});
  for (const std::string fit : {"peak", "threshold", "precursor", "main_lobe", "front", "lobe_threshold"}) {
    const std::string g = "speed/" + fit + "/";
    e.push_back(group("speed/" + fit));
    for (const char* s : {"ok", "first", "last", "used", "max_residual_layer", "step_detected", "step_layer"})
      e.push_back(attr(g + s, T::Int64));
    for (const char* s : {"speed", "speed_error", "intercept", "rms_residual_position", "max_residual_position",
                          "max_residual_time", "median_step", "step_size"})
      e.push_back(attr(g + s, T::Float64));
    e.insert(e.end(), {data(g + "residual_time", T::Float64, 1), group(g + "steps"), data(g + "steps/layer", T::Int32, 1),
                       data(g + "steps/size", T::Float64, 1)});
  }
  e.push_back(group("theory"));
  for (const char* s : {"density", "volume", "mass", "p_speed_z", "lattice_spacing", "particle_mass", "lattice_speed",
                        "reflection_speed", "fastest_speed", "major_asymmetry", "minor_asymmetry"})
    e.push_back(attr(std::string("theory/") + s, T::Float64));
  e.insert(e.end(), {
      attr("theory/contacts", T::Int64), data("theory/stiffness", T::Float64, 4), data("theory/voigt", T::Float64, 2),
      group("theory/christoffel"), data("theory/christoffel/direction", T::Float64, 2),
      group("contact_changes"), attr("contact_changes/rest_total", T::Float64),
      attr("contact_changes/opened_max_total", T::Float64), attr("contact_changes/reclosed_total", T::Float64),
      data("contact_changes/rest", T::Float64, 1), data("contact_changes/opened_max", T::Float64, 1),
      data("contact_changes/open_at_end", T::Float64, 1), data("contact_changes/open_total", T::Float64, 1),
      group("attenuation"), attr("attenuation/window", T::Float64), attr("attenuation/why_not", T::String), attr("attenuation/speed", T::Float64),
      attr("attenuation/used", T::Int64), attr("attenuation/alpha_10khz", T::Float64),
      attr("attenuation/cutoff_db", T::Float64), attr("attenuation/reference_max_frequency", T::Float64),
      data("attenuation/frequency", T::Float64, 1), data("attenuation/alpha", T::Float64, 1),
      data("attenuation/alpha_error", T::Float64, 1), data("attenuation/q", T::Float64, 1),
      data("attenuation/amplitude", T::Float64, 2), data("attenuation/cutoff_frequency", T::Float64, 1),
      data("attenuation/bands", T::Float64, 2), data("attenuation/band_peak", T::Float64, 2),
      group("theory/relaxed"), attr("theory/relaxed/computed", T::Int64), attr("theory/relaxed/why_not", T::String),
      attr("theory/relaxed/particles", T::Int64), attr("theory/relaxed/rattlers", T::Int64),
      attr("theory/relaxed/dofs", T::Int64), attr("theory/relaxed/residual", T::Float64),
      attr("theory/relaxed/p_speed_z", T::Float64), attr("theory/relaxed/p_speed_z_born", T::Float64),
      attr("theory/relaxed/stress_term_share", T::Float64), data("theory/relaxed/stiffness", T::Float64, 4),
      data("theory/relaxed/born_stiffness", T::Float64, 4), data("theory/relaxed/stress_term", T::Float64, 4),
      data("theory/relaxed/christoffel_speed", T::Float64, 2),
      data("theory/christoffel/speed", T::Float64, 2), data("theory/christoffel/p_polarisation", T::Float64, 2),
      group("spectra"), data("spectra/frequency", T::Float64, 1), data("spectra/amplitude", T::Float64, 2),
      data("spectra/power", T::Float64, 2),
      group("dispersion"), attr("dispersion/time_padding", T::Int64), attr("dispersion/samples", T::Int64),
      attr("dispersion/end_time", T::Float64), data("dispersion/frequency", T::Float64, 1),
      data("dispersion/wavenumber", T::Float64, 1), data("dispersion/amplitude", T::Float64, 2),
      data("dispersion/analytic_frequency", T::Float64, 1),
      group("dispersion/ridge"), data("dispersion/ridge/frequency", T::Float64, 1),
      data("dispersion/ridge/amplitude", T::Float64, 1), data("dispersion/ridge/relative_deviation", T::Float64, 1),
      data("dispersion/ridge/valid", T::UInt8, 1), attr("dispersion/ridge/q_min", T::Float64),
      attr("dispersion/ridge/q_max", T::Float64), attr("dispersion/ridge/points", T::Int64),
      attr("dispersion/ridge/mean_abs_deviation", T::Float64), attr("dispersion/ridge/max_abs_deviation", T::Float64),
      attr("dispersion/ridge/q_at_max", T::Float64),
  });
  return e;
}

std::vector<Entry> checkpoint() {
  auto e = common();
  e.insert(e.end(), {
      attr("config", T::String), attr("packing_file", T::String), attr("step", T::Int64),
      data("position", T::Float64, 2), data("velocity", T::Float64, 2), data("angular_velocity", T::Float64, 2),
      data("force", T::Float64, 2), data("torque", T::Float64, 2),
      group("tangential"), data("tangential/first", T::Int32, 1), data("tangential/second", T::Int32, 1),
      data("tangential/history", T::Float64, 2), data("tangential/rolling_history", T::Float64, 2),
      group("recording"), attr("recording/layers", T::Int64), data("recording/time", T::Float64, 1),
      data("recording/stress", T::Float64, 3), data("recording/layer_velocity", T::Float64, 3),
      data("recording/kinetic", T::Float64, 1), data("recording/elastic", T::Float64, 1),
      data("recording/contacts", T::Float64, 2),
  });
  return e;
}

using Table = std::map<std::string, Entry>;

const Table& table(const std::string& format) {
  static const std::map<std::string, Table> tables = [] {
    std::map<std::string, Table> t;
    const std::pair<const char*, std::vector<Entry>> formats[] = {{"granwave-packing", packing()},
                                                                  {"granwave-results", results()},
                                                                  {"granwave-analysis", analysis()},
                                                                  {"granwave-checkpoint", checkpoint()}};
    for (const auto& [name, list] : formats)
      for (const auto& entry : list) t[name].emplace(entry.path, entry);
    return t;
  }();
  static const Table none;
  const auto it = tables.find(format);
  return it == tables.end() ? none : it->second;
}

std::string kind_of(const std::string& format) {
  const auto dash = format.find('-');
  return dash == std::string::npos ? format : format.substr(dash + 1);
}

// "'box/lo'" for messages: the path without the leading slash.
std::string shown(const std::string& path) { return path.size() > 1 && path[0] == '/' ? path.substr(1) : path; }

std::string attribute_shown(const std::string& object, const std::string& name) {
  return object == "/" ? fmt::format("attribute '{}'", name) : fmt::format("attribute '{}' of '{}'", name, shown(object));
}

class Checker {
 public:
  Checker(const std::string& format, const std::string& file, const std::string& remedy)
      : format_(format), file_(file), remedy_(remedy), table_(table(format)) {}

  void group(const H5::Group& g, const std::string& path) {
    attributes(g, path);
    const hsize_t count = g.getNumObjs();
    for (hsize_t k = 0; k < count; ++k) {
      const std::string name = g.getObjnameByIdx(k);
      if (is_annotation_group(path, name)) continue;
      const std::string child = (path == "/" ? "/" : path + "/") + name;
      H5L_info_t link{};
      if (H5Lget_info(g.getId(), name.c_str(), &link, H5P_DEFAULT) < 0 || link.type != H5L_TYPE_HARD) {
        unexpected(fmt::format("a link '{}' (granwave writes no links)", shown(child)), name);
      }
      const H5O_type_t type = g.childObjType(name);
      const Entry* e = lookup(child);
      if (type == H5O_TYPE_GROUP) {
        if (!e || e->kind != Kind::Group) unexpected(fmt::format("a group '{}'", shown(child)), name);
        group(g.openGroup(name), child);
      } else if (type == H5O_TYPE_DATASET) {
        if (!e || e->kind != Kind::Dataset) unexpected(fmt::format("a dataset '{}'", shown(child)), name);
        dataset(g.openDataSet(name), *e);
      } else {
        unexpected(fmt::format("an object '{}' that is neither a group nor a dataset", shown(child)), name);
      }
    }
  }

 private:
  const Entry* lookup(const std::string& path) const {
    const auto it = table_.find(path);
    return it == table_.end() ? nullptr : &it->second;
  }

  [[noreturn]] void unexpected(const std::string& what, const std::string& name) const {
    throw Error(fmt::format("{}: holds {}, which is not part of a granwave {} file: it was added after granwave wrote "
                            "it. User annotations go in the group /user or in attributes named user_* (e.g. user_{}); "
                            "move or remove it, or {}",
                            file_, what, kind_of(format_), name, remedy_));
  }

  [[noreturn]] void wrong(const std::string& what, const std::string& found, const std::string& wanted) const {
    throw Error(fmt::format("{}: {} is stored as {}, not granwave's {}; the file was changed after granwave wrote it "
                            "(corrupted); {}", file_, what, found, wanted, remedy_));
  }

  void attributes(const H5::H5Object& o, const std::string& path) {
    const int n = o.getNumAttrs();
    for (int a = 0; a < n; ++a) {
      H5::Attribute attr = o.openAttribute(static_cast<unsigned>(a));
      const std::string name = attr.getName();
      if (is_annotation_attribute(name)) continue;
      const Entry* e = lookup(path + "@" + name);
      const std::string what = attribute_shown(path, name);
      if (!e) unexpected("an " + what, name);
      const H5::DataType type = attr.getDataType();
      if (!matches(type, e->type)) wrong(what, describe(type), type_name(e->type));
      const H5::DataSpace space = attr.getSpace();
      const H5S_class_t kind = space.getSimpleExtentType();
      if (!(kind == H5S_SCALAR || (kind == H5S_SIMPLE && space.getSimpleExtentNpoints() == 1))) {
        throw Error(fmt::format("{}: {} holds {} values instead of one; the file was changed after granwave wrote it "
                                "(corrupted); {}", file_, what,
                                kind == H5S_SIMPLE ? std::to_string(space.getSimpleExtentNpoints()) : "no", remedy_));
      }
    }
  }

  void dataset(const H5::DataSet& set, const Entry& e) {
    const std::string what = fmt::format("dataset '{}'", shown(e.path));
    const H5::DataType type = set.getDataType();
    if (!matches(type, e.type)) wrong(what, describe(type), type_name(e.type));
    const H5::DataSpace space = set.getSpace();
    const H5S_class_t kind = space.getSimpleExtentType();
    const int rank = kind == H5S_SIMPLE ? space.getSimpleExtentNdims() : 0;
    if (kind != H5S_SIMPLE || rank != e.rank) {
      throw Error(fmt::format("{}: {} has {}, not the {} dimension{} granwave writes; the file was changed after "
                              "granwave wrote it (corrupted); {}", file_, what,
                              kind == H5S_SIMPLE ? fmt::format("{} dimension{}", rank, rank == 1 ? "" : "s")
                                                 : (kind == H5S_SCALAR ? "a scalar shape" : "no shape"),
                              e.rank, e.rank == 1 ? "" : "s", remedy_));
    }
    attributes(set, e.path);
  }

  std::string format_, file_, remedy_;
  const Table& table_;
};

}  // namespace

const std::vector<Entry>& entries(const std::string& format) {
  static std::map<std::string, std::vector<Entry>> lists;
  static const bool filled = [] {
    for (const char* f : {"granwave-packing", "granwave-results", "granwave-analysis", "granwave-checkpoint"})
      for (const auto& [path, entry] : table(f)) lists[f].push_back(entry);
    return true;
  }();
  (void)filled;
  static const std::vector<Entry> none;
  const auto it = lists.find(format);
  return it == lists.end() ? none : it->second;
}

const Entry* find(const std::string& format, const std::string& path) {
  const Table& t = table(format);
  const auto it = t.find(path);
  return it == t.end() ? nullptr : &it->second;
}

bool is_annotation_attribute(const std::string& name) { return name.rfind("user_", 0) == 0; }
bool is_annotation_group(const std::string& group_path, const std::string& child) {
  return group_path == "/" && child == "user";
}

std::string type_name(Type type) {
  switch (type) {
    case Type::Float64: return "native double (IEEE 754 binary64, little-endian)";
    case Type::Int64: return "native 8-byte signed integer";
    case Type::Int32: return "native 4-byte signed integer";
    case Type::UInt8: return "native 1-byte unsigned integer";
    case Type::String: return "string";
  }
  return "?";
}

std::string describe(const H5::DataType& type) {
  const hid_t id = type.getId();
  const H5T_class_t cls = H5Tget_class(id);
  const std::size_t size = H5Tget_size(id);
  const H5T_order_t order = H5Tget_order(id);
  const char* endian = order == H5T_ORDER_BE ? "big-endian" : order == H5T_ORDER_LE ? "little-endian" : "mixed-endian";
  switch (cls) {
    case H5T_FLOAT: {
      std::size_t spos = 0, epos = 0, esize = 0, mpos = 0, msize = 0;
      H5Tget_fields(id, &spos, &epos, &esize, &mpos, &msize);
      const std::size_t ebias = H5Tget_ebias(id);
      std::string s = fmt::format("a {} {}-byte float", endian, size);
      if (size == 8 && !(spos == 63 && epos == 52 && esize == 11 && mpos == 0 && msize == 52 && ebias == 1023))
        s += fmt::format(" with sign bit {}, exponent bits {}..{} (bias {}) and mantissa bits {}..{} (not IEEE binary64)",
                         spos, epos, epos + esize - 1, ebias, mpos, mpos + msize - 1);
      else if (size == 8 && (H5Tget_precision(id) != 64 || H5Tget_offset(id) != 0))
        s += " with unusual precision or offset (not IEEE binary64)";
      else if (size == 8 && (H5Tget_norm(id) != H5T_NORM_IMPLIED || H5Tget_inpad(id) != H5T_PAD_ZERO))
        s += " with unusual normalisation or padding (not IEEE binary64)";
      return s;
    }
    case H5T_INTEGER:
      return fmt::format("a {} {}-byte {} integer", endian, size, H5Tget_sign(id) == H5T_SGN_NONE ? "unsigned" : "signed");
    case H5T_STRING: return "a string";
    case H5T_COMPOUND: return "a compound type";
    case H5T_ENUM: return "an enumeration";
    case H5T_ARRAY: return "an array type";
    case H5T_VLEN: return "a variable-length sequence";
    case H5T_OPAQUE: return "an opaque type";
    case H5T_BITFIELD: return "a bit field";
    case H5T_REFERENCE: return "a reference";
    case H5T_TIME: return "a time type";
    default: return "an unknown type";
  }
}

bool matches(const H5::DataType& type, Type want) {
  const hid_t id = type.getId();
  switch (want) {
    case Type::Float64: return H5Tequal(id, H5T_NATIVE_DOUBLE) > 0 && H5Tequal(id, H5T_IEEE_F64LE) > 0;
    case Type::Int64: return H5Tequal(id, H5T_NATIVE_INT64) > 0;
    case Type::Int32: return H5Tequal(id, H5T_NATIVE_INT32) > 0;
    case Type::UInt8: return H5Tequal(id, H5T_NATIVE_UINT8) > 0;
    case Type::String: return H5Tget_class(id) == H5T_STRING;
  }
  return false;
}

void check_file(const H5::H5File& h5, const std::string& format, const std::string& file, const std::string& remedy) {
  if (table(format).empty()) return;
  Checker(format, file, remedy).group(h5.openGroup("/"), "/");
}

}  // namespace granwave::schema
