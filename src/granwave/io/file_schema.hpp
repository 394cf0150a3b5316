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
#include <H5Cpp.h>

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
};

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
