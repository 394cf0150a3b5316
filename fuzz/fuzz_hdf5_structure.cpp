// libFuzzer target: granwave's readers on valid files whose HDF5 *structure* the input changes.
//
// fuzz_packing mutates raw bytes (mostly libhdf5's parser); fuzz_packing_fields replaces the
// packing's fields with chosen values. This target changes what a script with h5py could change
// without breaking the file: datatypes (class, size, byte order, a float's exponent and mantissa
// layout and bias; the bytes kept, so that they mean other numbers, or the values converted),
// dataspaces (rank 0 to 4, the dimensions), attributes (added under granwave's names, user_*
// names or others, on any object; removed; retyped), datasets and groups added (under /user or
// elsewhere) or removed, and then the checksum kept, dropped or recomputed as an attacker would.
// Once per process it writes a valid packing (save_packing) and a valid results file
// (write_results, a small synthetic record); each input picks one, edits a copy with the HDF5 API,
// then runs load_packing, read_case_data and describe_file on it.
//
// Expected outcomes: success or a granwave::Error. Anything else is a finding: another exception
// type (an H5::Exception escaping), a crash or a sanitizer report.
#include <fuzzer/FuzzedDataProvider.h>
#include <H5Cpp.h>
#include <unistd.h>

#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <exception>
#include <filesystem>
#include <string>
#include <vector>

#include "fuzz_support.hpp"
#include "granwave/core/error.hpp"
#include "granwave/io/config.hpp"
#include "granwave/io/file_info.hpp"
#include "granwave/io/hdf5_util.hpp"
#include "granwave/io/results_file.hpp"
#include "granwave/packing/fcc_lattice.hpp"
#include "granwave/packing/packing_file.hpp"
#include "granwave/study/analyse_case.hpp"
#include "granwave/study/wave_experiment.hpp"

