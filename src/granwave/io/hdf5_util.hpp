#pragma once
// Thin helpers over the HDF5 C++ API: arrays and attributes in, arrays and attributes out, with
// errors that name the file and the dataset.
#include <H5Cpp.h>

#include <cstdint>
#include <string>
#include <vector>

namespace granwave::h5 {

void write(H5::Group& group, const std::string& name, const std::vector<double>& data, const std::vector<hsize_t>& dims);
void write(H5::Group& group, const std::string& name, const std::vector<std::int32_t>& data, const std::vector<hsize_t>& dims);
void write(H5::Group& group, const std::string& name, const std::vector<std::uint8_t>& data, const std::vector<hsize_t>& dims);

void attribute(H5::H5Object& object, const std::string& name, double value);
void attribute(H5::H5Object& object, const std::string& name, std::int64_t value);
void attribute(H5::H5Object& object, const std::string& name, const std::string& value);

template <class T>
struct Array {
  std::vector<T> data;
  std::vector<hsize_t> dims;
};

// Read a dataset; `file` names the file in messages. Throws granwave::Error.
Array<double> read_doubles(const H5::Group& group, const std::string& name, const std::string& file);
Array<std::int32_t> read_ints(const H5::Group& group, const std::string& name, const std::string& file);
Array<std::uint8_t> read_bytes(const H5::Group& group, const std::string& name, const std::string& file);

bool has_attribute(const H5::H5Object& object, const std::string& name);
double read_double_attribute(const H5::H5Object& object, const std::string& name, const std::string& file);
std::int64_t read_int_attribute(const H5::H5Object& object, const std::string& name, const std::string& file);
std::string read_string_attribute(const H5::H5Object& object, const std::string& name, const std::string& file);

// Opens an HDF5 file for reading and checks its `format` attribute is `expected_format`
// and its format version is one this build reads. Throws Error otherwise.
H5::H5File open_checked(const std::string& path, const std::string& expected_format);

}  // namespace granwave::h5
