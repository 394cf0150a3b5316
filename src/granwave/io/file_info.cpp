#include "granwave/io/file_info.hpp"

#include <H5Cpp.h>
#include <hdf5_hl.h>  // H5DS: dimension scales (after hdf5.h)
#include <fmt/format.h>

#include <algorithm>
#include <vector>

#include "granwave/core/error.hpp"
#include "granwave/io/file_schema.hpp"
#include "granwave/io/hdf5_util.hpp"

namespace granwave {

namespace {

// Strings longer than this, or of more than one line (the config TOML), are shown as their first
// line, cut to this length, and their length.
constexpr std::size_t kShortString = 72;

std::string short_string(const std::string& s) {
  const std::size_t newline = s.find('\n');
  if (newline == std::string::npos && s.size() <= kShortString) return s;
  std::string head = s.substr(0, std::min(newline, kShortString));
  return fmt::format("{}\u2026({} chars)", head, s.size());
}

std::string shape_of(const H5::DataSet& set) {
  const H5::DataSpace space = set.getSpace();
  if (space.getSimpleExtentType() == H5S_SCALAR) return "scalar";
  std::vector<hsize_t> dims(static_cast<std::size_t>(std::max(0, space.getSimpleExtentNdims())));
  space.getSimpleExtentDims(dims.data());
  std::string s;
  for (auto d : dims) s += fmt::format("[{}]", d);
  return s.empty() ? "[]" : s;
}

std::string dtype_of(const H5::DataType& type) {
  for (auto [t, name] : {std::pair{schema::Type::Float64, "float64"}, {schema::Type::Int64, "int64"},
                         {schema::Type::Int32, "int32"}, {schema::Type::UInt8, "uint8"}, {schema::Type::String, "string"}})
    if (schema::matches(type, t)) return name;
  return schema::describe(type);
}

// "name = value" of one attribute (granwave's: a number or a string; anything else by its type).
std::string attribute_value(const H5::H5Object& o, const std::string& name, const std::string& file) {
  const H5::Attribute attr = o.openAttribute(name);
  const H5::DataType type = attr.getDataType();
  const H5T_class_t cls = attr.getTypeClass();
  const H5::DataSpace space = attr.getSpace();
  const bool single = space.getSimpleExtentType() == H5S_SCALAR ||
                      (space.getSimpleExtentType() == H5S_SIMPLE && space.getSimpleExtentNpoints() == 1);
  if (single && cls == H5T_STRING) return fmt::format("\"{}\"", short_string(h5::read_string_attribute(o, name, file)));
  if (single && schema::matches(type, schema::Type::Int64)) return fmt::format("{}", h5::read_int_attribute(o, name, file));
  if (single && schema::matches(type, schema::Type::Float64))
    return fmt::format("{:.8g}", h5::read_double_attribute(o, name, file));
  return fmt::format("({}, {} values)", schema::describe(type), space.getSimpleExtentNpoints());
}

std::string scales_of(const H5::DataSet& set, std::size_t rank) {
  if (!set.attrExists("DIMENSION_LIST")) return "";
  std::vector<std::string> per_dim;
  bool any = false;
  for (std::size_t d = 0; d < rank; ++d) {
    std::string names;
    if (H5DSget_num_scales(set.getId(), static_cast<unsigned>(d)) > 0) {
      int index = 0;
      H5DSiterate_scales(
          set.getId(), static_cast<unsigned>(d), &index,
          [](hid_t, unsigned, hid_t scale, void* data) -> herr_t {
            char name[512] = {};
            H5Iget_name(scale, name, sizeof name);
            auto& out = *static_cast<std::string*>(data);
            if (!out.empty()) out += ',';
            out += name;
            return 0;
          },
          &names);
      any = true;
    }
    per_dim.push_back(names.empty() ? "-" : names);
  }
  if (!any) return "";
  std::string s = "  dims (";
  for (std::size_t d = 0; d < per_dim.size(); ++d) {
    if (d) s += ", ";
    s += per_dim[d];
  }
  return s + ")";
}

class Lister {
 public:
  explicit Lister(const std::string& file) : file_(file) {}

