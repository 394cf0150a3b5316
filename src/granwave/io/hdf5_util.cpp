#include "granwave/io/hdf5_util.hpp"

#include <H5Cpp.h>
#include <hdf5_hl.h>  // H5DS: dimension scales (after hdf5.h)

#include <algorithm>
#include <limits>
#include <optional>
#include <cerrno>
#include <cstring>
#include <atomic>
#include <cstdio>
#include <filesystem>
#include <fmt/format.h>
#include <fstream>

#include "granwave/core/error.hpp"
#include "granwave/core/version.hpp"
#include "granwave/io/atomic_file.hpp"
#include "granwave/io/file_schema.hpp"
#include "granwave/io/hdf5_disk_driver.hpp"

namespace granwave::h5 {

namespace {

std::atomic<bool> g_accept_unchecked{false};

constexpr hsize_t kChunkBytes = hsize_t{1} << 20;  // at most 1 MiB a chunk
// Datasets of at least this many bytes are compressed (shuffle + deflate): below it, the filter's
// overhead is comparable to the saving, and granwave's small datasets are 3 x 3 tensors and
// per-layer columns of a few KiB.
constexpr hsize_t kCompressBytes = hsize_t{1} << 12;
std::atomic<int> g_deflate_level{kDefaultDeflateLevel};
// The format write_file_atomically() is writing on this thread ("" outside it): its schema says
// which datasets are deflated.
thread_local std::string g_writing_format;

// Chunks of at most kChunkBytes: the whole dataset when it fits, else the leading dimensions
// halved (rounded up) until it does. Never a zero dimension (empty datasets are not chunked).
std::vector<hsize_t> chunk_dims(const std::vector<hsize_t>& dims, std::size_t element) {
  std::vector<hsize_t> chunk = dims;
  auto bytes = [&] {
    hsize_t b = element;
    for (auto c : chunk) b *= c;
    return b;
  };
  for (std::size_t k = 0; k < chunk.size() && bytes() > kChunkBytes; ++k)
    while (chunk[k] > 1 && bytes() > kChunkBytes) chunk[k] = (chunk[k] + 1) / 2;
  return chunk;
}

// Rows first .. first + count - 1 of a dataset of shape dims: selects them in file_space and
// returns a memory space of their shape (H5Sclose it), or -1 where HDF5 refuses the selection.
hid_t select_rows(hid_t file_space, const std::vector<hsize_t>& dims, hsize_t first, hsize_t count) {
  std::vector<hsize_t> start(dims.size(), 0), extent = dims;
  start[0] = first, extent[0] = count;
  if (H5Sselect_hyperslab(file_space, H5S_SELECT_SET, start.data(), nullptr, extent.data(), nullptr) < 0) return -1;
  return H5Screate_simple(static_cast<int>(extent.size()), extent.data(), nullptr);
}

// Creates dataset `name` of shape dims with granwave's storage: chunks of at most kChunkBytes
// (their leading extent in *chunk_rows), fletcher32, and shuffle + deflate where the format's
// schema and the size ask for it. Returns the open dataset (H5Dclose it).
template <class T>
hid_t create_dataset(H5::Group& group, const std::string& name, const std::vector<hsize_t>& dims, const H5::PredType& type,
                     hsize_t* chunk_rows) {
  hsize_t total = 1;
  for (auto d : dims) total *= d;
  H5::DataSpace space(static_cast<int>(dims.size()), dims.data());
  H5::DSetCreatPropList create;
  *chunk_rows = dims.empty() ? 1 : dims[0];
  if (total != 0 && !dims.empty()) {
    const auto chunk = chunk_dims(dims, sizeof(T));
    *chunk_rows = chunk[0];
    create.setChunk(static_cast<int>(chunk.size()), chunk.data());
    // Filters in the order they run on writing: byte shuffle and deflate (lossless: the values
    // read back are the bits written), then fletcher32 over the stored (compressed) chunk, so a
    // damaged chunk is detected before it is inflated.
    const int level = g_deflate_level;
    char where[1024] = {};
    if (H5Iget_name(group.getId(), where, sizeof where) < 0) where[0] = 0;
    const std::string path = (std::string(where) == "/" ? "" : std::string(where)) + "/" + name;
    const schema::Entry* entry = g_writing_format.empty() ? nullptr : schema::find(g_writing_format, path);
    if (level > 0 && total * sizeof(T) >= kCompressBytes && (!entry || entry->deflate)) {
      create.setShuffle();
      create.setDeflate(static_cast<unsigned>(level));
    }
    create.setFletcher32();
  }
  // The C API, so that a failure is reported here and not swallowed by a destructor: a chunked
  // dataset writes its chunks when it is closed, which fails on a full disk.
  // No chunk cache: each chunk goes to the file by H5Dwrite itself (not kept twice in memory).
  H5::DSetAccPropList access;
  access.setChunkCache(0, 0, 1.0);
  const hid_t set = H5Dcreate2(group.getId(), name.c_str(), type.getId(), space.getId(), H5P_DEFAULT, create.getId(), access.getId());
  if (set < 0) throw H5::DataSetIException("H5Dcreate2", fmt::format("creating dataset '{}' failed: {}", name, hdf5_error_detail()));
  return set;
}

// Closes a dataset made by create_dataset, reporting the first failure (of `failure` or the close).
void close_written(hid_t set, const std::string& name, std::string failure) {
  if (H5Dclose(set) < 0 && failure.empty()) failure = hdf5_error_detail();
  if (!failure.empty()) throw H5::DataSetIException("H5Dwrite", fmt::format("writing dataset '{}' failed: {}", name, failure));
}

template <class T>
void write_impl(H5::Group& group, const std::string& name, const T* data, std::size_t size,
                const std::vector<hsize_t>& dims, const H5::PredType& type) {
  hsize_t total = 1;
  for (auto d : dims) total *= d;
  if (total != size) throw Error(fmt::format("internal: dataset '{}' of {} values written from {}", name, total, size));
  hsize_t chunk_rows = 0;
  const hid_t set = create_dataset<T>(group, name, dims, type, &chunk_rows);
  std::string failure;
  if (total && H5Dwrite(set, type.getId(), H5S_ALL, H5S_ALL, H5P_DEFAULT, data) < 0) failure = hdf5_error_detail();
  close_written(set, name, failure);
}

// write_rows: the dataset in pieces of whole chunks (so that no chunk is written twice, nor read
// back), each filled into one buffer of a chunk's size.
template <class T>
void write_rows_impl(H5::Group& group, const std::string& name, const std::vector<hsize_t>& dims, const H5::PredType& type,
                     const std::function<void(hsize_t, hsize_t, T*)>& fill) {
  if (dims.empty()) throw Error(fmt::format("internal: dataset '{}' written by rows has no rows", name));
  hsize_t row_values = 1;
  for (std::size_t d = 1; d < dims.size(); ++d) row_values *= dims[d];
  hsize_t chunk_rows = 0;
  const hid_t set = create_dataset<T>(group, name, dims, type, &chunk_rows);
  std::string failure;
  const hid_t file_space = H5Dget_space(set);
  try {
    std::vector<T> piece;
    for (hsize_t first = 0; first < dims[0] && failure.empty(); first += chunk_rows) {
      const hsize_t count = std::min(chunk_rows, dims[0] - first);
      piece.assign(static_cast<std::size_t>(count * row_values), T{});
      fill(first, count, piece.data());
      const hid_t memory = select_rows(file_space, dims, first, count);
      if (memory < 0 || H5Dwrite(set, type.getId(), memory, file_space, H5P_DEFAULT, piece.data()) < 0)
        failure = hdf5_error_detail();
      if (memory >= 0) H5Sclose(memory);
    }
  } catch (...) {  // (from fill)
    H5Sclose(file_space);
    H5Dclose(set);
    throw;
  }
  H5Sclose(file_space);
  close_written(set, name, failure);
}

}  // namespace

namespace {

// The number of values of a shape, or 0 with `ok` false where the product overflows 64 bits
// (a corrupted shape; HDF5 does not check it on reading).
hsize_t value_count(const std::vector<hsize_t>& dims, bool& ok) {
  hsize_t total = 1;
  ok = true;
  for (auto d : dims) {
    if (d != 0 && total > std::numeric_limits<hsize_t>::max() / d) {
      ok = false;
      return 0;
    }
    total *= d;
  }
  return total;
}

// Whether `count` values of `element` bytes fit in the `stored` bytes the file holds for them
// (a corrupted shape or datatype must not make us allocate more than the file holds).
bool fits_storage(hsize_t count, std::size_t element, hsize_t stored) {
  return count == 0 || (element != 0 && count <= stored / element);
}

// The most bytes the `stored` bytes of a dataset can hold: as many, or for a deflated dataset
// (format version 2) up to zlib's largest ratio, 1032:1 (deflate cannot do better), so that a
// corrupted shape still cannot make a reader allocate more than the file can mean.
hsize_t storage_capacity(const H5::DataSet& set) {
  const hsize_t stored = set.getStorageSize();
  const hid_t plist = H5Dget_create_plist(set.getId());
  bool deflated = false;
  if (plist >= 0) {
    const int n = H5Pget_nfilters(plist);
    for (int k = 0; k < n; ++k) {
      unsigned flags = 0, filter_config = 0;
      std::size_t values = 0;
      if (H5Pget_filter2(plist, static_cast<unsigned>(k), &flags, &values, nullptr, 0, nullptr, &filter_config) == H5Z_FILTER_DEFLATE)
        deflated = true;
    }
    H5Pclose(plist);
  }
  constexpr hsize_t kDeflateMaxRatio = 1032;
  if (!deflated) return stored;
  return stored > std::numeric_limits<hsize_t>::max() / kDeflateMaxRatio ? std::numeric_limits<hsize_t>::max()
                                                                          : stored * kDeflateMaxRatio;
}

// Whether any message of the current HDF5 error stack contains `what`.
bool stack_mentions(const char* what) {
  struct Search {
    const char* what;
    bool found = false;
  } search{what};
  H5Ewalk2(
      H5E_DEFAULT, H5E_WALK_UPWARD,
      [](unsigned, const H5E_error2_t* err, void* data) -> herr_t {
        auto* s = static_cast<Search*>(data);
        if (err && err->desc && std::string(err->desc).find(s->what) != std::string::npos) s->found = true;
        return 0;
      },
      &search);
  return search.found;
}

bool fletcher32_failed() { return stack_mentions("Fletcher32") || stack_mentions("fletcher32"); }

std::string fletcher32_message(const std::string& dataset) {
  return fmt::format("dataset '{}' is corrupted: its content does not match the checksum HDF5 wrote with it (fletcher32)",
                     dataset.size() > 1 && dataset[0] == '/' ? dataset.substr(1) : dataset);
}

std::string detail(const H5::Exception& e) {
  const std::string inner = hdf5_error_detail();
  if (e.getFuncName() == "H5Dwrite" || e.getFuncName() == "H5Dcreate2" || e.getFuncName() == "H5Fflush" ||
      e.getFuncName() == "H5DSset_scale" || e.getFuncName() == "H5DSattach_scale") return e.getDetailMsg();  // ours, with HDF5's reason
  return inner.empty() ? e.getDetailMsg() : inner;
}

// Reads a dataset, after the checks, into the buffer allocate(dims, total) gives (total values);
// returns its shape.
template <class T>
std::vector<hsize_t> read_into(const H5::Group& group, const std::string& name, const std::string& file, const H5::PredType& type,
                               schema::Type want, const std::function<T*(const std::vector<hsize_t>&, hsize_t)>& allocate) {
  try {
    if (!group.nameExists(name)) {
      throw Error(fmt::format("{}: dataset '{}' is missing; the file is incomplete or not a granwave file of this version", file, name));
    }
    H5::DataSet set = group.openDataSet(name);
    const H5::DataType stored_type = set.getDataType();
    if (!schema::matches(stored_type, want)) {
      throw Error(fmt::format("{}: dataset '{}' is stored as {}, not granwave's {}; the file was changed after granwave "
                              "wrote it (corrupted); give a file as granwave wrote it", file, name,
                              schema::describe(stored_type), schema::type_name(want)));
    }
    H5::DataSpace space = set.getSpace();
    if (space.getSimpleExtentType() != H5S_SIMPLE) {
      throw Error(fmt::format("{}: dataset '{}' has no array shape; the file is corrupted", file, name));
    }
    std::vector<hsize_t> dims;
    const int rank = space.getSimpleExtentNdims();
    if (rank < 0 || rank > 32) throw Error(fmt::format("{}: dataset '{}' has a malformed shape; the file is corrupted", file, name));
    dims.resize(static_cast<std::size_t>(rank));
    space.getSimpleExtentDims(dims.data());
    bool counted = false;
    const hsize_t total = value_count(dims, counted);
    if (!counted) throw Error(fmt::format("{}: dataset '{}' has a shape too large to exist; the file is corrupted", file, name));
    // A corrupted shape must not make us allocate more than the file holds.
    const std::size_t element = set.getDataType().getSize();
    if (!fits_storage(total, element, storage_capacity(set))) {
      throw Error(fmt::format("{}: dataset '{}' claims {} values but the file stores only {} bytes of it; the file is "
                              "truncated or corrupted", file, name, total, set.getStorageSize()));
    }
    T* out = allocate(dims, total);
    if (total) set.read(out, type);
    return dims;
  } catch (const H5::Exception& e) {
    if (fletcher32_failed()) throw Error(fmt::format("{}: {}; the file was damaged after granwave wrote it", file, fletcher32_message(name)));
    throw Error(fmt::format("{}: dataset '{}' cannot be read ({}); the file may be truncated or corrupted", file, name, detail(e)));
  }
}

template <class T>
Array<T> read_impl(const H5::Group& group, const std::string& name, const std::string& file, const H5::PredType& type,
                   schema::Type want) {
  Array<T> out;
  out.dims = read_into<T>(group, name, file, type, want, [&](const std::vector<hsize_t>&, hsize_t total) {
    out.data.resize(total);
    return out.data.data();
  });
  return out;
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

// The native-value digest. A datatype is hashed as its description (class, size, byte order,
// sign; for floats the bit fields, exponent bias, normalisation and padding), and values are read
// in the native type of their class and size, so that the bytes hashed are the numbers a reader
// gets: a datatype message changed after writing changes them.
void hash_type(Fnv& f, const H5::DataType& type) {
  const hid_t id = type.getId();
  const H5T_class_t cls = H5Tget_class(id);
  f.number(static_cast<std::uint64_t>(cls));
  f.number(H5Tget_size(id));
  if (cls == H5T_INTEGER || cls == H5T_FLOAT) {
    f.number(static_cast<std::uint64_t>(H5Tget_order(id)));
    f.number(H5Tget_precision(id));
    f.number(H5Tget_offset(id));
  }
  if (cls == H5T_INTEGER) f.number(static_cast<std::uint64_t>(H5Tget_sign(id)));
  if (cls == H5T_FLOAT) {
    std::size_t spos = 0, epos = 0, esize = 0, mpos = 0, msize = 0;
    H5Tget_fields(id, &spos, &epos, &esize, &mpos, &msize);
    for (std::size_t v : {spos, epos, esize, mpos, msize, H5Tget_ebias(id)}) f.number(v);
    f.number(static_cast<std::uint64_t>(H5Tget_norm(id)));
    f.number(static_cast<std::uint64_t>(H5Tget_inpad(id)));
  }
}

// The native memory type values of `type` are read in (numbers only); throws for other classes.
struct NativeType {
  hid_t id = -1;
  NativeType(const H5::DataType& type, const std::string& what) {
    const H5T_class_t cls = type.getClass();
    if (cls != H5T_INTEGER && cls != H5T_FLOAT) throw Error(fmt::format("{} is {}, not numbers", what, schema::describe(type)));
    id = H5Tget_native_type(type.getId(), H5T_DIR_ASCEND);
    if (id < 0) throw Error(fmt::format("{} has a datatype with no native equivalent", what));
  }
  ~NativeType() { H5Tclose(id); }
  NativeType(const NativeType&) = delete;
  NativeType& operator=(const NativeType&) = delete;
  std::size_t size() const { return H5Tget_size(id); }
};

// The two digests walk the file alike, in name order: every attribute (name and value) and every
// dataset (path, shape, values) but the root `checksum` and the annotations. The legacy one
// (fnv1a64:, files of earlier builds) hashes values as the bytes of the file's own datatype; the
// native one also hashes each datatype and reads the values in their native type.
enum class Digest { Legacy, Native };

void hash_attributes(Fnv& f, const H5::H5Object& o, const std::string& path, bool root, Digest digest) {
  std::vector<std::string> names;
  const int n = o.getNumAttrs();
  for (int a = 0; a < n; ++a) names.push_back(o.openAttribute(static_cast<unsigned>(a)).getName());
  std::sort(names.begin(), names.end());
  for (const auto& name : names) {
    if ((root && name == "checksum") || schema::is_annotation_attribute(name)) continue;
    // The dimension-scale reference lists hold object addresses, which a repack of the file
    // changes without changing its content: hash_scales() hashes what they mean instead.
    if (!root && (name == "DIMENSION_LIST" || name == "REFERENCE_LIST")) continue;
    H5::Attribute attr = o.openAttribute(name);
    f.text("A" + path + name);
    const H5::DataType type = attr.getDataType();
    if (digest == Digest::Native) hash_type(f, type);
    if (attr.getTypeClass() == H5T_STRING) {
      // granwave writes one string per attribute; read_string_attribute refuses anything else
      // (many values, none, a null pointer) with an Error instead of writing past one string.
      f.text(read_string_attribute(o, name, path));
      continue;
    }
    const hssize_t npoints = attr.getSpace().getSimpleExtentNpoints();
    const hsize_t points = npoints > 0 ? static_cast<hsize_t>(npoints) : 0;
    // (HDF5 sizes an attribute's storage from its shape, so a corrupted shape passes the storage
    // check; granwave's own attributes hold a few values each, far below the cap)
    constexpr hsize_t kLargestAttribute = hsize_t{1} << 16;  // bytes: HDF5's compact attribute limit
    if (npoints < 0 || !fits_storage(points, type.getSize(), H5Aget_storage_size(attr.getId())) ||
        !fits_storage(points, type.getSize(), kLargestAttribute))
      throw Error(fmt::format("attribute '{}{}' claims more values than granwave writes or the file stores", path, name));
    std::vector<unsigned char> buffer;
    if (digest == Digest::Legacy) {
      buffer.resize(static_cast<std::size_t>(points * type.getSize()));
      if (!buffer.empty()) attr.read(type, buffer.data());
    } else {
      const NativeType mem(type, "attribute '" + path + name + "'");
      buffer.resize(static_cast<std::size_t>(points * mem.size()));
      if (!buffer.empty() && H5Aread(attr.getId(), mem.id, buffer.data()) < 0)
        throw H5::AttributeIException("H5Aread", "reading an attribute failed");
    }
    f.number(buffer.size());
    f.bytes(buffer.data(), buffer.size());
  }
}

// The values are read in pieces of whole chunks along the first dimension (at most about 4 MiB,
// or one chunk where a chunk is larger), hashed in order: the same bytes as one read of the whole
// dataset, without holding it (a checkpoint's springs are tens of MB).
void hash_dataset_values(Fnv& f, const H5::DataSet& set, const H5::DataType& dtype, hsize_t total, const std::string& where,
                         Digest digest) {
  if (!total || (digest == Digest::Legacy && set.getTypeClass() == H5T_STRING)) return;
  const std::optional<NativeType> native =
      digest == Digest::Native ? std::optional<NativeType>(std::in_place, dtype, "dataset '" + where + "'") : std::nullopt;
  const hid_t memory_type = native ? native->id : dtype.getId();
  const std::size_t value_size = native ? native->size() : dtype.getSize();
  H5::DataSpace space = set.getSpace();
  const int rank = std::max(0, space.getSimpleExtentNdims());
  std::vector<hsize_t> dims(static_cast<std::size_t>(rank));
  if (rank > 0) space.getSimpleExtentDims(dims.data());
  hsize_t rows = rank > 0 ? dims[0] : 1, piece_rows = rows;
  const hsize_t row_values = rank > 0 && rows > 0 ? total / rows : total;
  const hid_t create = H5Dget_create_plist(set.getId());
  if (rank > 0 && create >= 0 && H5Pget_layout(create) == H5D_CHUNKED) {
    std::vector<hsize_t> chunk(static_cast<std::size_t>(rank));
    if (H5Pget_chunk(create, rank, chunk.data()) == rank && chunk[0] > 0) {
      constexpr hsize_t kPieceBytes = hsize_t{4} << 20;
      const hsize_t chunk_bytes = chunk[0] * row_values * value_size;
      piece_rows = std::min(rows, chunk[0] * std::max<hsize_t>(1, kPieceBytes / std::max<hsize_t>(1, chunk_bytes)));
    }
  }
  if (create >= 0) H5Pclose(create);
  auto failed = [&] {
    if (fletcher32_failed()) throw Error(fletcher32_message(where));
    throw H5::DataSetIException("H5Dread", "reading a dataset failed");
  };
  std::vector<unsigned char> buffer;
  if (piece_rows >= rows) {
    buffer.resize(static_cast<std::size_t>(total * value_size));
    if (H5Dread(set.getId(), memory_type, H5S_ALL, H5S_ALL, H5P_DEFAULT, buffer.data()) < 0) failed();
    f.bytes(buffer.data(), buffer.size());
    return;
  }
  const hid_t file_space = H5Dget_space(set.getId());
  for (hsize_t first = 0; first < rows; first += piece_rows) {
    const hsize_t count = std::min(piece_rows, rows - first);
    buffer.resize(static_cast<std::size_t>(count * row_values * value_size));
    const hid_t memory = select_rows(file_space, dims, first, count);
    const bool ok = memory >= 0 && H5Dread(set.getId(), memory_type, memory, file_space, H5P_DEFAULT, buffer.data()) >= 0;
    if (memory >= 0) H5Sclose(memory);
    if (!ok) {
      H5Sclose(file_space);
      failed();
    }
    f.bytes(buffer.data(), buffer.size());
  }
  H5Sclose(file_space);
}

// The dimension scales attached to each dimension of `set` (version 2 files: the signals of
// results.h5), as the scales' paths: a scale detached, or attached to another dimension, changes
// the digest. Nothing for a dataset without scales (every file of version 1).
void hash_scales(Fnv& f, const H5::DataSet& set, std::size_t rank, const std::string& where) {
  if (!set.attrExists("DIMENSION_LIST")) return;
  for (std::size_t d = 0; d < rank; ++d) {
    const int count = H5DSget_num_scales(set.getId(), static_cast<unsigned>(d));
    if (count < 0) throw Error(fmt::format("the dimension scales of dataset '{}' cannot be read", where));
    if (count == 0) continue;
    std::vector<std::string> scales;
    int index = 0;
    const herr_t status = H5DSiterate_scales(
        set.getId(), static_cast<unsigned>(d), &index,
        [](hid_t, unsigned, hid_t scale, void* data) -> herr_t {
          char name[512] = {};
          if (H5Iget_name(scale, name, sizeof name) < 0) return -1;
          static_cast<std::vector<std::string>*>(data)->emplace_back(name);
          return 0;
        },
        &scales);
    if (status < 0) throw Error(fmt::format("the dimension scales of dataset '{}' cannot be read", where));
    f.text(fmt::format("S{}", d));
    for (const auto& s : scales) f.text(s);
  }
}

void hash_group(Fnv& f, const H5::Group& g, const std::string& path, bool root, Digest digest) {
  hash_attributes(f, g, path, root, digest);
  std::vector<std::string> names;
  for (hsize_t k = 0; k < g.getNumObjs(); ++k) names.push_back(g.getObjnameByIdx(k));
  std::sort(names.begin(), names.end());
  for (const auto& name : names) {
    if (root && schema::is_annotation_group("/", name)) continue;
    const H5O_type_t type = g.childObjType(name);
    if (type == H5O_TYPE_GROUP) {
      f.text("G" + path + name);
      hash_group(f, g.openGroup(name), path + name + "/", false, digest);
    } else if (type == H5O_TYPE_DATASET) {
      H5::DataSet set = g.openDataSet(name);
      f.text("D" + path + name);
      const H5::DataType dtype = set.getDataType();
      if (digest == Digest::Native) hash_type(f, dtype);
      H5::DataSpace space = set.getSpace();
      std::vector<hsize_t> dims(static_cast<std::size_t>(std::max(0, space.getSimpleExtentNdims())));
      space.getSimpleExtentDims(dims.data());
      if (digest == Digest::Native) f.number(dims.size());
      for (auto d : dims) f.number(d);
      bool counted = false;
      const hsize_t total = value_count(dims, counted);
      if (!counted || !fits_storage(total, dtype.getSize(), storage_capacity(set))) {
        throw Error(fmt::format("dataset '{}{}' is larger than what the file stores", path, name));
      }
      hash_dataset_values(f, set, dtype, total, path + name, digest);
      hash_attributes(f, set, path + name + "/", false, digest);
      if (digest == Digest::Native) hash_scales(f, set, dims.size(), path + name);
    } else if (digest == Digest::Native) {
      f.text("O" + path + name);  // granwave writes none; the schema check refuses them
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
  write_impl(g, n, d.data(), d.size(), dims, H5::PredType::NATIVE_DOUBLE);
}
void write(H5::Group& g, const std::string& n, const double* d, std::size_t size, const std::vector<hsize_t>& dims) {
  write_impl(g, n, d, size, dims, H5::PredType::NATIVE_DOUBLE);
}
void write(H5::Group& g, const std::string& n, const std::vector<std::int32_t>& d, const std::vector<hsize_t>& dims) {
  write_impl(g, n, d.data(), d.size(), dims, H5::PredType::NATIVE_INT32);
}
void write(H5::Group& g, const std::string& n, const std::vector<std::uint8_t>& d, const std::vector<hsize_t>& dims) {
  write_impl(g, n, d.data(), d.size(), dims, H5::PredType::NATIVE_UINT8);
}
void write_rows(H5::Group& g, const std::string& n, const std::vector<hsize_t>& dims,
                const std::function<void(hsize_t, hsize_t, double*)>& fill) {
  write_rows_impl<double>(g, n, dims, H5::PredType::NATIVE_DOUBLE, fill);
}
void write_rows(H5::Group& g, const std::string& n, const std::vector<hsize_t>& dims,
                const std::function<void(hsize_t, hsize_t, std::int32_t*)>& fill) {
  write_rows_impl<std::int32_t>(g, n, dims, H5::PredType::NATIVE_INT32, fill);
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
  return read_impl<double>(g, n, f, H5::PredType::NATIVE_DOUBLE, schema::Type::Float64);
}
Array<std::int32_t> read_ints(const H5::Group& g, const std::string& n, const std::string& f) {
  return read_impl<std::int32_t>(g, n, f, H5::PredType::NATIVE_INT32, schema::Type::Int32);
}
Array<std::uint8_t> read_bytes(const H5::Group& g, const std::string& n, const std::string& f) {
  return read_impl<std::uint8_t>(g, n, f, H5::PredType::NATIVE_UINT8, schema::Type::UInt8);
}
std::vector<hsize_t> read_doubles_into(const H5::Group& g, const std::string& n, const std::string& f,
                                       const std::function<double*(const std::vector<hsize_t>&, hsize_t)>& allocate) {
  return read_into<double>(g, n, f, H5::PredType::NATIVE_DOUBLE, schema::Type::Float64, allocate);
}
std::vector<hsize_t> read_ints_into(const H5::Group& g, const std::string& n, const std::string& f,
                                    const std::function<std::int32_t*(const std::vector<hsize_t>&, hsize_t)>& allocate) {
  return read_into<std::int32_t>(g, n, f, H5::PredType::NATIVE_INT32, schema::Type::Int32, allocate);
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
    const H5::DataType type = a.getDataType();
    if (!schema::matches(type, schema::Type::Float64))
      throw Error(fmt::format("{}: attribute '{}' is stored as {}, not granwave's {}; the file was changed after granwave "
                              "wrote it (corrupted)", file, name, schema::describe(type), schema::type_name(schema::Type::Float64)));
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
    const H5::DataType type = a.getDataType();
    if (!schema::matches(type, schema::Type::Int64))
      throw Error(fmt::format("{}: attribute '{}' is stored as {}, not granwave's {}; the file was changed after granwave "
                              "wrote it (corrupted)", file, name, schema::describe(type), schema::type_name(schema::Type::Int64)));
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
  hash_group(f, file.openGroup("/"), "/", true, Digest::Native);
  return fmt::format("fnv1a64-native:{:016x}", f.h);
}

std::string legacy_content_checksum(const H5::H5File& file) {
  Fnv f;
  hash_group(f, file.openGroup("/"), "/", true, Digest::Legacy);
  return fmt::format("fnv1a64:{:016x}", f.h);
}

void write_checksum(H5::H5File& file) { attribute(file, "checksum", content_checksum(file)); }

void accept_files_without_checksum(bool accept) { g_accept_unchecked = accept; }
bool files_without_checksum_accepted() { return g_accept_unchecked; }

namespace {

std::string what_of(const std::string& format) {
  const auto dash = format.find('-');
  return dash == std::string::npos ? format : format.substr(dash + 1);
}

}  // namespace

namespace {

// Whether every component of an absolute `path` exists (H5Lexists fails on a missing parent).
bool path_exists(const H5::H5File& file, const std::string& path) {
  std::size_t at = 1;
  while (at <= path.size()) {
    const std::size_t slash = path.find('/', at);
    const std::string prefix = path.substr(0, slash);
    if (H5Lexists(file.getId(), prefix.c_str(), H5P_DEFAULT) <= 0) return false;
    if (slash == std::string::npos) return true;
    at = slash + 1;
  }
  return true;
}

// The conventions of the format's schema (io/file_schema.cpp), on every dataset the writer made:
// its units and long_name, and in results.h5 the dimension scales (time, layer_z) and their
// attachment to the signals' dimensions, so that netCDF readers and xarray see coordinates.
void write_conventions(H5::H5File& file, const std::string& format) {
  const auto& entries = schema::entries(format);
  for (const auto& e : entries) {
    if (e.kind != schema::Kind::Dataset || !path_exists(file, e.path)) continue;
    H5::DataSet set = file.openDataSet(e.path);
    attribute(set, "units", e.units);
    attribute(set, "long_name", e.long_name);
    if (e.scale && H5DSset_scale(set.getId(), e.path.substr(e.path.rfind('/') + 1).c_str()) < 0)
      throw H5::DataSetIException("H5DSset_scale", fmt::format("making '{}' a dimension scale failed: {}", e.path, hdf5_error_detail()));
  }
  for (const auto& e : entries) {
    if (e.kind != schema::Kind::Dataset || e.dims.empty() || !path_exists(file, e.path)) continue;
    H5::DataSet set = file.openDataSet(e.path);
    for (std::size_t d = 0; d < e.dims.size(); ++d) {
      if (e.dims[d].empty() || !path_exists(file, e.dims[d])) continue;
      H5::DataSet scale = file.openDataSet(e.dims[d]);
      if (H5DSattach_scale(set.getId(), scale.getId(), static_cast<unsigned>(d)) < 0)
        throw H5::DataSetIException("H5DSattach_scale", fmt::format("attaching '{}' to '{}' failed: {}", e.dims[d], e.path,
                                                                      hdf5_error_detail()));
    }
  }
}

}  // namespace

void set_deflate_level(int level) { g_deflate_level = std::clamp(level, 0, 9); }
int deflate_level() { return g_deflate_level; }

void write_file_atomically(const std::filesystem::path& path, const std::string& format,
                           const std::function<void(H5::H5File&)>& body) {
  H5::Exception::dontPrint();
  AtomicOutput out(path);
  // The file is written to the temporary through granwave's disk driver (hdf5_disk_driver.hpp):
  // no call of libhdf5 into it fails, so a full disk cannot make an HDF5 close fail (a failed close
  // leaves the file half-destroyed inside libhdf5, where any later call on it crashes, H5close's at
  // exit included). The driver records the failure instead, and the file is dropped below. The id
  // is closed exactly once; H5F_CLOSE_STRONG closes whatever dataset or group the body left open.
  std::string failure;  // the driver's, or the body's
  const hid_t access = disk_driver_access(&failure);
  if (access < 0) throw Error(fmt::format("{}: cannot set up HDF5's file access ({})", path.string(), hdf5_error_detail()));
  H5Pset_fclose_degree(access, H5F_CLOSE_STRONG);
  // Small B-tree nodes (chunk index and groups): the default ones are mostly empty, slack in
  // which damage would go unseen by the checksum (granwave's datasets have few chunks, its groups
  // few members).
  const hid_t create = H5Pcreate(H5P_FILE_CREATE);
  H5Pset_istore_k(create, 1);
  H5Pset_sym_k(create, 2, 2);
  const hid_t id = H5Fcreate(out.temporary().c_str(), H5F_ACC_TRUNC, create, access);
  H5Pclose(access);
  H5Pclose(create);
  if (id < 0) {
    throw Error(fmt::format("{}: cannot make the file ({}); is the folder writable?", path.string(),
                            failure.empty() ? hdf5_error_detail() : failure));
  }
  try {
    {
      struct Writing {  // the schema's deflate flags for this file's datasets
        explicit Writing(const std::string& f) { g_writing_format = f; }
        ~Writing() { g_writing_format.clear(); }
      } writing(format);
      H5::H5File file(id);  // one more reference, given back when it goes out of scope
      attribute(file, "format", format);
      attribute(file, "format_version", schema::current_version(format));
      attribute(file, "granwave_version", std::string(kVersion));
      body(file);
      write_conventions(file, format);
      write_checksum(file);  // last: covers everything above
    }
  } catch (const H5::Exception& e) {
    if (failure.empty()) failure = detail(e);
  } catch (...) {
    H5Fclose(id);
    H5Eclear2(H5E_DEFAULT);
    throw;
  }
  if (H5Fclose(id) < 0 && failure.empty()) failure = fmt::format("closing failed: {}", hdf5_error_detail());
  H5Eclear2(H5E_DEFAULT);
  if (!failure.empty()) {
    throw Error(fmt::format("{}: writing the {} failed ({}); is the disk full, or the folder not writable? Nothing was "
                            "written (no partial file is left)", path.string(), what_of(format), failure));
  }
  out.commit();
}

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
  // A failed system call: its reason ("No space left on device"), not the whole record of it.
  const std::string key = "error message = '";
  const auto at = innermost.find(key);
  if (at != std::string::npos) {
    const auto end = innermost.find('\'', at + key.size());
    if (end != std::string::npos) return innermost.substr(at + key.size(), end - at - key.size());
  }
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
  if (!schema::readable_version(format, version)) {
    std::string writer = "?";
    try {
      if (has_attribute(file, "granwave_version")) writer = read_string_attribute(file, "granwave_version", path);
    } catch (const Error&) {
    }
    throw Error(fmt::format("{}: format version {} (written by granwave {}), but this granwave ({}) reads version {}; "
                            "it is from an incompatible granwave version: re-create it with this version ({}), or read it "
                            "with the granwave that wrote it", path, version, writer, kVersion, schema::readable_versions(format), own_fix));
  }
  try {
    schema::check_file(file, format, path, own_fix);
  } catch (const H5::Exception& e) {
    throw Error(fmt::format("{}: its structure cannot be read ({}); the file is truncated or corrupted; {}", path, detail(e), own_fix));
  }
  if (!has_attribute(file, "checksum")) {
    if (!files_without_checksum_accepted()) {
      throw Error(fmt::format("{}: has no checksum, so granwave cannot tell whether it was changed after it was written; "
                              "{}, or pass --accept-unchecked to read it anyway", path, own_fix));
    }
  } else {
    std::string stored, actual;
    try {
      stored = read_string_attribute(file, "checksum", path);
      actual = stored.rfind("fnv1a64:", 0) == 0 ? legacy_content_checksum(file) : content_checksum(file);
    } catch (const H5::Exception& e) {
      throw Error(fmt::format("{}: its content cannot be read ({}); the file is truncated or corrupted; {}", path, detail(e), own_fix));
    } catch (const Error& e) {
      throw Error(fmt::format("{}: its content cannot be read ({}); the file is truncated or corrupted (changed after "
                              "granwave wrote it); {}", path, e.what(), own_fix));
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
