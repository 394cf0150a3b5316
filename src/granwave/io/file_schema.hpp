#pragma once
// The schema of granwave's HDF5 formats, in one place: every attribute, group and dataset that a
// writer puts into a file of each format, with its datatype and (for datasets) its rank.
//
// open_checked()/open_granwave() (hdf5_util) check a file against its format's schema before
// anything is read or hashed, and refuse, naming the object, the file and the fix:
//   - an attribute or dataset whose datatype is not exactly the one granwave writes (native IEEE
//     double, int64, int32, uint8, or a string): a changed datatype message makes the same bytes
//     mean other numbers, and would pass a checksum over the raw bytes;
//   - a dataset of another rank than the format's;
//   - an attribute, dataset or group that is not part of the format and is not a user annotation.
// User annotations are attributes named `user_*` (on any object) and anything under the root
// group `/user`: readers ignore them and the checksum leaves them out, so a user may annotate a
// file with h5py.
//
// Adding an attribute or dataset to a format is one line in its table in file_schema.cpp (e.g.
// `attr("results_checksum", Type::String),` in the analysis table); a file written before the
// addition still reads (the schema checks what is there; the readers require what they read).
//
// The table is also where each dataset's `units` (SI, "1" for dimensionless numbers, counts,
// indices and flags) and `long_name` live, and, for results.h5, which datasets are HDF5
// dimension scales and which scale is attached to which dimension of the others:
// write_file_atomically() (hdf5_util) writes them onto every dataset a writer made, from here,
// so no writer repeats a unit. Besides the attributes of the tables, every dataset may carry
// `units`, `long_name` (strings) and the dimension-scale attributes of the HDF5 high-level
// library (CLASS, NAME, REFERENCE_LIST, DIMENSION_LIST); files of format version 1 carry none.
#include <H5Cpp.h>

#include <cstdint>
#include <string>
#include <vector>

namespace granwave::schema {

enum class Type { Float64, Int64, Int32, UInt8, String };
enum class Kind { Attribute, Dataset, Group };

struct Entry {
  std::string path;  // "/box/lo" (group or dataset), "/contacts@stiffness" (attribute of /contacts), "/@format"
  Kind kind;
  Type type = Type::Float64;  // attributes and datasets
  int rank = 1;               // datasets
  // datasets: SI units ("Pa", "m/s", "1" for dimensionless), a short description
  std::string units, long_name;
  bool scale = false;               // an HDF5 dimension scale (named after its dataset)
  // deflated (with shuffle) when of 4 KiB and more; false for the noise-like signals, whose low
  // mantissa bits do not compress (1.3 - 1.6x at many times the cost: bench/README.md)
  bool deflate = true;
  std::vector<std::string> dims;    // per dimension: the path of the scale attached ("" none)
};

// The format_version new files of `format` get, and the versions its readers accept (every
// version of every format is read: version 1 files lack the units, scales and compression).
std::int64_t current_version(const std::string& format);
bool readable_version(const std::string& format, std::int64_t version);
// "1 and 2", for messages.
std::string readable_versions(const std::string& format);

// The attributes every dataset may carry besides those of its format's table.
bool is_dataset_convention_attribute(const std::string& name);

// The formats with a schema: granwave-packing, granwave-results, granwave-analysis,
// granwave-checkpoint.
const std::vector<Entry>& entries(const std::string& format);
// nullptr when `path` is not part of `format`.
const Entry* find(const std::string& format, const std::string& path);

bool is_annotation_attribute(const std::string& name);  // user_*
bool is_annotation_group(const std::string& group_path, const std::string& child);  // "/" + "user"

// "native double", "int64", ...: what granwave writes.
std::string type_name(Type type);
// A description of an HDF5 datatype for messages: "a big-endian 8-byte float", "a 4-byte
// little-endian float", "an 8-byte float with exponent bias 1022 (not IEEE)", "a string", ...
std::string describe(const H5::DataType& type);
// True when `type` is exactly what granwave writes for `want`.
bool matches(const H5::DataType& type, Type want);

// Walks the file and throws granwave::Error for the first object that does not fit the schema of
// `format` (`file` names it in messages, `remedy` says how to get a good one).
void check_file(const H5::H5File& h5, const std::string& format, const std::string& file, const std::string& remedy);

}  // namespace granwave::schema
