#pragma once
// Thin helpers over the HDF5 C++ API: arrays and attributes in, arrays and attributes out, with
// errors that name the file and the dataset.
//
// Every reader goes through open_checked() (or open_granwave()), which refuses, with a granwave
// Error naming the file and the fix: a missing file, a folder, a file that is not HDF5 (truncated
// to nothing, a PNG, a text file), an HDF5 file that HDF5 cannot open (truncated, corrupted), an
// HDF5 file of another program (no `format` attribute), another granwave format, another format
// version, a file that does not fit its format's schema (io/file_schema.hpp: a datatype or rank
// granwave does not write, an object that is neither granwave's nor a user annotation), a file
// without a checksum (unless accept_files_without_checksum(true)), and a file whose content no
// longer matches the `checksum` attribute written with it (corrupted after granwave wrote it).
// No H5::Exception leaves these helpers, and the HDF5 error stack is never printed.
//
// Datasets are written chunked (chunks of at most 1 MiB) with HDF5's fletcher32 filter, so that
// HDF5 itself detects a damaged chunk on reading; the readers turn that into an Error saying the
// file is corrupted. Datasets of 4 KiB and more are also byte-shuffled and deflated (lossless).
// write_file_atomically() gives every dataset the `units` and `long_name` of its format's schema
// and, in results.h5, the dimension scales (io/file_schema.hpp).
#include <H5Cpp.h>

#include <cstdint>
#include <filesystem>
#include <functional>
#include <string>
#include <vector>

namespace granwave::h5 {

void write(H5::Group& group, const std::string& name, const std::vector<double>& data, const std::vector<hsize_t>& dims);
// `size` doubles from `data` (e.g. n Vec3 as [n][3]).
void write(H5::Group& group, const std::string& name, const double* data, std::size_t size, const std::vector<hsize_t>& dims);
void write(H5::Group& group, const std::string& name, const std::vector<std::int32_t>& data, const std::vector<hsize_t>& dims);
void write(H5::Group& group, const std::string& name, const std::vector<std::uint8_t>& data, const std::vector<hsize_t>& dims);
// A dataset of shape dims made piece by piece, for data produced on the fly (a checkpoint's
// springs, read off the neighbour list): fill(first, count, out) puts rows first .. first +
// count - 1 (a row: the values of dims[1..]) into out. Called for consecutive pieces from row 0,
// each a whole number of the dataset's chunks, so that only one chunk of the data is held. The
// dataset is stored as write() of the whole array stores it (the same chunks and filters).
void write_rows(H5::Group& group, const std::string& name, const std::vector<hsize_t>& dims,
                const std::function<void(hsize_t first, hsize_t count, double* out)>& fill);
void write_rows(H5::Group& group, const std::string& name, const std::vector<hsize_t>& dims,
                const std::function<void(hsize_t first, hsize_t count, std::int32_t* out)>& fill);

void attribute(H5::H5Object& object, const std::string& name, double value);
void attribute(H5::H5Object& object, const std::string& name, std::int64_t value);
void attribute(H5::H5Object& object, const std::string& name, const std::string& value);

template <class T>
struct Array {
  std::vector<T> data;
  std::vector<hsize_t> dims;
};

// Read a dataset; `file` names the file in messages. Throws granwave::Error, also when the
// dataset's datatype is not exactly the native type read (double: IEEE binary64 little-endian,
// int32, uint8) or its fletcher32 check fails.
Array<double> read_doubles(const H5::Group& group, const std::string& name, const std::string& file);
Array<std::int32_t> read_ints(const H5::Group& group, const std::string& name, const std::string& file);
Array<std::uint8_t> read_bytes(const H5::Group& group, const std::string& name, const std::string& file);
// The same, into the caller's storage: after the checks, allocate(dims, total) gives where the
// total values go (it may throw Error, e.g. for a shape the caller does not take); returns the
// shape. For large arrays read straight into their final place (a checkpoint's state).
std::vector<hsize_t> read_doubles_into(const H5::Group& group, const std::string& name, const std::string& file,
                                       const std::function<double*(const std::vector<hsize_t>& dims, hsize_t total)>& allocate);
std::vector<hsize_t> read_ints_into(const H5::Group& group, const std::string& name, const std::string& file,
                                    const std::function<std::int32_t*(const std::vector<hsize_t>& dims, hsize_t total)>& allocate);

bool has_attribute(const H5::H5Object& object, const std::string& name);
// Attribute readers: double needs a native double attribute, int an int64 one, string a string;
// each holds exactly one value.
double read_double_attribute(const H5::H5Object& object, const std::string& name, const std::string& file);
std::int64_t read_int_attribute(const H5::H5Object& object, const std::string& name, const std::string& file);
std::string read_string_attribute(const H5::H5Object& object, const std::string& name, const std::string& file);

// The content checksum, "fnv1a64-native:<16 hex digits>": a 64-bit FNV-1a digest over every
// attribute (name, datatype description, value) and every dataset (path, datatype description,
// shape, values) of the file, in name order, the values as read in the native type of their class
// and size (so a changed datatype message changes the digest), leaving out the root attribute
// `checksum` itself and the user annotations (attributes user_*, the group /user). Writers call
// write_checksum() last, before closing the file; open_checked() verifies it.
std::string content_checksum(const H5::H5File& file);
// The digest of files written by earlier builds, "fnv1a64:...": the same walk over the raw bytes
// in the file's own datatypes. Still verified (with the schema checks) so those files load.
std::string legacy_content_checksum(const H5::H5File& file);
void write_checksum(H5::H5File& file);

// Process-wide: the deflate level of the datasets of at least 4 KiB (with byte shuffle; 0: no
// compression, fletcher32 only). The default is chosen in bench/README.md ("HDF5 write cost"):
// level 1 saves nearly as much as 6 on granwave's signals and costs least time. The values read
// back are the same bits at any level. write_results() uses the case's [output] deflate_level
// for its file and puts the level back.
inline constexpr int kDefaultDeflateLevel = 1;
void set_deflate_level(int level);
int deflate_level();

// Process-wide: whether open_checked()/open_granwave() read files that carry no checksum (off by
// default; `--accept-unchecked` of granwave run/analyse/info turns it on).
void accept_files_without_checksum(bool accept);
bool files_without_checksum_accepted();

// Writes a granwave file of `format` atomically (AtomicOutput: a temporary beside `path`, renamed
// over it when complete): creates the temporary (granwave's disk driver, hdf5_disk_driver.hpp:
// written as it is made) with H5F_CLOSE_STRONG, writes the root attributes
// format, format_version and granwave_version, calls `body`, writes the checksum, closes. On any
// failure (an H5::Exception, e.g. a full disk, or an exception of `body`) every HDF5 handle of the
// file is closed and the temporary removed; an HDF5 failure becomes an Error naming `path` and
// asking whether the disk is full; other exceptions pass through.
void write_file_atomically(const std::filesystem::path& path, const std::string& format,
                           const std::function<void(H5::H5File&)>& body);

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