namespace {

std::string packing_base, results_base, scratch;

const char* const kPackingDatasets[] = {"position", "radius", "layer", "frozen", "box/lo", "box/hi", "box/periodic"};
const char* const kResultsDatasets[] = {"time", "layer_z", "sigma_zz", "stress", "layer_velocity", "layer_contacts",
                                        "energy/kinetic", "energy/elastic", "equilibrium/stress",
                                        "equilibrium/layer_stress", "contacts/branch", "contacts/weight"};
const char* const kObjects[] = {"/", "/box", "/contacts", "/energy", "/equilibrium", "/user", "/position", "/time"};
const char* const kAttributeNames[] = {"format", "format_version", "checksum", "config", "layers", "density",
                                       "layer_spacing", "radius", "sigma_zz0", "name", "excited_layer", "stiffness",
                                       "user_note", "user_", "note", "results_checksum",
                                       // format version 2: every dataset's units and long_name, the dimension scales'
                                       "units", "long_name", "CLASS", "NAME", "DIMENSION_LIST", "REFERENCE_LIST"};
const char* const kNewPaths[] = {"/user", "/user/data", "/extra", "/box/extra", "/contacts/extra", "/user/g/x"};

void remove_files() {
  for (const std::string* f : {&scratch, &packing_base, &results_base})
    if (!f->empty()) ::unlink(f->c_str());
}

std::string temporary(const char* name) { return granwave::fuzz::temporary("fuzz_hdf5_structure", name); }

// A datatype the input chooses: granwave's own, other sizes and byte orders, or an IEEE double
// with its bit fields, bias, precision or padding changed. The caller closes it.
hid_t make_type(FuzzedDataProvider& p) {
  switch (p.ConsumeIntegralInRange<int>(0, 9)) {
    case 0: return H5Tcopy(H5T_NATIVE_DOUBLE);
    case 1: return H5Tcopy(H5T_IEEE_F64BE);
    case 2: return H5Tcopy(p.ConsumeBool() ? H5T_IEEE_F32LE : H5T_IEEE_F32BE);
    case 3: {
      const hid_t ints[] = {H5T_STD_I8LE, H5T_STD_U8LE, H5T_STD_I16BE, H5T_STD_I32LE, H5T_STD_I32BE,
                            H5T_STD_U32LE, H5T_STD_I64LE, H5T_STD_I64BE, H5T_STD_U64LE};
      return H5Tcopy(ints[p.ConsumeIntegralInRange<int>(0, 8)]);
    }
    case 4: {
      const hid_t t = H5Tcopy(H5T_IEEE_F64LE);
      H5Tset_ebias(t, p.ConsumeIntegralInRange<std::size_t>(0, 2047));
      return t;
    }
    case 5: {
      // exponent and mantissa moved (sizes kept within the 63 bits below the sign)
      const hid_t t = H5Tcopy(H5T_IEEE_F64LE);
      const std::size_t esize = p.ConsumeIntegralInRange<std::size_t>(2, 15);
      const std::size_t msize = 63 - esize;
      if (p.ConsumeBool()) H5Tset_fields(t, 63, msize, esize, 0, msize);
      else H5Tset_fields(t, 63, 0, esize, esize, msize);
      return t;
    }
    case 6: {
      const hid_t t = H5Tcopy(H5T_IEEE_F64LE);
      H5Tset_norm(t, p.ConsumeBool() ? H5T_NORM_NONE : H5T_NORM_MSBSET);
      return t;
    }
    case 7: {
      const hid_t t = H5Tcopy(H5T_IEEE_F64LE);
      H5Tset_order(t, H5T_ORDER_BE);
      H5Tset_ebias(t, p.ConsumeIntegralInRange<std::size_t>(1000, 1050));
      return t;
    }
    case 8: {
      const hid_t t = H5Tcopy(H5T_C_S1);
      if (p.ConsumeBool()) H5Tset_size(t, H5T_VARIABLE);
      else H5Tset_size(t, p.ConsumeIntegralInRange<std::size_t>(1, 16));
      return t;
    }
    default: {
      const hid_t t = H5Tcopy(H5T_NATIVE_INT32);
      H5Tset_order(t, H5T_ORDER_BE);
      return t;
    }
  }
}

// A dataspace of rank 0 (scalar) to 4 with at most 512 points; `dims` gets its dimensions.
hid_t make_space(FuzzedDataProvider& p, std::vector<hsize_t>& dims) {
  const int rank = p.ConsumeIntegralInRange<int>(0, 4);
  dims.clear();
  if (rank == 0) return H5Screate(H5S_SCALAR);
  hsize_t total = 1;
  for (int k = 0; k < rank; ++k) {
    const hsize_t d = p.ConsumeIntegralInRange<hsize_t>(0, 8);
    dims.push_back(d);
    total *= d;
  }
  (void)total;
  return H5Screate_simple(rank, dims.data(), nullptr);
}

std::string choose(FuzzedDataProvider& p, const char* const* names, std::size_t count) {
  return names[p.ConsumeIntegralInRange<std::size_t>(0, count - 1)];
}

void ensure_groups(hid_t file, const std::string& path) {
  for (std::size_t at = path.find('/', 1); at != std::string::npos; at = path.find('/', at + 1)) {
    const std::string g = path.substr(0, at);
    if (H5Lexists(file, g.c_str(), H5P_DEFAULT) <= 0) H5Gclose(H5Gcreate2(file, g.c_str(), H5P_DEFAULT, H5P_DEFAULT, H5P_DEFAULT));
  }
}

// Rewrites dataset `name` with a chosen datatype and maybe another shape. The bytes are kept where
// the sizes allow (the datatype message changed only) or the values converted by HDF5.
void retype_dataset(FuzzedDataProvider& p, hid_t file, const std::string& name) {
  if (H5Lexists(file, name.c_str(), H5P_DEFAULT) <= 0) return;
  const hid_t old = H5Dopen2(file, name.c_str(), H5P_DEFAULT);
  if (old < 0) return;
  const hid_t old_type = H5Dget_type(old), old_space = H5Dget_space(old);
  const hssize_t points = H5Sget_simple_extent_npoints(old_space);
  const std::size_t old_size = H5Tget_size(old_type);
  std::vector<unsigned char> raw(static_cast<std::size_t>(points > 0 ? points : 0) * old_size + 64);
  if (points > 0) H5Dread(old, old_type, H5S_ALL, H5S_ALL, H5P_DEFAULT, raw.data());
  H5Dclose(old);
  H5Ldelete(file, name.c_str(), H5P_DEFAULT);
  const hid_t type = make_type(p);
  hid_t space = -1;
  std::vector<hsize_t> dims;
  if (p.ConsumeBool()) space = make_space(p, dims);
  else space = H5Scopy(old_space);
  const hid_t set = H5Dcreate2(file, name.c_str(), type, space, H5P_DEFAULT, H5P_DEFAULT, H5P_DEFAULT);
  if (set >= 0) {
    const hssize_t n = H5Sget_simple_extent_npoints(space);
    const std::size_t size = H5Tget_size(type);
    if (n > 0 && H5Tis_variable_str(type) <= 0 && size == old_size && static_cast<std::size_t>(n) * size <= raw.size()) {
      H5Dwrite(set, type, H5S_ALL, H5S_ALL, H5P_DEFAULT, raw.data());  // bytes kept
    } else if (n > 0 && n <= points && H5Tget_class(type) != H5T_STRING && H5Tget_class(old_type) != H5T_STRING) {
      H5Dwrite(set, old_type, H5S_ALL, H5S_ALL, H5P_DEFAULT, raw.data());  // values converted
    }
    H5Dclose(set);
  }
  H5Sclose(space);
  H5Tclose(type);
  H5Tclose(old_type);
  H5Sclose(old_space);
}

void add_attribute(FuzzedDataProvider& p, hid_t file) {
  const std::string object = choose(p, kObjects, std::size(kObjects));
  if (object != "/" && H5Lexists(file, object.c_str(), H5P_DEFAULT) <= 0) return;
  const hid_t o = H5Oopen(file, object.c_str(), H5P_DEFAULT);
  if (o < 0) return;
  const std::string name = p.ConsumeBool() ? choose(p, kAttributeNames, std::size(kAttributeNames)) : p.ConsumeRandomLengthString(12);
  if (!name.empty()) {
    if (H5Aexists(o, name.c_str()) > 0) H5Adelete(o, name.c_str());
    if (!p.ConsumeBool() || name == "format") {  // else: removed only
      const hid_t type = make_type(p);
      std::vector<hsize_t> dims;
      const hid_t space = make_space(p, dims);
      const hid_t a = H5Acreate2(o, name.c_str(), type, space, H5P_DEFAULT, H5P_DEFAULT);
      if (a >= 0) {
        const hssize_t n = H5Sget_simple_extent_npoints(space);
        if (H5Tis_variable_str(type) > 0) {
          std::vector<std::string> text(static_cast<std::size_t>(n > 0 ? n : 0), p.ConsumeRandomLengthString(24));
          std::vector<const char*> pointers;
          for (const auto& t : text) pointers.push_back(t.c_str());
          if (!pointers.empty()) H5Awrite(a, type, pointers.data());
        } else if (n > 0) {
          std::vector<unsigned char> bytes = p.ConsumeBytes<unsigned char>(static_cast<std::size_t>(n) * H5Tget_size(type));
          bytes.resize(static_cast<std::size_t>(n) * H5Tget_size(type));
          H5Awrite(a, type, bytes.data());
        }
        H5Aclose(a);
      }
      H5Sclose(space);
      H5Tclose(type);
    }
  }
  H5Oclose(o);
}

void add_object(FuzzedDataProvider& p, hid_t file) {
  const std::string path = choose(p, kNewPaths, std::size(kNewPaths));
  ensure_groups(file, path);
  if (H5Lexists(file, path.c_str(), H5P_DEFAULT) > 0) return;
  if (p.ConsumeBool()) {
    H5Gclose(H5Gcreate2(file, path.c_str(), H5P_DEFAULT, H5P_DEFAULT, H5P_DEFAULT));
  } else {
    const hid_t type = H5Tcopy(H5T_NATIVE_DOUBLE);
    const hsize_t n = p.ConsumeIntegralInRange<hsize_t>(0, 16);
    const hid_t space = H5Screate_simple(1, &n, nullptr);
    const hid_t set = H5Dcreate2(file, path.c_str(), type, space, H5P_DEFAULT, H5P_DEFAULT, H5P_DEFAULT);
    if (set >= 0) {
      std::vector<double> values(n, 1.0);
      if (n) H5Dwrite(set, H5T_NATIVE_DOUBLE, H5S_ALL, H5S_ALL, H5P_DEFAULT, values.data());
      H5Dclose(set);
    }
    H5Sclose(space);
    H5Tclose(type);
  }
}

// A small synthetic results file: 6 samples, 3 layers, 4 contacts.
void write_base_results(const std::string& path) {
  granwave::Config config = granwave::parse_config("name = \"fuzz\"\n[packing]\nnx = 3\nny = 3\nlayers = 3\n", "fuzz.toml");
  granwave::WaveResult r;
  auto& rec = r.recording;
  rec.layers = 3;
  for (int t = 0; t < 6; ++t) {
    rec.time.push_back(t * 1e-6);
    rec.kinetic.push_back(1e-12 * t);
    rec.elastic.push_back(1e-9);
    for (int l = 0; l < 3; ++l) {
      for (int k = 0; k < 9; ++k) rec.stress.push_back(k == 8 ? 7e4 + t * l : 0.0);
      for (int k = 0; k < 3; ++k) rec.layer_velocity.push_back(k == 2 ? 1e-3 * t : 0.0);
      rec.contacts.push_back(t == 3 && l == 1 ? 100.0 : 108.0);
    }
  }
  r.layer_z = {1e-3, 2.4e-3, 3.8e-3};
  r.equilibrium_stress.assign(27, 0.0);
  for (int l = 0; l < 3; ++l) r.equilibrium_stress[9 * l + 8] = 7e4;
  r.mean_equilibrium_stress[8] = 7e4;
  r.sigma_zz0 = 7e4;
  r.layer_spacing = 1.4135e-3;
  r.time_step = 1e-7;
  r.sample_interval = 1e-6;
  r.steps = 50;
  r.network.branch = {{2e-3, 0, 0}, {0, 2e-3, 0}, {1e-3, 1e-3, 1.4e-3}, {-1e-3, 1e-3, 1.4e-3}};
  r.network.weight = {1, 1, 0.5, 0.5};
  r.network.stiffness = 1e5;
  r.network.volume = 1e-7;
  r.network.mass = 1e-4;
  granwave::write_results(path, config, r, "packing.h5");
}

}  // namespace

