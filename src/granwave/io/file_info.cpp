#include "granwave/io/file_info.hpp"

#include <fmt/format.h>

#include "granwave/core/error.hpp"
#include "granwave/io/file_schema.hpp"
#include "granwave/io/hdf5_util.hpp"

namespace granwave {

namespace {

std::string dims_of(const H5::Group& g, const std::string& name) {
  if (!g.nameExists(name)) return "-";
  H5::DataSpace space = g.openDataSet(name).getSpace();
  std::vector<hsize_t> dims(space.getSimpleExtentNdims());
  space.getSimpleExtentDims(dims.data());
  std::string s;
  for (auto d : dims) s += fmt::format("[{}]", d);
  return s;
}

std::string attributes(const H5::H5Object& o, const std::string& file) {
  std::string out;
  const int n = o.getNumAttrs();
  for (int a = 0; a < n; ++a) {
    H5::Attribute attr = o.openAttribute(static_cast<unsigned>(a));
    const std::string name = attr.getName();
    if (name == "config" || schema::is_annotation_attribute(name)) continue;
    const H5T_class_t cls = attr.getTypeClass();
    if (cls == H5T_STRING) out += fmt::format("  {} = {}\n", name, h5::read_string_attribute(o, name, file));
    else if (cls == H5T_INTEGER) out += fmt::format("  {} = {}\n", name, h5::read_int_attribute(o, name, file));
    else if (cls == H5T_FLOAT) out += fmt::format("  {} = {:.8g}\n", name, h5::read_double_attribute(o, name, file));
  }
  return out;
}

}  // namespace

std::string describe_file(const std::filesystem::path& path) {
  const std::string name = path.string();
  std::string format;
  H5::H5File file = h5::open_granwave(
      name, {"granwave-results", "granwave-packing", "granwave-analysis", "granwave-checkpoint"}, &format);
  try {
    std::string out = fmt::format("{}: {}\n", name, format);
    out += attributes(file, name);
    out += "datasets:\n";
    const hsize_t count = file.getNumObjs();
    for (hsize_t k = 0; k < count; ++k) {
      const std::string obj = file.getObjnameByIdx(k);
      if (file.childObjType(obj) == H5O_TYPE_DATASET) {
        out += fmt::format("  {} {}\n", obj, dims_of(file, obj));
      } else if (file.childObjType(obj) == H5O_TYPE_GROUP && !schema::is_annotation_group("/", obj)) {
        H5::Group g = file.openGroup(obj);
        for (hsize_t m = 0; m < g.getNumObjs(); ++m) {
          const std::string sub = g.getObjnameByIdx(m);
          if (g.childObjType(sub) == H5O_TYPE_DATASET) out += fmt::format("  {}/{} {}\n", obj, sub, dims_of(g, sub));
        }
      }
    }
    // A user's annotations (attributes user_*, the group /user), not checked: only their names.
    std::vector<std::string> notes;
    for (int a = 0; a < file.getNumAttrs(); ++a) {
      const std::string attr = file.openAttribute(static_cast<unsigned>(a)).getName();
      if (schema::is_annotation_attribute(attr)) notes.push_back(attr);
    }
    if (file.nameExists("user")) notes.push_back("/user");
    if (!notes.empty()) {
      out += "annotations (user_* attributes and /user; not covered by the checksum):\n";
      for (const auto& n : notes) out += "  " + n + "\n";
    }
    if (h5::has_attribute(file, "config")) out += "config:\n" + h5::read_string_attribute(file, "config", name);
    return out;
  } catch (const H5::Exception& e) {
    const std::string inner = h5::hdf5_error_detail();
    throw Error(fmt::format("{}: cannot be read ({}); the file is truncated or corrupted; {}", name,
                            inner.empty() ? e.getDetailMsg() : inner, h5::remedy(format)));
  }
}

}  // namespace granwave
