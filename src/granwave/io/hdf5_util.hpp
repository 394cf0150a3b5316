#pragma once
// Thin helpers over the HDF5 C++ API: arrays and attributes in, arrays and attributes out, with
// errors that name the file and the dataset.
//
// Every reader goes through open_checked() (or open_granwave()), which refuses, with a granwave
// Error naming the file and the fix: a missing file, a folder, a file that is not HDF5 (truncated
// to nothing, a PNG, a text file), an HDF5 file that HDF5 cannot open (truncated, corrupted), an
// HDF5 file of another program (no `format` attribute), another granwave format, another format
// version, and a file whose content no longer matches the `checksum` attribute written with it
// (corrupted after granwave wrote it). No H5::Exception leaves these helpers, and the HDF5 error
// stack is never printed.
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

// The content checksum: a 64-bit FNV-1a digest over every attribute (name and value) and every
// dataset (path, shape and bytes) of the file, in name order, leaving out the root attribute
// `checksum` itself. Writers call write_checksum() last, before closing the file; open_checked()
// verifies it when the attribute is there (files written before it existed have none).
std::string content_checksum(const H5::H5File& file);
void write_checksum(H5::H5File& file);

// What to do about a bad file of this format, for messages ("make it again with ...").
std::string remedy(const std::string& format);

// Opens an HDF5 file for reading and checks its `format` attribute is `expected_format`, its
// format version is one this build reads, and its checksum. Throws Error otherwise.
H5::H5File open_checked(const std::string& path, const std::string& expected_format);
// The same for a file that may hold any of `formats` (`granwave info`); *format gets the one found.
H5::H5File open_granwave(const std::string& path, const std::vector<std::string>& formats, std::string* format);

// The innermost message of the current HDF5 error stack ("" if none): what HDF5 really
// complained about ("truncated file: eof = ...") rather than the API function that failed.
std::string hdf5_error_detail();

}  // namespace granwave::h5