extern "C" int LLVMFuzzerInitialize(int*, char***) {
  packing_base = temporary("granwave-fuzz-structure-packing");
  results_base = temporary("granwave-fuzz-structure-results");
  scratch = temporary("granwave-fuzz-structure");
  std::atexit(remove_files);
  H5::Exception::dontPrint();
  try {
    granwave::LatticeSpec spec;
    spec.nx = 3;
    spec.ny = 3;
    spec.nz = 2;
    spec.frozen_ends = false;
    granwave::PackingInfo info;
    info.config_toml = "name = \"fuzz\"\n[packing]\nnx = 3\nny = 3\nlayers = 2\nboundary_z = \"free\"\n";
    info.stiffness = 1e5;
    info.relaxed = true;
    info.coordination_number = 12;
    granwave::save_packing(packing_base, granwave::build_fcc_square_layers(spec), info);
    granwave::load_packing(packing_base);
    write_base_results(results_base);
    granwave::read_case_data(results_base);
    granwave::describe_file(results_base);
  } catch (const std::exception& e) {
    std::fprintf(stderr, "fuzz_hdf5_structure: cannot make the base files: %s\n", e.what());
    std::abort();
  }
  return 0;
}

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  FuzzedDataProvider p(data, size);
  const bool packing = p.ConsumeBool();
  std::filesystem::copy_file(packing ? packing_base : results_base, scratch, std::filesystem::copy_options::overwrite_existing);
  H5::Exception::dontPrint();
  const int checksum = p.ConsumeIntegralInRange<int>(0, 3);  // 0: keep, 1: drop, 2-3: recompute
  granwave::h5::accept_files_without_checksum(p.ConsumeBool());
  {
    const hid_t file = H5Fopen(scratch.c_str(), H5F_ACC_RDWR, H5P_DEFAULT);
    if (file < 0) {
      std::fprintf(stderr, "fuzz_hdf5_structure: cannot open the scratch copy\n");
      std::abort();
    }
    for (int i = 0; i < 6 && p.remaining_bytes() > 0; ++i) {
      switch (p.ConsumeIntegralInRange<int>(0, 4)) {
        case 0:
        case 1:
          retype_dataset(p, file, packing ? choose(p, kPackingDatasets, std::size(kPackingDatasets))
                                          : choose(p, kResultsDatasets, std::size(kResultsDatasets)));
          break;
        case 2: add_attribute(p, file); break;
        case 3: add_object(p, file); break;
        default: {
          const std::string name = packing ? choose(p, kPackingDatasets, std::size(kPackingDatasets))
                                           : choose(p, kResultsDatasets, std::size(kResultsDatasets));
          if (H5Lexists(file, name.c_str(), H5P_DEFAULT) > 0) H5Ldelete(file, name.c_str(), H5P_DEFAULT);
        }
      }
    }
    if (checksum != 0 && H5Aexists(file, "checksum") > 0) H5Adelete(file, "checksum");
    H5Fclose(file);
    H5Eclear2(H5E_DEFAULT);
  }
  if (checksum >= 2) {
    try {
      H5::H5File f(scratch, H5F_ACC_RDWR);
      granwave::h5::write_checksum(f);  // as an attacker would
    } catch (const std::exception&) {
      // content granwave's digest refuses to hash (an Error): the file goes without checksum
    } catch (const H5::Exception&) {
    }
  }
  granwave::fuzz::expect_success_or_error("fuzz_hdf5_structure", "a reader", [&] {
    if (packing) {
      granwave::PackingInfo info;
      (void)granwave::load_packing(scratch, &info);
    } else {
      (void)granwave::read_case_data(scratch);
    }
  });
  granwave::fuzz::expect_success_or_error("fuzz_hdf5_structure", "describe_file", [&] { (void)granwave::describe_file(scratch); });
  return 0;
}
