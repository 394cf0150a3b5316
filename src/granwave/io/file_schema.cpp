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
// The same, not deflated (a noise-like signal: see Entry::deflate).
Entry raw(Entry e) {
  e.deflate = false;
  return e;
}
// A dataset with its units (SI; "1": dimensionless, a count, an index or a flag) and long_name.
Entry data(const std::string& path, Type type, int rank, std::string units, std::string long_name) {
  Entry e{"/" + path, Kind::Dataset, type, rank};
  e.units = std::move(units);
  e.long_name = std::move(long_name);
  return e;
}
// The same, a dimension scale named after its dataset (results.h5: time, layer_z).
Entry scale(const std::string& path, Type type, std::string units, std::string long_name) {
  Entry e = data(path, type, 1, std::move(units), std::move(long_name));
  e.scale = true;
  return e;
}
// The same, with the scales attached to its leading dimensions ("" for none).
Entry data(const std::string& path, Type type, int rank, std::string units, std::string long_name,
           std::vector<std::string> dims) {
  Entry e = data(path, type, rank, std::move(units), std::move(long_name));
  e.dims = std::move(dims);
  return e;
}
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
      attr("coordination_number", T::Float64), attr("pressure", T::Float64), attr("volume_fraction", T::Float64),
      attr("coordination_nonrattlers", T::Float64), attr("rattler_fraction", T::Float64), attr("rattler_threshold", T::Int64),
      attr("compression_pressure", T::Float64), attr("compression_volume_fraction", T::Float64),
      attr("compression_boxes", T::Int64), attr("compression_steps", T::Int64),
      data("fabric", T::Float64, 2, "1", "fabric tensor of the mobile particles' contacts"),
      data("position", T::Float64, 2, "m", "particle centre [N][x, y, z]"),
      data("radius", T::Float64, 1, "m", "particle radius"),
      data("layer", T::Int32, 1, "1", "layer index (-1 and `layers`: the frozen boundary layers)"),
      data("frozen", T::UInt8, 1, "1", "immobile particle (1) or mobile (0)"),
      group("box"), data("box/lo", T::Float64, 1, "m", "lower box corner"),
      data("box/hi", T::Float64, 1, "m", "upper box corner"),
      data("box/periodic", T::UInt8, 1, "1", "periodic along x, y, z (1) or not (0)"),
  });
  return e;
}

// The dimensions of results.h5's signals: time, layer_z, and component for the x, y, z axes of
// vectors and tensors (netCDF readers refuse a dataset with some dimensions labelled and others
// not, so every dimension of a signal has its scale).
const std::vector<std::string> kTimeLayer = {"/time", "/layer_z"};
const std::vector<std::string> kTimeLayerVector = {"/time", "/layer_z", "/component"};
const std::vector<std::string> kTimeLayerTensor = {"/time", "/layer_z", "/component", "/component"};

