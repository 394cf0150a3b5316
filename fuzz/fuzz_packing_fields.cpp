// libFuzzer target: granwave::load_packing on well-formed HDF5 files with fuzz-chosen content.
//
// fuzz_packing mutates raw bytes, which mostly exercises libhdf5's own parser (and its bugs);
// this target aims at granwave's reader instead. Once per process it writes a valid packing
// (save_packing of an 18-sphere lattice); each input is a list of edits applied to a copy of it
// with the HDF5 API: remove or replace an attribute or dataset that load_packing reads, with a
// chosen type (integers, floats, fixed or variable-length strings), dataspace (scalar, null,
// 1 to 3 dimensions, or the original shape) and content (the expected value or fuzz bytes), and
// usually drop the checksum attribute so that the reader goes past it. Then load_packing runs.
//
// Expected outcomes: a Packing, or a granwave::Error. Anything else is a finding: another
// exception type, a crash, or a sanitizer report (a stack overflow from reading a non-scalar
// attribute into one value, for instance).
#include <fuzzer/FuzzedDataProvider.h>
#include <H5Cpp.h>
#include <unistd.h>

#include <algorithm>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <exception>
#include <filesystem>
#include <string>
#include <vector>

#include "fuzz_support.hpp"
#include "granwave/core/error.hpp"
#include "granwave/io/hdf5_util.hpp"
#include "granwave/packing/fcc_lattice.hpp"
#include "granwave/packing/packing_file.hpp"

namespace {

std::string base, scratch;

const char* const kAttributes[] = {"format",        "format_version", "granwave_version", "config",   "layers",
                                   "layer_spacing", "density",        "stiffness",        "relaxed",  "relaxation_steps",
                                   "residual_ratio", "kinetic_ratio", "coordination_number", "checksum"};
const char* const kDatasets[] = {"position", "radius", "layer", "frozen", "box/lo", "box/hi", "box/periodic"};
const char* const kStrings[] = {"granwave-packing", "granwave-results", "granwave-analysis", "", "0.1.0"};

void remove_files() {
  if (!scratch.empty()) ::unlink(scratch.c_str());
  if (!base.empty()) ::unlink(base.c_str());
}

std::string temporary(const char* name) { return granwave::fuzz::temporary("fuzz_packing_fields", name); }

// One value written by an edit: its HDF5 type, dataspace and bytes.
struct Value {
  H5::DataType type;
  H5::DataSpace space;
  std::vector<unsigned char> bytes;   // numbers and fixed-length strings
  std::vector<std::string> strings;   // variable-length strings
  std::vector<const char*> pointers;  // into strings, for H5 write
  bool vlen = false;
  const void* buffer() const { return vlen ? static_cast<const void*>(pointers.data()) : bytes.data(); }
};

Value make_value(FuzzedDataProvider& p, const std::vector<hsize_t>& original_dims) {
  Value v;
  // Dataspace.
  std::vector<hsize_t> dims;
  switch (p.ConsumeIntegralInRange<int>(0, 4)) {
    case 0: v.space = H5::DataSpace(H5S_SCALAR); break;
    case 1: v.space = H5::DataSpace(H5S_NULL); break;
    case 2:
      dims = original_dims;
      v.space = dims.empty() ? H5::DataSpace(H5S_SCALAR) : H5::DataSpace(static_cast<int>(dims.size()), dims.data());
      break;
    default: {
      const int rank = p.ConsumeIntegralInRange<int>(1, 3);
      for (int r = 0; r < rank; ++r) dims.push_back(p.ConsumeIntegralInRange<hsize_t>(0, 5));
      v.space = H5::DataSpace(rank, dims.data());
    }
  }
  hsize_t count = 0;
  if (v.space.getSimpleExtentType() == H5S_SCALAR) count = 1;
  else if (v.space.getSimpleExtentType() == H5S_SIMPLE) count = static_cast<hsize_t>(v.space.getSimpleExtentNpoints());
  // Type and content: the expected value (a known string, or 1 in every element) or fuzz bytes.
  const bool canonical = p.ConsumeBool();
  const int type = p.ConsumeIntegralInRange<int>(0, 7);
  if (type >= 6) {
    const std::string s = canonical ? kStrings[p.ConsumeIntegralInRange<std::size_t>(0, std::size(kStrings) - 1)]
                                    : p.ConsumeRandomLengthString(64);
    if (type == 6) {
      const std::size_t len = std::max<std::size_t>(1, p.ConsumeIntegralInRange<std::size_t>(1, 32));
      v.type.copy(H5::StrType(H5::PredType::C_S1, len));
      v.bytes.assign(len * count, 0);
      for (hsize_t i = 0; i < count; ++i) std::memcpy(v.bytes.data() + i * len, s.data(), std::min(len, s.size()));
    } else {
      H5::StrType t(H5::PredType::C_S1, H5T_VARIABLE);
      t.setCset(H5T_CSET_UTF8);
      v.type.copy(t);
      v.vlen = true;
      v.strings.assign(count, s);
      for (const auto& e : v.strings) v.pointers.push_back(e.c_str());
    }
    return v;
  }
  static const H5::PredType* const numeric[] = {&H5::PredType::NATIVE_INT8,  &H5::PredType::NATIVE_UINT8,
                                                &H5::PredType::NATIVE_INT32, &H5::PredType::NATIVE_INT64,
                                                &H5::PredType::NATIVE_FLOAT, &H5::PredType::NATIVE_DOUBLE};
  v.type.copy(*numeric[type]);
  const std::size_t size = v.type.getSize();
  v.bytes.assign(size * count, 0);
  if (canonical) {
    for (hsize_t i = 0; i < count; ++i) {
      unsigned char* e = v.bytes.data() + i * size;
      switch (type) {
        case 0: case 1: e[0] = 1; break;
        case 2: { const std::int32_t one = 1; std::memcpy(e, &one, 4); break; }
        case 3: { const std::int64_t one = 1; std::memcpy(e, &one, 8); break; }
        case 4: { const float one = 1e-3f; std::memcpy(e, &one, 4); break; }
        default: { const double one = 1e-3; std::memcpy(e, &one, 8); break; }
      }
    }
  } else {
    const std::vector<unsigned char> fuzz = p.ConsumeBytes<unsigned char>(v.bytes.size());
    std::copy(fuzz.begin(), fuzz.end(), v.bytes.begin());
  }
  return v;
}

std::vector<hsize_t> dims_of_attribute(H5::H5File& file, const char* name) {
  if (!file.attrExists(name)) return {};
  H5::DataSpace s = file.openAttribute(name).getSpace();
  std::vector<hsize_t> d(s.getSimpleExtentNdims());
  s.getSimpleExtentDims(d.data());
  return d;
}

std::vector<hsize_t> dims_of_dataset(H5::H5File& file, const std::string& path) {
  const auto slash = path.find('/');
  if (slash != std::string::npos && !file.nameExists(path.substr(0, slash))) return {3};
  if (!file.nameExists(path)) return {3};
  H5::DataSpace s = file.openDataSet(path).getSpace();
  std::vector<hsize_t> d(s.getSimpleExtentNdims());
  s.getSimpleExtentDims(d.data());
  return d;
}

void edit(FuzzedDataProvider& p, H5::H5File& file) {
  const int op = p.ConsumeIntegralInRange<int>(0, 4);
  if (op <= 1) {  // an attribute: removed (0) or replaced (1)
    const char* name = kAttributes[p.ConsumeIntegralInRange<std::size_t>(0, std::size(kAttributes) - 1)];
    const std::vector<hsize_t> dims = dims_of_attribute(file, name);
    if (file.attrExists(name)) file.removeAttr(name);
    if (op == 0) return;
    Value v = make_value(p, dims);
    file.createAttribute(name, v.type, v.space).write(v.type, v.buffer());
  } else if (op <= 3) {  // a dataset: removed (2) or replaced (3)
    const char* path = kDatasets[p.ConsumeIntegralInRange<std::size_t>(0, std::size(kDatasets) - 1)];
    const std::string name(path);
    const std::vector<hsize_t> dims = dims_of_dataset(file, name);
    const auto slash = name.find('/');
    if (slash != std::string::npos && !file.nameExists(name.substr(0, slash))) file.createGroup(name.substr(0, slash));
    if (file.nameExists(name)) file.unlink(name);
    if (op == 2) return;
    Value v = make_value(p, dims);
    H5::DataSet set = file.createDataSet(name, v.type, v.space);
    if (v.space.getSimpleExtentType() != H5S_NULL && !(v.bytes.empty() && v.pointers.empty())) set.write(v.buffer(), v.type);
  } else {  // the box group replaced by something else, or removed
    if (file.nameExists("box")) file.unlink("box");
    if (p.ConsumeBool()) {
      Value v = make_value(p, {3});
      file.createDataSet("box", v.type, v.space);
    }
  }
}

}  // namespace

