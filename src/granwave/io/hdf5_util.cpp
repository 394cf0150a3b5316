#include "granwave/io/hdf5_util.hpp"

#include <filesystem>
#include <fmt/format.h>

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

template <class T>
Array<T> read_impl(const H5::Group& group, const std::string& name, const std::string& file, const H5::PredType& type) {
  if (!group.nameExists(name)) {
    throw Error(fmt::format("{}: dataset '{}' is missing; the file is incomplete or not a granwave file of this version", file, name));
  }
  try {
    H5::DataSet set = group.openDataSet(name);
    H5::DataSpace space = set.getSpace();
    Array<T> out;
    out.dims.resize(space.getSimpleExtentNdims());
    space.getSimpleExtentDims(out.dims.data());
    hsize_t total = 1;
    for (auto d : out.dims) total *= d;
    out.data.resize(total);
    if (total) set.read(out.data.data(), type);
    return out;
  } catch (const H5::Exception& e) {
    throw Error(fmt::format("{}: dataset '{}' cannot be read ({}); the file may be truncated or corrupted", file, name, e.getDetailMsg()));
  }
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

bool has_attribute(const H5::H5Object& o, const std::string& name) { return o.attrExists(name); }

double read_double_attribute(const H5::H5Object& o, const std::string& name, const std::string& file) {
  if (!o.attrExists(name)) throw Error(fmt::format("{}: attribute '{}' is missing; not a complete granwave file", file, name));
  double v = 0;
  o.openAttribute(name).read(H5::PredType::NATIVE_DOUBLE, &v);
  return v;
}
std::int64_t read_int_attribute(const H5::H5Object& o, const std::string& name, const std::string& file) {
  if (!o.attrExists(name)) throw Error(fmt::format("{}: attribute '{}' is missing; not a complete granwave file", file, name));
  std::int64_t v = 0;
  o.openAttribute(name).read(H5::PredType::NATIVE_INT64, &v);
  return v;
}
std::string read_string_attribute(const H5::H5Object& o, const std::string& name, const std::string& file) {
  if (!o.attrExists(name)) throw Error(fmt::format("{}: attribute '{}' is missing; not a complete granwave file", file, name));
  H5::Attribute a = o.openAttribute(name);
  std::string v;
  a.read(a.getStrType(), v);
  return v;
}

H5::H5File open_checked(const std::string& path, const std::string& expected_format) {
  H5::Exception::dontPrint();
  if (!std::filesystem::exists(path)) throw Error(fmt::format("{}: no such file", path));
  H5::H5File file;
  try {
    if (!H5::H5File::isHdf5(path)) {
      throw Error(fmt::format("{}: not an HDF5 file, so not a granwave {} file (is it truncated, or another program's?)", path, expected_format));
    }
    file.openFile(path, H5F_ACC_RDONLY);
  } catch (const H5::Exception& e) {
    throw Error(fmt::format("{}: cannot be opened as HDF5 ({}); the file is truncated or corrupted", path, e.getDetailMsg()));
  }
  std::string format;
  try {
    format = read_string_attribute(file, "format", path);
  } catch (const Error&) {
    throw Error(fmt::format("{}: an HDF5 file without granwave's 'format' attribute: written by another program, not a granwave {} file", path, expected_format));
  }
  if (format != expected_format) {
    throw Error(fmt::format("{}: holds a '{}', not a '{}'; give the right file", path, format, expected_format));
  }
  const std::int64_t version = read_int_attribute(file, "format_version", path);
  if (version != kResultsFormatVersion) {
    throw Error(fmt::format("{}: format version {} (written by granwave {}), but this granwave ({}) reads version {}; "
                            "re-create it with this version", path, version,
                            has_attribute(file, "granwave_version") ? read_string_attribute(file, "granwave_version", path) : "?",
                            kVersion, kResultsFormatVersion));
  }
  return file;
}

}  // namespace granwave::h5