std::vector<Entry> results() {
  auto e = common();
  for (const char* s : {"name", "config", "packing_file", "mode", "pulse", "packing_kind"}) e.push_back(attr(s, T::String));
  for (const char* s : {"seed", "excited_layer", "steps", "layers", "mpi_ranks"}) e.push_back(attr(s, T::Int64));
  for (const char* s : {"polydispersity", "radius", "overlap", "density", "stiffness", "tangential_stiffness", "rolling_stiffness", "velocity",
                        "frequency", "time_step",
                        "sample_interval", "layer_spacing", "sigma_zz0", "coordination_number", "elastic_energy0",
                        "injected_energy", "stepping_seconds", "output_seconds", "communication_seconds"})
    e.push_back(attr(s, T::Float64));
  e.insert(e.end(), {
      scale("time", T::Float64, "s", "sample time after the kick"),
      scale("layer_z", T::Float64, "m", "mean z of each mobile layer at rest"),
      scale("component", T::Int32, "1", "Cartesian component: 0 x, 1 y, 2 z"),
      data("sigma_zz", T::Float64, 2, "Pa", "layer stress sigma_zz (compression positive)", kTimeLayer),
      // derived, only with [output] derived = "all" (readers divide sigma_zz by sigma_zz0)
      data("sigma_zz_scaled", T::Float64, 2, "1", "sigma_zz / sigma_zz0", kTimeLayer),
      raw(data("stress", T::Float64, 4, "Pa", "layer stress tensor (Love-Weber, compression positive)", kTimeLayerTensor)),
      raw(data("layer_velocity", T::Float64, 3, "m/s", "mean velocity of each layer", kTimeLayerVector)),
      raw(data("layer_spin", T::Float64, 3, "rad/s", "mean angular velocity of each layer", kTimeLayerVector)),
      data("layer_contacts", T::Float64, 2, "1", "contact ends of each layer's mobile particles", kTimeLayer),
      group("energy"),
      data("energy/kinetic", T::Float64, 1, "J", "total kinetic energy", {"/time"}),
      data("energy/elastic", T::Float64, 1, "J", "total elastic energy", {"/time"}),
      group("equilibrium"),
      data("equilibrium/stress", T::Float64, 2, "Pa", "mean equilibrium stress tensor of the mobile layers",
           {"/component", "/component"}),
      data("equilibrium/layer_stress", T::Float64, 3, "Pa", "equilibrium stress tensor of each layer",
           {"/layer_z", "/component", "/component"}),
      group("contacts"),
      data("contacts/branch", T::Float64, 2, "m", "branch vector of each relaxed contact touching a mobile particle"),
      data("contacts/weight", T::Float64, 1, "1", "contact weight (1: both mobile, 0.5: with a frozen particle)"),
      attr("contacts/stiffness", T::Float64), attr("contacts/volume", T::Float64), attr("contacts/mass", T::Float64),
      data("contacts/normal_stiffness", T::Float64, 1, "N/m", "normal tangent stiffness dF/ddelta of each contact"),
      data("contacts/tangential_stiffness", T::Float64, 1, "N/m", "tangential stiffness of each contact"),
      data("contacts/first", T::Int32, 1, "1", "first particle of each contact (index into packing.h5)"),
      data("contacts/second", T::Int32, 1, "1", "second particle of each contact (index into packing.h5)"),
      data("contacts/force", T::Float64, 1, "N", "normal force of each contact at rest"),
      data("contacts/arm_first", T::Float64, 1, "m", "distance from the first centre to the contact point"),
      data("contacts/arm_second", T::Float64, 1, "m", "distance from the second centre to the contact point"),
      data("contacts/frozen", T::UInt8, 1, "1", "frozen boundary particle (1) or not (0), per particle"),
      attr("contact_law", T::String),
  });
  return e;
}