extern "C" int LLVMFuzzerInitialize(int*, char***) {
  base = temporary("granwave-fuzz-base");
  scratch = temporary("granwave-fuzz-fields");
  std::atexit(remove_files);
  granwave::h5::accept_files_without_checksum(true);  // the edits usually drop the checksum
  try {
    granwave::LatticeSpec spec;
    spec.nx = 3;
    spec.ny = 3;
    spec.nz = 2;
    spec.frozen_ends = false;
    const granwave::Packing packing = granwave::build_fcc_square_layers(spec);
    granwave::PackingInfo info;
    // the case of this lattice: load_packing checks the packing against it
    info.config_toml = "name = \"fuzz\"\n[packing]\nnx = 3\nny = 3\nlayers = 2\nboundary_z = \"free\"\n";
    info.stiffness = 1e5;
    info.relaxed = true;
    info.coordination_number = 12;
    granwave::save_packing(base, packing, info);
    granwave::load_packing(base);
  } catch (const std::exception& e) {
    std::fprintf(stderr, "fuzz_packing_fields: cannot make the base packing: %s\n", e.what());
    std::abort();
  }
  return 0;
}

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  FuzzedDataProvider p(data, size);
  std::filesystem::copy_file(base, scratch, std::filesystem::copy_options::overwrite_existing);
  H5::Exception::dontPrint();
  try {
    H5::H5File file(scratch, H5F_ACC_RDWR);
    // Keep the checksum one time in eight: a kept checksum stops the reader at the comparison.
    if (p.ConsumeIntegralInRange<int>(0, 7) != 0 && file.attrExists("checksum")) file.removeAttr("checksum");
    for (int i = 0; i < 8 && p.remaining_bytes() > 0; ++i) {
      try {
        edit(p, file);
      } catch (const H5::Exception&) {
        // an edit HDF5 refuses (e.g. a string type HDF5 cannot make): skip it
      }
    }
    file.close();
  } catch (const H5::Exception& e) {
    std::fprintf(stderr, "fuzz_packing_fields: cannot edit the scratch packing: %s\n", e.getDetailMsg().c_str());
    std::abort();
  }
  granwave::fuzz::expect_success_or_error("fuzz_packing_fields", "load_packing", [&] {
    granwave::PackingInfo info;
    (void)granwave::load_packing(scratch, &info);
  });
  return 0;
}