  // Every attribute of `o` but the annotations (listed by name at the end) and those that the
  // dataset line shows (units, long_name, the dimension scales').
  void attributes(const H5::H5Object& o, const std::string& path, const std::string& indent, bool dataset) {
    const int n = o.getNumAttrs();
    std::vector<std::string> names;
    for (int a = 0; a < n; ++a) names.push_back(o.openAttribute(static_cast<unsigned>(a)).getName());
    std::sort(names.begin(), names.end());
    for (const auto& name : names) {
      if (schema::is_annotation_attribute(name)) {
        notes_.push_back(fmt::format("{}@{}", path, name));
        continue;
      }
      if (dataset && schema::is_dataset_convention_attribute(name)) continue;
      out_ += fmt::format("{}@{} = {}\n", indent, name, attribute_value(o, name, file_));
    }
  }

  void group(const H5::Group& g, const std::string& path, int depth) {
    const std::string indent(static_cast<std::size_t>(2 * depth), ' ');
    attributes(g, path, indent + "  ", false);
    std::vector<std::string> names;
    for (hsize_t k = 0; k < g.getNumObjs(); ++k) names.push_back(g.getObjnameByIdx(k));
    std::sort(names.begin(), names.end());
    for (const auto& name : names) {
      const std::string child = (path == "/" ? "/" : path + "/") + name;
      if (schema::is_annotation_group(path, name)) {
        notes_.push_back(child);
        continue;
      }
      const H5O_type_t type = g.childObjType(name);
      if (type == H5O_TYPE_GROUP) {
        out_ += fmt::format("{}  {}/  group\n", indent, child);
        group(g.openGroup(name), child, depth + 1);
      } else if (type == H5O_TYPE_DATASET) {
        dataset(g.openDataSet(name), child, indent + "  ");
      } else {
        out_ += fmt::format("{}  {}  (not a group or dataset)\n", indent, child);
      }
    }
  }

  void dataset(const H5::DataSet& set, const std::string& path, const std::string& indent) {
    const int rank = set.getSpace().getSimpleExtentNdims();
    std::string line = fmt::format("{}{}  {} {}", indent, path, shape_of(set), dtype_of(set.getDataType()));
    if (set.attrExists("units")) {
      const std::string units = h5::read_string_attribute(set, "units", file_);
      line += fmt::format(" [{}]", units);
    }
    if (set.attrExists("long_name")) line += "  " + short_string(h5::read_string_attribute(set, "long_name", file_));
    if (set.attrExists("CLASS") && H5DSis_scale(set.getId()) > 0) line += "  (dimension scale)";
    line += scales_of(set, static_cast<std::size_t>(std::max(0, rank)));
    // a small floating-point dataset (a 3 x 3 tensor, a box corner) shows its values
    const hssize_t count = set.getSpace().getSimpleExtentNpoints();
    if (set.getDataType().getClass() == H5T_FLOAT && count > 0 && count <= 9) {
      std::vector<double> v(static_cast<std::size_t>(count));
      set.read(v.data(), H5::PredType::NATIVE_DOUBLE);
      line += fmt::format(" = [{:.8g}]", fmt::join(v, ", "));
    }
    out_ += line + "\n";
    attributes(set, path, indent + "  ", true);
  }

  std::string text() const {
    std::string s = out_;
    if (!notes_.empty()) {
      s += "annotations (user_* attributes and /user; not checked, not covered by the checksum):\n";
      for (const auto& n : notes_) s += "  " + n + "\n";
    }
    return s;
  }

 private:
  std::string file_, out_;
  std::vector<std::string> notes_;
};

}  // namespace

std::string describe_file(const std::filesystem::path& path) {
  const std::string name = path.string();
  std::string format;
  H5::H5File file = h5::open_granwave(
      name, {"granwave-results", "granwave-packing", "granwave-analysis", "granwave-checkpoint"}, &format);
  try {
    std::string out = fmt::format("{}: {}, format version {}\n", name, format,
                                  h5::read_int_attribute(file, "format_version", name));
    out += "every group (name/), dataset (shape, type, [units], long name) and attribute (@name = value):\n";
    out += "  /  group\n";
    Lister lister(name);
    lister.group(file.openGroup("/"), "/", 0);
    out += lister.text();
    if (h5::has_attribute(file, "config"))
      out += "(@config is the resolved case; all of it: h5dump -a config FILE, or the folder's resolved.toml)\n";
    return out;
  } catch (const H5::Exception& e) {
    const std::string inner = h5::hdf5_error_detail();
    throw Error(fmt::format("{}: cannot be read ({}); the file is truncated or corrupted; {}", name,
                            inner.empty() ? e.getDetailMsg() : inner, h5::remedy(format)));
  }
}

}  // namespace granwave