std::vector<Entry> analysis() {
  auto e = common();
  for (const char* s : {"name", "results_file", "results_checksum", "mode"}) e.push_back(attr(s, T::String));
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
  e.insert(e.end(), {
      data("layer_z", T::Float64, 1, "m", "mean z of each layer at rest"),
      data("rest_sigma_zz", T::Float64, 1, "Pa", "rest sigma_zz of each layer, subtracted from the signal"),
      data("distance", T::Float64, 1, "m", "distance of each layer from the excited layer"),
      data("t_reflect", T::Float64, 1, "s", "earliest return of a reflection at each layer"),
  });
  e.insert(e.end(), {group("picks"), attr("picks/noise_level", T::Float64), attr("picks/noise_floor", T::Float64)});
  for (const char* s : {"gated_picks", "reference_layer", "not_reached", "lost"})
    e.push_back(attr(std::string("picks/") + s, T::Int64));
  const std::pair<const char*, const char*> pick_times[] = {
      {"peak_time", "first-peak pick time"}, {"threshold_time", "threshold pick time"},
      {"precursor_time", "precursor (front lobe) pick time"}, {"earliest", "earliest time a pick may have (the gate)"},
      {"main_lobe_time", "tracked main-lobe time"}, {"lobe_threshold_time", "main lobe's threshold crossing time"},
      {"front_time", "front onset time"}};
  for (const auto& [s, what] : pick_times) e.push_back(data(std::string("picks/") + s, T::Float64, 1, "s", what));
  const std::pair<const char*, const char*> pick_heights[] = {
      {"peak_height", "first-peak height"}, {"precursor_height", "precursor height"},
      {"max_compression", "largest compression before t_reflect"}, {"noise_floor", "noise floor used"},
      {"main_lobe_height", "tracked main-lobe height"}};
  for (const auto& [s, what] : pick_heights) e.push_back(data(std::string("picks/") + s, T::Float64, 1, "Pa", what));
  const std::pair<const char*, const char*> pick_flags[] = {
      {"peak_found", "first-peak pick made (1) or not (0)"}, {"threshold_found", "threshold pick made (1) or not (0)"},
      {"precursor_found", "precursor pick made (1) or not (0)"},
      {"main_lobe_status", "main lobe: 0 found, 1 not reached, 2 lost, 3 not on the fit path"}};
  for (const auto& [s, what] : pick_flags) e.push_back(data(std::string("picks/") + s, T::UInt8, 1, "1", what));
  e.insert(e.end(), {group("speed"), data("speed/fit_layers", T::Int32, 1, "1", "layer of each fit entry")});
  for (const std::string fit : {"peak", "threshold", "precursor", "main_lobe", "front", "lobe_threshold"}) {
    const std::string g = "speed/" + fit + "/";
    e.push_back(group("speed/" + fit));
    for (const char* s : {"ok", "first", "last", "used", "max_residual_layer", "step_detected", "step_layer"})
      e.push_back(attr(g + s, T::Int64));
    for (const char* s : {"speed", "speed_error", "intercept", "rms_residual_position", "max_residual_position",
                          "max_residual_time", "median_step", "step_size"})
      e.push_back(attr(g + s, T::Float64));
    e.insert(e.end(), {data(g + "residual_time", T::Float64, 1, "s", "pick time minus the fitted line, per entry"),
                       group(g + "steps"), data(g + "steps/layer", T::Int32, 1, "1", "first layer after each step"),
                       data(g + "steps/size", T::Float64, 1, "s", "excess arrival time of each step")});
  }
  e.push_back(group("theory"));
  for (const char* s : {"density", "volume", "mass", "p_speed_z", "s_speed_zx", "mode_speed", "lattice_spacing", "particle_mass", "lattice_speed",
                        "reflection_speed", "fastest_speed", "major_asymmetry", "minor_asymmetry", "rotational_gap_frequency"})
    e.push_back(attr(std::string("theory/") + s, T::Float64));
  e.insert(e.end(), {
      attr("theory/contacts", T::Int64),
      data("theory/stiffness", T::Float64, 4, "Pa", "affine stiffness tensor C_abgf"),
      data("theory/voigt", T::Float64, 2, "Pa", "affine stiffness in Voigt order xx, yy, zz, yz, xz, xy"),
      group("theory/christoffel"),
      data("theory/christoffel/direction", T::Float64, 2, "1", "unit propagation directions x, y, z"),
      group("contact_changes"), attr("contact_changes/rest_total", T::Float64),
      attr("contact_changes/opened_max_total", T::Float64), attr("contact_changes/reclosed_total", T::Float64),
      data("contact_changes/rest", T::Float64, 1, "1", "contact ends of each layer at rest"),
      data("contact_changes/opened_max", T::Float64, 1, "1", "largest loss of contact ends of each layer"),
      data("contact_changes/open_at_end", T::Float64, 1, "1", "loss of contact ends of each layer at the last sample"),
      data("contact_changes/open_total", T::Float64, 1, "1", "loss of contact ends over all layers, per sample"),
      group("attenuation"), attr("attenuation/window", T::Float64), attr("attenuation/why_not", T::String), attr("attenuation/speed", T::Float64),
      attr("attenuation/used", T::Int64), attr("attenuation/alpha_10khz", T::Float64),
      attr("attenuation/cutoff_db", T::Float64), attr("attenuation/reference_max_frequency", T::Float64),
      data("attenuation/frequency", T::Float64, 1, "Hz", "frequency of the pulse spectra"),
      data("attenuation/alpha", T::Float64, 1, "1/m", "attenuation alpha(f) = -d ln A / dz"),
      data("attenuation/alpha_error", T::Float64, 1, "1/m", "standard error of alpha(f)"),
      data("attenuation/q", T::Float64, 1, "1", "quality factor Q = pi f / (alpha v)"),
      data("attenuation/amplitude", T::Float64, 2, "Pa", "main-pulse spectrum A of each fit entry"),
      data("attenuation/cutoff_frequency", T::Float64, 1, "Hz", "cut-off frequency of each layer"),
      data("attenuation/bands", T::Float64, 2, "Hz", "frequency bands [lo, hi]"),
      data("attenuation/band_peak", T::Float64, 2, "Hz", "peak frequency of A inside each band, per layer"),
      group("theory/relaxed"), attr("theory/relaxed/computed", T::Int64), attr("theory/relaxed/why_not", T::String),
      attr("theory/relaxed/particles", T::Int64), attr("theory/relaxed/rattlers", T::Int64),
      attr("theory/relaxed/dofs", T::Int64), attr("theory/relaxed/residual", T::Float64),
      attr("theory/relaxed/p_speed_z", T::Float64), attr("theory/relaxed/p_speed_z_born", T::Float64),
      attr("theory/relaxed/stress_term_share", T::Float64), attr("theory/relaxed/s_speed_zx", T::Float64),
      data("theory/relaxed/stiffness", T::Float64, 4, "Pa", "relaxed (non-affine) stiffness tensor"),
      data("theory/relaxed/born_stiffness", T::Float64, 4, "Pa", "affine stiffness tensor with the pre-stress term"),
      data("theory/relaxed/stress_term", T::Float64, 4, "Pa", "pre-stress term of the stiffness tensor"),
      data("theory/relaxed/christoffel_speed", T::Float64, 2, "m/s", "P, fast S, slow S speeds of the relaxed moduli along x, y, z"),
      data("theory/christoffel/speed", T::Float64, 2, "m/s", "P, fast S, slow S speeds along x, y, z"),
      data("theory/christoffel/p_polarisation", T::Float64, 2, "1", "unit P polarisation along x, y, z"),
      group("spectra"), data("spectra/frequency", T::Float64, 1, "Hz", "frequency"),
      data("spectra/amplitude", T::Float64, 2, "Pa", "one-sided amplitude spectrum of each layer's signal"),
      data("spectra/power", T::Float64, 2, "Pa^2/Hz", "one-sided power spectral density of each layer's signal"),
      group("dispersion"), attr("dispersion/time_padding", T::Int64), attr("dispersion/samples", T::Int64),
      attr("dispersion/end_time", T::Float64), data("dispersion/frequency", T::Float64, 1, "Hz", "frequency"),
      data("dispersion/wavenumber", T::Float64, 1, "rad/m", "wavenumber q (> 0: towards +z)"),
      data("dispersion/amplitude", T::Float64, 2, "Pa", "2D Fourier amplitude in t and z"),
      data("dispersion/analytic_frequency", T::Float64, 1, "Hz", "dispersion relation of the monodisperse lattice"),
      data("dispersion/lattice_frequency", T::Float64, 2, "Hz", "six branches of the monodisperse lattice with spins, ascending"),
      data("dispersion/lattice_kind", T::Int32, 2, "1", "each branch's kind: 0 P, 1 S, 2 rotation, 3 torsion"),
      group("dispersion/ridge"), data("dispersion/ridge/frequency", T::Float64, 1, "Hz", "frequency of the ridge at each wavenumber"),
      data("dispersion/ridge/amplitude", T::Float64, 1, "Pa", "amplitude of the ridge at each wavenumber"),
      data("dispersion/ridge/relative_deviation", T::Float64, 1, "1", "(ridge - analytic) / analytic"),
      data("dispersion/ridge/valid", T::UInt8, 1, "1", "ridge point found (1) or not (0)"), attr("dispersion/ridge/q_min", T::Float64),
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
      data("position", T::Float64, 2, "m", "particle centre"), data("velocity", T::Float64, 2, "m/s", "particle velocity"),
      data("angular_velocity", T::Float64, 2, "rad/s", "particle angular velocity"),
      data("force", T::Float64, 2, "N", "force on each particle"), data("torque", T::Float64, 2, "N m", "torque on each particle"),
      group("tangential"), data("tangential/first", T::Int32, 1, "1", "first particle of each pair with a history"),
      data("tangential/second", T::Int32, 1, "1", "second particle of each pair with a history"),
      data("tangential/history", T::Float64, 2, "m", "tangential spring displacement of each pair"),
      data("tangential/rolling_history", T::Float64, 2, "m", "rolling displacement of each pair"),
      group("recording"), attr("recording/layers", T::Int64), data("recording/time", T::Float64, 1, "s", "sample time"),
      raw(data("recording/stress", T::Float64, 3, "Pa", "layer stress tensors so far [nt][nl][9]")),
      raw(data("recording/layer_velocity", T::Float64, 3, "m/s", "mean velocity of each layer so far")),
      raw(data("recording/layer_spin", T::Float64, 3, "rad/s", "mean angular velocity of each layer so far")),
      data("recording/kinetic", T::Float64, 1, "J", "total kinetic energy so far"),
      data("recording/elastic", T::Float64, 1, "J", "total elastic energy so far"),
      data("recording/contacts", T::Float64, 2, "1", "contact ends of each layer so far"),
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

  void attributes(const H5::H5Object& o, const std::string& path, bool dataset = false) {
    const int n = o.getNumAttrs();
    for (int a = 0; a < n; ++a) {
      H5::Attribute attr = o.openAttribute(static_cast<unsigned>(a));
      const std::string name = attr.getName();
      if (is_annotation_attribute(name)) continue;
      const std::string what = attribute_shown(path, name);
      const H5::DataType type = attr.getDataType();
      if (dataset && is_dataset_convention_attribute(name)) {
        // units, long_name, and the dimension-scale attributes HDF5's H5DS functions write: the
        // references lists are a variable-length sequence (DIMENSION_LIST, one per dimension)
        // and a compound (REFERENCE_LIST, one per attached dimension); the others one string.
        const H5T_class_t cls = type.getClass();
        if (name == "DIMENSION_LIST" || name == "REFERENCE_LIST") {
          const H5T_class_t want = name == "DIMENSION_LIST" ? H5T_VLEN : H5T_COMPOUND;
          if (cls != want) wrong(what, describe(type), want == H5T_VLEN ? "variable-length references" : "a compound of references");
          continue;
        }
        if (cls != H5T_STRING) wrong(what, describe(type), type_name(Type::String));
        single_value(attr, what);
        continue;
      }
      const Entry* e = lookup(path + "@" + name);
      if (!e) unexpected("an " + what, name);
      if (!matches(type, e->type)) wrong(what, describe(type), type_name(e->type));
      single_value(attr, what);
    }
  }

  void single_value(const H5::Attribute& attr, const std::string& what) const {
    {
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
    attributes(set, e.path, true);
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

bool is_dataset_convention_attribute(const std::string& name) {
  return name == "units" || name == "long_name" || name == "CLASS" || name == "NAME" || name == "REFERENCE_LIST" ||
         name == "DIMENSION_LIST";
}

// Version 2 (this build): units and long_name on every dataset, dimension scales in results.h5,
// shuffle + deflate on the large datasets, results.h5 without sigma_zz_scaled by default.
// Version 1: none of these. Every format is read in both.
std::int64_t current_version(const std::string&) { return 2; }
bool readable_version(const std::string&, std::int64_t version) { return version == 1 || version == 2; }
std::string readable_versions(const std::string&) { return "1 and 2"; }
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
