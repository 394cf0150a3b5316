#include "granwave/io/hdf5_util.hpp"

#include <algorithm>
#include <cstdio>
#include <filesystem>
#include <fmt/format.h>
#include <fstream>

#include "granwave/core/error.hpp"
#include "granwave/core/version.hpp"

namespace granwave::h5 {

namespace {

template <class T>
void write_impl(H5::Group& group, const std::string& name, const std::vector<T>& data,
                const std::vector<hsize_t>& dims, const H5::PredType& type) {
  H5::DataSpace space(static_cast<int>(dims.size()), dims.data());
  H5::DataSet set = group.createDataSet(name, type, space);
  if (!data.empty()) set.write(data.data(), type);
}

std::string detail(const H5::Exception& e) {
  const std::string inner = hdf5_error_detail();
  return inner.empty() ? e.getDetailMsg() : inner;
}

template <class T>
Array<T> read_impl(const H5::Group& group, const std::string& name, const std::string& file, const H5::PredType& type) {
  try {
    if (!group.nameExists(name)) {
      throw Error(fmt::format("{}: dataset '{}' is missing; the file is incomplete or not a granwave file of this version", file, name));
    }
    H5::DataSet set = group.openDataSet(name);
    H5::DataSpace space = set.getSpace();
    Array<T> out;
    const int rank = space.getSimpleExtentNdims();
    if (rank < 0 || rank > 32) throw Error(fmt::format("{}: dataset '{}' has a malformed shape; the file is corrupted", file, name));
    out.dims.resize(static_cast<std::size_t>(rank));
    space.getSimpleExtentDims(out.dims.data());
    hsize_t total = 1;
    for (auto d : out.dims) total *= d;
    // A corrupted shape must not make us allocate more than the file holds.
    const std::size_t element = set.getDataType().getSize();
    const hsize_t stored = set.getStorageSize();
    if (total != 0 && (element == 0 || total > stored / element)) {
      throw Error(fmt::format("{}: dataset '{}' claims {} values but the file stores only {} bytes of it; the file is "
                              "truncated or corrupted", file, name, total, stored));
    }
    out.data.resize(total);
    if (total) set.read(out.data.data(), type);
    return out;
  } catch (const H5::Exception& e) {
    throw Error(fmt::format("{}: dataset '{}' cannot be read ({}); the file may be truncated or corrupted", file, name, detail(e)));
  }
}

H5::Attribute open_attribute(const H5::H5Object& o, const std::string& name, const std::string& file) {
  try {
    if (!o.attrExists(name)) throw Error(fmt::format("{}: attribute '{}' is missing; not a complete granwave file", file, name));
    return o.openAttribute(name);
  } catch (const H5::Exception& e) {
    throw Error(fmt::format("{}: attribute '{}' cannot be read ({}); the file is truncated or corrupted", file, name, detail(e)));
  }
}

// ------------------------------------------------------------------------------ checksum

struct Fnv {
  std::uint64_t h = 1469598103934665603ull;
  void bytes(const void* data, std::size_t n) {
    const auto* p = static_cast<const unsigned char*>(data);
    for (std::size_t i = 0; i < n; ++i) {
      h ^= p[i];
      h *= 1099511628211ull;
    }
  }
  void text(const std::string& s) {
    const std::uint64_t n = s.size();
    bytes(&n, sizeof n);
    bytes(s.data(), s.size());
  }
  void number(std::uint64_t v) { bytes(&v, sizeof v); }
};

void hash_attributes(Fnv& f, const H5::H5Object& o, const std::string& path, bool root) {
  std::vector<std::string> names;
  const int n = o.getNumAttrs();
  for (int a = 0; a < n; ++a) names.push_back(o.openAttribute(static_cast<unsigned>(a)).getName());
  std::sort(names.begin(), names.end());
  for (const auto& name : names) {
    if (root && name == "checksum") continue;
    H5::Attribute attr = o.openAttribute(name);
    f.text("A" + path + name);
    if (attr.getTypeClass() == H5T_STRING) {
      // granwave writes one string per attribute; read_string_attribute refuses anything else
      // (many values, none, a null pointer) with an Error instead of writing past one string.
      f.text(read_string_attribute(o, name, path));
    } else {
      const H5::DataType type = attr.getDataType();
      const hsize_t points = attr.getSpace().getSimpleExtentNpoints();
      std::vector<unsigned char> buffer(static_cast<std::size_t>(points * type.getSize()));
      if (!buffer.empty()) attr.read(type, buffer.data());
      f.number(buffer.size());
      f.bytes(buffer.data(), buffer.size());
    }
  }
}

void hash_group(Fnv& f, const H5::Group& g, const std::string& path, bool root) {
  hash_attributes(f, g, path, root);
  std::vector<std::string> names;
  for (hsize_t k = 0; k < g.getNumObjs(); ++k) names.push_back(g.getObjnameByIdx(k));
  std::sort(names.begin(), names.end());
  for (const auto& name : names) {
    const H5O_type_t type = g.childObjType(name);
    if (type == H5O_TYPE_GROUP) {
      f.text("G" + path + name);
      hash_group(f, g.openGroup(name), path + name + "/", false);
    } else if (type == H5O_TYPE_DATASET) {
      H5::DataSet set = g.openDataSet(name);
      f.text("D" + path + name);
      H5::DataSpace space = set.getSpace();
      std::vector<hsize_t> dims(static_cast<std::size_t>(std::max(0, space.getSimpleExtentNdims())));
      space.getSimpleExtentDims(dims.data());
      hsize_t total = 1;
      for (auto d : dims) {
        f.number(d);
        total *= d;
      }
      const H5::DataType dtype = set.getDataType();
      const std::size_t element = dtype.getSize();
      if (total != 0 && (element == 0 || total > set.getStorageSize() / element)) {
        throw Error(fmt::format("dataset '{}{}' is larger than what the file stores", path, name));
      }
      if (set.getTypeClass() != H5T_STRING && total) {
        std::vector<unsigned char> buffer(static_cast<std::size_t>(total * element));
        set.read(buffer.data(), dtype);
        f.bytes(buffer.data(), buffer.size());
      }
      hash_attributes(f, set, path + name + "/", false);
    }
  }
}

// What the first bytes of a file that is not HDF5 suggest it is.
std::string guess_kind(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  char head[8] = {};
  in.read(head, sizeof head);
  const std::streamsize n = in.gcount();
  if (n == 0) return "it is empty";
  if (n >= 8 && std::string(head, 8) == "\x89PNG\r\n\x1a\n") return "it is a PNG image";
  bool text = true;
  for (std::streamsize i = 0; i < n; ++i) {
    const unsigned char c = static_cast<unsigned char>(head[i]);
    if (c < 9 || (c > 13 && c < 32 && c != 27)) text = false;
  }
  if (text) return "it is a text file";
  return "it is truncated, corrupted or another program's";
}

std::string example(const std::string& format) {
  if (format == "granwave-packing") return "the packing.h5 of `granwave relax`";
  if (format == "granwave-results") return "the results.h5 of `granwave run`";
  if (format == "granwave-analysis") return "the analysis.h5 of `granwave analyse`";
  if (format == "granwave-checkpoint") return "a checkpoint of `granwave run`";
  return "a file written by granwave (packing.h5, results.h5 or analysis.h5)";
}

}  // namespace

void write(H5::Group& g, const std::string& n, const std::vector<double>& d, const std::vector<hsize_t>& dims) {
  write_impl(g, n, d, dims, H5::PredType::NATIVE_DOUBLE);
}
void write(H5::Group& g, const std::string& n, const std::vector<std::int32_t>& d, const std::vector<hsize_t>& dims) {
  write_impl(g, n, d, dims, H5::PredType::NATIVE_INT32);
}
void write(H5::Group& g, const std::string& n, const std::vector<std::uint8_t>& d, const std::vector<hsize_t>& dims) {
  write_impl(g, n, d, dims, H5::PredType::NATIVE_UINT8);
}

void attribute(H5::H5Object& o, const std::string& name, double value) {
  o.createAttribute(name, H5::PredType::NATIVE_DOUBLE, H5::DataSpace(H5S_SCALAR)).write(H5::PredType::NATIVE_DOUBLE, &value);
}
void attribute(H5::H5Object& o, const std::string& name, std::int64_t value) {
  o.createAttribute(name, H5::PredType::NATIVE_INT64, H5::DataSpace(H5S_SCALAR)).write(H5::PredType::NATIVE_INT64, &value);
}
void attribute(H5::H5Object& o, const std::string& name, const std::string& value) {
  H5::StrType type(H5::PredType::C_S1, H5T_VARIABLE);
  type.setCset(H5T_CSET_UTF8);
  o.createAttribute(name, type, H5::DataSpace(H5S_SCALAR)).write(type, value);
}

Array<double> read_doubles(const H5::Group& g, const std::string& n, const std::string& f) {
  return read_impl<double>(g, n, f, H5::PredType::NATIVE_DOUBLE);
}
Array<std::int32_t> read_ints(const H5::Group& g, const std::string& n, const std::string& f) {
  return read_impl<std::int32_t>(g, n, f, H5::PredType::NATIVE_INT32);
}
Array<std::uint8_t> read_bytes(const H5::Group& g, const std::string& n, const std::string& f) {
  return read_impl<std::uint8_t>(g, n, f, H5::PredType::NATIVE_UINT8);
}

bool has_attribute(const H5::H5Object& o, const std::string& name) {
  try {
    return o.attrExists(name);
  } catch (const H5::Exception&) {
    return false;
  }
}

// An attribute read into one variable must hold exactly one value (a scalar, or one point):
// otherwise HDF5 would write every element into it.
void require_single_value(const H5::Attribute& a, const std::string& name, const std::string& file) {
  const H5::DataSpace space = a.getSpace();
  const H5S_class_t kind = space.getSimpleExtentType();
  if (kind == H5S_SCALAR) return;
  if (kind == H5S_SIMPLE && space.getSimpleExtentNpoints() == 1) return;
  throw Error(fmt::format("{}: attribute '{}' holds {} values instead of one; the file is corrupted or not granwave's",
                          file, name, kind == H5S_SIMPLE ? std::to_string(space.getSimpleExtentNpoints()) : "no"));
}

double read_double_attribute(const H5::H5Object& o, const std::string& name, const std::string& file) {
  H5::Attribute a = open_attribute(o, name, file);
  try {
    if (a.getTypeClass() != H5T_FLOAT && a.getTypeClass() != H5T_INTEGER)
      throw Error(fmt::format("{}: attribute '{}' is not a number; the file is corrupted or not granwave's", file, name));
    require_single_value(a, name, file);
    double v = 0;
    a.read(H5::PredType::NATIVE_DOUBLE, &v);
    return v;
  } catch (const H5::Exception& e) {
    throw Error(fmt::format("{}: attribute '{}' cannot be read ({}); the file is truncated or corrupted", file, name, detail(e)));
  }
}
std::int64_t read_int_attribute(const H5::H5Object& o, const std::string& name, const std::string& file) {
  H5::Attribute a = open_attribute(o, name, file);
  try {
    if (a.getTypeClass() != H5T_INTEGER)
      throw Error(fmt::format("{}: attribute '{}' is not an integer; the file is corrupted or not granwave's", file, name));
    require_single_value(a, name, file);
    std::int64_t v = 0;
    a.read(H5::PredType::NATIVE_INT64, &v);
    return v;
  } catch (const H5::Exception& e) {
    throw Error(fmt::format("{}: attribute '{}' cannot be read ({}); the file is truncated or corrupted", file, name, detail(e)));
  }
}
std::string read_string_attribute(const H5::H5Object& o, const std::string& name, const std::string& file) {
  H5::Attribute a = open_attribute(o, name, file);
  try {
    if (a.getTypeClass() != H5T_STRING)
      throw Error(fmt::format("{}: attribute '{}' is not a string; the file is corrupted or not granwave's", file, name));
    require_single_value(a, name, file);
    const H5::StrType type = a.getStrType();
    if (type.isVariableStr()) {
      char* text = nullptr;
      a.read(type, static_cast<void*>(&text));
      if (!text) throw Error(fmt::format("{}: attribute '{}' holds no string; the file is corrupted", file, name));
      std::string v(text);
      H5free_memory(text);
      return v;
    }
    std::string v;
    a.read(type, v);
    return v;
  } catch (const H5::Exception& e) {
    throw Error(fmt::format("{}: attribute '{}' cannot be read ({}); the file is truncated or corrupted", file, name, detail(e)));
  }
}

std::string content_checksum(const H5::H5File& file) {
  Fnv f;
  hash_group(f, file.openGroup("/"), "/", true);
  return fmt::format("fnv1a64:{:016x}", f.h);
}

void write_checksum(H5::H5File& file) { attribute(file, "checksum", content_checksum(file)); }

std::string remedy(const std::string& format) {
  if (format == "granwave-packing") return "make it again with `granwave relax CASE --out DIR`";
  if (format == "granwave-results") return "run the case again with `granwave run CASE --out DIR`";
  if (format == "granwave-analysis") return "analyse again with `granwave analyse DIR --force`";
  if (format == "granwave-checkpoint") return "start the run again without --resume (`granwave run CASE --out DIR --force`)";
  return "give a file written by granwave (packing.h5, results.h5 or analysis.h5)";
}

std::string hdf5_error_detail() {
  std::string innermost;
  H5Ewalk2(
      H5E_DEFAULT, H5E_WALK_UPWARD,
      [](unsigned n, const H5E_error2_t* err, void* data) -> herr_t {
        if (n == 0 && err && err->desc) *static_cast<std::string*>(data) = err->desc;
        return 0;
      },
      &innermost);
  return innermost;
}

H5::H5File open_granwave(const std::string& path, const std::vector<std::string>& formats, std::string* found) {
  H5::Exception::dontPrint();
  const std::string wanted = formats.size() == 1 ? formats.front() : std::string();
  const std::string kind = wanted.empty() ? "granwave file" : fmt::format("granwave {} file", wanted.substr(wanted.find('-') + 1));
  const std::string fix = wanted.empty() ? std::string() : ", or " + remedy(wanted);
  std::error_code ec;
  if (!std::filesystem::exists(path, ec)) {
    throw Error(fmt::format("{}: no such file; check the path (expected {})", path, example(wanted)));
  }
  if (std::filesystem::is_directory(path, ec)) {
    throw Error(fmt::format("{}: is a folder, not a {}; give the path of the file itself ({})", path, kind, example(wanted)));
  }
  H5::H5File file;
  try {
    if (H5::H5File::isHdf5(path) <= 0) {
      throw Error(fmt::format("{}: not an HDF5 file ({}), so not a {}; give {}{}", path, guess_kind(path), kind,
                              example(wanted), fix));
    }
    file.openFile(path, H5F_ACC_RDONLY);
  } catch (const H5::Exception& e) {
    throw Error(fmt::format("{}: cannot be opened as HDF5 ({}); the file is truncated or corrupted; {}", path, detail(e),
                            remedy(wanted)));
  }
  std::string format;
  try {
    format = read_string_attribute(file, "format", path);
  } catch (const Error&) {
    throw Error(fmt::format("{}: an HDF5 file without granwave's 'format' attribute: written by another program, not a {}; "
                            "give {}", path, kind, example(wanted)));
  }
  if (std::find(formats.begin(), formats.end(), format) == formats.end()) {
    if (format.rfind("granwave-", 0) == 0 && !wanted.empty()) {
      throw Error(fmt::format("{}: holds a '{}', not a '{}'; give the right file ({})", path, format, wanted, example(wanted)));
    }
    throw Error(fmt::format("{}: its format attribute is '{}', not one this granwave ({}) reads; give {}", path, format, kVersion,
                            example(wanted)));
  }
  const std::string own_fix = remedy(format);
  std::int64_t version = 0;
  try {
    version = read_int_attribute(file, "format_version", path);
  } catch (const Error& e) {
    throw Error(fmt::format("{}; {}", e.what(), own_fix));
  }
  if (version != kResultsFormatVersion) {
    std::string writer = "?";
    try {
      if (has_attribute(file, "granwave_version")) writer = read_string_attribute(file, "granwave_version", path);
    } catch (const Error&) {
    }
    throw Error(fmt::format("{}: format version {} (written by granwave {}), but this granwave ({}) reads version {}; "
                            "it is from an incompatible granwave version: re-create it with this version ({}), or read it "
                            "with the granwave that wrote it", path, version, writer, kVersion, kResultsFormatVersion, own_fix));
  }
  if (has_attribute(file, "checksum")) {
    std::string stored, actual;
    try {
      stored = read_string_attribute(file, "checksum", path);
      actual = content_checksum(file);
    } catch (const H5::Exception& e) {
      throw Error(fmt::format("{}: its content cannot be read ({}); the file is truncated or corrupted; {}", path, detail(e), own_fix));
    } catch (const Error& e) {
      throw Error(fmt::format("{}: its content cannot be read ({}); the file is truncated or corrupted; {}", path, e.what(), own_fix));
    }
    if (stored != actual) {
      throw Error(fmt::format("{}: the content does not match the checksum granwave wrote with it ({} != {}): the file is "
                              "corrupted (changed after it was written); {}", path, actual, stored, own_fix));
    }
  }
  if (found) *found = format;
  return file;
}

H5::H5File open_checked(const std::string& path, const std::string& expected_format) {
  return open_granwave(path, {expected_format}, nullptr);
}

}  // namespace granwave::h5
