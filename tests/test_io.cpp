// Packing and results files: round trips, and refusal of files that are not ours; the
// conventions of format version 2 (units, long_name, dimension scales, compression, derived
// datasets on request) and the reading of version 1 files (tests/reference/format-v1/).
#include <gtest/gtest.h>

#include <H5Cpp.h>
#include <hdf5_hl.h>

#include <cmath>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <functional>
#include <tuple>

#include "granwave/core/error.hpp"
#include "granwave/io/analysis_file.hpp"
#include "granwave/io/atomic_file.hpp"
#include "granwave/io/file_info.hpp"
#include "granwave/io/file_schema.hpp"
#include "granwave/io/hdf5_disk_driver.hpp"
#include "granwave/io/hdf5_util.hpp"
#include "granwave/io/results_file.hpp"
#include "granwave/packing/packing_file.hpp"
#include "granwave/study/analyse_case.hpp"
#include "granwave/study/relax_case.hpp"
#include "granwave/study/wave_experiment.hpp"
#include "test_support.hpp"

using namespace granwave;
namespace fs = std::filesystem;

namespace {

fs::path scratch(const std::string& name) {
  const fs::path dir = fs::temp_directory_path() / ("granwave-test-io-" + std::to_string(::getpid()));
  fs::create_directories(dir);
  return dir / name;
}

std::string error_loading(const fs::path& p) {
  try {
    load_packing(p);
  } catch (const Error& e) {
    return e.what();
  }
  return "";
}

// A short wave run of a small polydisperse case, once per process: its config and result.
struct SmallRun {
  Config config;
  WaveResult result;
};
const SmallRun& small_run() {
  static const SmallRun run = [] {
    SmallRun r;
    r.config = test::small_case(12, 1.0);
    r.config.wave.duration = 3e-5;
    Progress quiet(true);
    r.result = run_wave(relax_case(r.config, quiet).packing, r.config, quiet);
    return r;
  }();
  return run;
}

// Writes the small run's results.h5 with `derived` and the deflate level given; returns its path.
fs::path small_results(const std::string& name, const std::string& derived = "none", int level = Config{}.output.deflate_level) {
  Config c = small_run().config;
  c.output.derived = derived;
  c.output.deflate_level = level;
  const fs::path p = scratch(name);
  write_results(p, c, small_run().result, "packing.h5");
  return p;
}

// Every dataset of an open file, by path.
std::vector<std::string> dataset_paths(const H5::Group& g, const std::string& path = "/") {
  std::vector<std::string> out;
  for (hsize_t k = 0; k < g.getNumObjs(); ++k) {
    const std::string name = g.getObjnameByIdx(k), child = path + name;
    if (g.childObjType(name) == H5O_TYPE_DATASET) out.push_back(child);
    if (g.childObjType(name) == H5O_TYPE_GROUP) {
      const auto sub = dataset_paths(g.openGroup(name), child + "/");
      out.insert(out.end(), sub.begin(), sub.end());
    }
  }
  return out;
}

const fs::path kVersion1 = fs::path(GRANWAVE_SOURCE_DIR) / "tests" / "reference" / "format-v1";

bool have_h5py() { return std::system("/usr/bin/python3 -c 'import h5py' > /dev/null 2>&1") == 0; }

// Runs a Python script with h5py on `file`: its exit status (0: every assert held).
int python_on(const std::string& script, const fs::path& file) {
  const fs::path py = scratch("check.py");
  std::ofstream(py) << script;
  return std::system(("/usr/bin/python3 " + py.string() + " " + file.string()).c_str());
}

}  // namespace

TEST(IoFiles, EveryDatasetOfEveryFormatHasUnitsAndALongNameInTheSchema) {
  for (const char* format : {"granwave-packing", "granwave-results", "granwave-analysis", "granwave-checkpoint"}) {
    int datasets = 0;
    for (const auto& e : schema::entries(format)) {
      if (e.kind != schema::Kind::Dataset) continue;
      ++datasets;
      EXPECT_FALSE(e.units.empty()) << format << " " << e.path << ": no units (\"1\" for dimensionless)";
      EXPECT_FALSE(e.long_name.empty()) << format << " " << e.path << ": no long_name";
      for (const auto& d : e.dims)
        if (!d.empty()) {
          const schema::Entry* scale = schema::find(format, d);
          EXPECT_TRUE(scale && scale->scale) << e.path << " is attached to " << d << ", which is no dimension scale";
        }
    }
    EXPECT_GT(datasets, 0) << format;
  }
}

TEST(IoFiles, EveryDatasetOfAResultsFileCarriesTheUnitsAndLongNameOfTheSchema) {
  const fs::path p = small_results("units.h5");
  H5::H5File f = h5::open_checked(p.string(), "granwave-results");
  EXPECT_EQ(h5::read_int_attribute(f, "format_version", p.string()), 2);
  const auto paths = dataset_paths(f.openGroup("/"));
  EXPECT_GE(paths.size(), 18u);
  for (const auto& path : paths) {
    const schema::Entry* e = schema::find("granwave-results", path);
    ASSERT_TRUE(e) << path;
    H5::DataSet set = f.openDataSet(path);
    EXPECT_EQ(h5::read_string_attribute(set, "units", p.string()), e->units) << path;
    EXPECT_EQ(h5::read_string_attribute(set, "long_name", p.string()), e->long_name) << path;
  }
  EXPECT_EQ(h5::read_string_attribute(f.openDataSet("stress"), "units", p.string()), "Pa");
  EXPECT_EQ(h5::read_string_attribute(f.openDataSet("time"), "units", p.string()), "s");
  EXPECT_EQ(h5::read_string_attribute(f.openDataSet("layer_velocity"), "units", p.string()), "m/s");
}

TEST(IoFiles, PackingAndAnalysisDatasetsCarryUnitsToo) {
  Progress quiet(true);
  const RelaxedCase relaxed = relax_case(small_run().config, quiet);
  const fs::path packing = scratch("units-packing.h5");
  save_packing(packing, relaxed.packing, relaxed.info);
  const fs::path results = small_results("units-results.h5");
  const fs::path analysis = scratch("units-analysis.h5");
  write_analysis(analysis, analyse(read_case_data(results)));
  for (const auto& [file, format] : {std::pair{packing, "granwave-packing"}, {analysis, "granwave-analysis"}}) {
    H5::H5File f = h5::open_checked(file.string(), format);
    for (const auto& path : dataset_paths(f.openGroup("/"))) {
      H5::DataSet set = f.openDataSet(path);
      EXPECT_TRUE(set.attrExists("units") && set.attrExists("long_name")) << file << " " << path;
    }
  }
  H5::H5File f = h5::open_checked(analysis.string(), "granwave-analysis");
  EXPECT_EQ(h5::read_string_attribute(f.openDataSet("theory/christoffel/speed"), "units", analysis.string()), "m/s");
  EXPECT_EQ(h5::read_string_attribute(f.openDataSet("spectra/power"), "units", analysis.string()), "Pa^2/Hz");
}

TEST(IoFiles, TheSignalsOfAResultsFileHaveTimeAndLayerZAsDimensionScales) {
  const fs::path p = small_results("scales.h5");
  {
    H5::H5File f(p.string(), H5F_ACC_RDONLY);
    const H5::DataSet time = f.openDataSet("time"), z = f.openDataSet("layer_z");
    EXPECT_GT(H5DSis_scale(time.getId()), 0);
    EXPECT_GT(H5DSis_scale(z.getId()), 0);
    for (const char* signal : {"sigma_zz", "stress", "layer_velocity", "layer_contacts"}) {
      const H5::DataSet set = f.openDataSet(signal);
      EXPECT_GT(H5DSis_attached(set.getId(), time.getId(), 0), 0) << signal << ": time on dimension 0";
      EXPECT_GT(H5DSis_attached(set.getId(), z.getId(), 1), 0) << signal << ": layer_z on dimension 1";
      EXPECT_EQ(H5DSis_attached(set.getId(), z.getId(), 0), 0) << signal;
    }
    EXPECT_GT(H5DSis_attached(f.openDataSet("energy/kinetic").getId(), time.getId(), 0), 0);
    EXPECT_GT(H5DSis_attached(f.openDataSet("equilibrium/layer_stress").getId(), z.getId(), 0), 0);
  }
  if (!have_h5py()) GTEST_SKIP() << "no python3-h5py";
  EXPECT_EQ(python_on("import h5py, sys\n"
                      "f = h5py.File(sys.argv[1], 'r')\n"
                      "assert f['sigma_zz'].dims[0][0].name == '/time', f['sigma_zz'].dims[0][0].name\n"
                      "assert f['sigma_zz'].dims[1][0].name == '/layer_z'\n"
                      "assert f['stress'].dims[1][0].name == '/layer_z' and f['stress'].dims[3][0].name == '/component'\n"
                      "assert list(f['component'][:]) == [0, 1, 2]\n"
                      "assert f['energy/elastic'].dims[0][0].name == '/time'\n"
                      "assert f['time'].attrs['units'] == 's' and f['sigma_zz'].attrs['units'] == 'Pa'\n",
                      p),
            0);
}

TEST(IoFiles, NetcdfReadersSeeTheSignalsDimensionsByName) {
  // h5netcdf (xarray's engine="h5netcdf") and netCDF-C refuse a dataset with some dimensions
  // labelled and others not: every dimension of a signal has its scale
  if (std::system("/usr/bin/python3 -c 'import h5netcdf' > /dev/null 2>&1") != 0) GTEST_SKIP() << "no python3-h5netcdf";
  const fs::path p = small_results("netcdf.h5");
  EXPECT_EQ(python_on("import h5netcdf, sys\n"
                      "f = h5netcdf.File(sys.argv[1], 'r', phony_dims='sort')\n"
                      "assert f['sigma_zz'].dimensions == ('time', 'layer_z'), f['sigma_zz'].dimensions\n"
                      "assert f['stress'].dimensions == ('time', 'layer_z', 'component', 'component')\n"
                      "assert f['layer_velocity'].dimensions == ('time', 'layer_z', 'component')\n"
                      "assert f['energy/kinetic'].dimensions == ('time',)\n"
                      "assert f['equilibrium/layer_stress'].dimensions == ('layer_z', 'component', 'component')\n"
                      "assert f['sigma_zz'].attrs['units'] == 'Pa'\n",
                      p),
            0);
  if (std::system("command -v ncdump > /dev/null 2>&1") != 0) return;  // no netcdf-bin
  EXPECT_EQ(std::system(("ncdump -h " + p.string() + " | grep -q 'double stress(time, layer_z, component, component)'").c_str()), 0)
      << "netCDF-C reads the file with its dimensions";
}

TEST(IoFiles, LargeDatasetsAreShuffledAndDeflatedButSmallAndNoiseLikeOnesOnlyChecksummed) {
  const fs::path p = small_results("filters.h5");
  H5::H5File f(p.string(), H5F_ACC_RDONLY);
  auto filters = [&](const char* name) {
    const hid_t plist = H5Dget_create_plist(f.openDataSet(name).getId());
    std::vector<H5Z_filter_t> out;
    for (int k = 0; k < H5Pget_nfilters(plist); ++k) {
      unsigned flags = 0;
      std::size_t n = 0;
      unsigned filter_config = 0;
      out.push_back(H5Pget_filter2(plist, static_cast<unsigned>(k), &flags, &n, nullptr, 0, nullptr, &filter_config));
    }
    H5Pclose(plist);
    return out;
  };
  ASSERT_GE(f.openDataSet("contacts/branch").getStorageSize(), 1u);
  EXPECT_EQ(filters("contacts/branch"), (std::vector<H5Z_filter_t>{H5Z_FILTER_SHUFFLE, H5Z_FILTER_DEFLATE, H5Z_FILTER_FLETCHER32}))
      << "shuffle, deflate, then fletcher32 over the stored chunk";
  EXPECT_EQ(filters("contacts/weight"), (std::vector<H5Z_filter_t>{H5Z_FILTER_SHUFFLE, H5Z_FILTER_DEFLATE, H5Z_FILTER_FLETCHER32}));
  EXPECT_EQ(filters("sigma_zz"), (std::vector<H5Z_filter_t>{H5Z_FILTER_FLETCHER32})) << "31 x 12 values, under 4 KiB";
  EXPECT_EQ(filters("stress"), (std::vector<H5Z_filter_t>{H5Z_FILTER_FLETCHER32})) << "noise-like: not deflated (schema)";
  EXPECT_EQ(filters("equilibrium/stress"), (std::vector<H5Z_filter_t>{H5Z_FILTER_FLETCHER32})) << "9 values: not compressed";
}

TEST(IoFiles, CompressionChangesNeitherTheValuesNorTheChecksum) {
  const fs::path plain = small_results("level0.h5", "none", 0), packed = small_results("level6.h5", "none", 6);
  EXPECT_LT(fs::file_size(packed), fs::file_size(plain));
  EXPECT_EQ(h5::deflate_level(), h5::kDefaultDeflateLevel) << "a results file's level is its own, the others' stay";
  H5::H5File a = h5::open_checked(plain.string(), "granwave-results"), b = h5::open_checked(packed.string(), "granwave-results");
  // the same content at two levels (the results files above differ in their config's deflate_level)
  std::string sums[2];
  for (int level : {0, 6}) {
    const int before = h5::deflate_level();
    h5::set_deflate_level(level);
    const fs::path p = scratch("same-content.h5");
    h5::write_file_atomically(p, "granwave-results", [&](H5::H5File& f) {
      h5::write(f, "sigma_zz", small_run().result.recording.stress, {small_run().result.recording.samples(), 12 * 9});
    });
    h5::set_deflate_level(before);
    H5::H5File f(p.string(), H5F_ACC_RDONLY);
    sums[level ? 1 : 0] = h5::read_string_attribute(f, "checksum", p.string());
  }
  EXPECT_EQ(sums[0], sums[1]) << "the checksum is over the values, which deflate keeps bit for bit";
  for (const auto& path : dataset_paths(a.openGroup("/"))) {
    if (a.openDataSet(path).getDataType().getClass() != H5T_FLOAT) continue;
    const auto x = h5::read_doubles(a, path, "a"), y = h5::read_doubles(b, path, "b");
    ASSERT_EQ(x.data.size(), y.data.size()) << path;
    EXPECT_EQ(0, std::memcmp(x.data.data(), y.data.data(), x.data.size() * sizeof(double))) << path;
  }
}

TEST(IoFiles, SigmaZzScaledIsStoredOnlyWhenTheDerivedDatasetsAreRequested) {
  const fs::path lean = small_results("lean.h5", "none"), full = small_results("full.h5", "all");
  H5::H5File a = h5::open_checked(lean.string(), "granwave-results"), b = h5::open_checked(full.string(), "granwave-results");
  EXPECT_FALSE(a.nameExists("sigma_zz_scaled"));
  ASSERT_TRUE(b.nameExists("sigma_zz_scaled"));
  EXPECT_TRUE(a.nameExists("sigma_zz") && a.nameExists("stress"));
  const auto szz = h5::read_doubles(b, "sigma_zz", "b").data, scaled = h5::read_doubles(b, "sigma_zz_scaled", "b").data;
  const double szz0 = h5::read_double_attribute(b, "sigma_zz0", "b");
  ASSERT_EQ(szz.size(), scaled.size());
  for (std::size_t k = 0; k < szz.size(); ++k) ASSERT_EQ(scaled[k], szz[k] / szz0) << k;
  EXPECT_EQ(read_case_data(lean).signal, read_case_data(full).signal) << "the analysis reads the same signal from both";
}

TEST(IoFiles, AResultsFileWithoutSigmaZzIsReadFromTheZzComponentOfItsStressTensors) {
  const fs::path full = small_results("with-szz.h5"), bare = scratch("without-szz.h5");
  fs::copy_file(full, bare, fs::copy_options::overwrite_existing);
  {
    H5::H5File f(bare.string(), H5F_ACC_RDWR);
    f.unlink("sigma_zz");
    f.removeAttr("checksum");
  }
  h5::accept_files_without_checksum(true);
  const CaseData without = read_case_data(bare);
  h5::accept_files_without_checksum(false);
  EXPECT_EQ(without.signal, read_case_data(full).signal);
}

TEST(IoFiles, VersionOneFilesOfAnEarlierGranwaveAreStillRead) {
  // written by granwave 0.1.0 (commit 457db32) from tests/reference/format-v1/tiny-v1.toml
  const fs::path results = kVersion1 / "results.h5", packing = kVersion1 / "packing.h5", analysis = kVersion1 / "analysis.h5";
  {
    H5::H5File f = h5::open_checked(results.string(), "granwave-results");
    EXPECT_EQ(h5::read_int_attribute(f, "format_version", results.string()), 1);
    EXPECT_TRUE(f.nameExists("sigma_zz_scaled")) << "version 1 stored the derived datasets";
    EXPECT_FALSE(f.openDataSet("sigma_zz").attrExists("units")) << "and no units";
  }
  const CaseData d = read_case_data(results);
  EXPECT_EQ(d.layers, 12u);
  EXPECT_EQ(d.samples, 21u);
  const AnalysisResult r = analyse(d);
  EXPECT_EQ(r.picks.size(), 12u);
  const Packing p = load_packing(packing);
  EXPECT_EQ(p.particles.size(), 9u * 14u) << "3 x 3 spheres in 12 layers and the two frozen ones";
  H5::H5File a = h5::open_checked(analysis.string(), "granwave-analysis");
  EXPECT_EQ(h5::read_int_attribute(a, "format_version", analysis.string()), 1);
  EXPECT_NE(describe_file(analysis).find("format version 1"), std::string::npos);
}

TEST(IoFiles, InfoOfAnAnalysisShowsTheAttributesOfItsSpeedFitsAndTheUnitsOfItsDatasets) {
  const fs::path analysis = scratch("info-analysis.h5");
  write_analysis(analysis, analyse(read_case_data(small_results("info-results.h5"))));
  const std::string info = describe_file(analysis);
  EXPECT_NE(info.find("/speed/main_lobe/  group"), std::string::npos) << info;
  EXPECT_NE(info.find("@speed_error = "), std::string::npos) << info;
  EXPECT_NE(info.find("/speed/main_lobe/residual_time"), std::string::npos) << info;
  EXPECT_NE(info.find("/theory/christoffel/speed  [3][3] float64 [m/s]"), std::string::npos) << info;
  EXPECT_NE(info.find("/dispersion/ridge/  group"), std::string::npos) << info;
  EXPECT_NE(info.find("@q_at_max = "), std::string::npos) << info;
  EXPECT_NE(info.find("@results_checksum = \"fnv1a64-native:"), std::string::npos) << info;
}

TEST(IoFiles, InfoShowsTheDimensionScalesAndCutsTheConfigToOneLine) {
  const fs::path results = small_results("info-scales.h5");
  const std::string info = describe_file(results);
  EXPECT_NE(info.find("/sigma_zz  [31][12] float64 [Pa]"), std::string::npos) << info;
  EXPECT_NE(info.find("dims (/time, /layer_z)"), std::string::npos) << info;
  EXPECT_NE(info.find("/time  [31] float64 [s]  sample time after the kick  (dimension scale)"), std::string::npos) << info;
  const auto config = info.find("@config = \"");
  ASSERT_NE(config, std::string::npos) << info;
  const std::string line = info.substr(config, info.find('\n', config) - config);
  EXPECT_NE(line.find("\u2026("), std::string::npos) << line;
  EXPECT_NE(line.find(" chars)\""), std::string::npos) << line;
  EXPECT_EQ(info.find("[packing]"), std::string::npos) << "the config is not printed whole";
}

TEST(PackingFile, RoundTripKeepsEveryBit) {
  Progress quiet(true);
  const RelaxedCase relaxed = relax_case(test::small_case(10, 1.0), quiet);
  const fs::path file = scratch("packing.h5");
  save_packing(file, relaxed.packing, relaxed.info);
  PackingInfo info;
  const Packing back = load_packing(file, &info);
  ASSERT_EQ(back.particles.size(), relaxed.packing.particles.size());
  for (std::size_t p = 0; p < back.particles.size(); ++p) {
    EXPECT_EQ(back.particles.position[p].x, relaxed.packing.particles.position[p].x);
    EXPECT_EQ(back.particles.position[p].z, relaxed.packing.particles.position[p].z);
    EXPECT_EQ(back.particles.mass[p], relaxed.packing.particles.mass[p]);
  }
  EXPECT_EQ(back.particles.radius, relaxed.packing.particles.radius);
  EXPECT_EQ(back.particles.layer, relaxed.packing.particles.layer);
  EXPECT_EQ(back.particles.frozen, relaxed.packing.particles.frozen);
  EXPECT_EQ(back.layers, relaxed.packing.layers);
  EXPECT_EQ(info.config_toml, relaxed.info.config_toml);
  EXPECT_TRUE(info.relaxed);
  EXPECT_EQ(info.coordination_number, relaxed.info.coordination_number);
  // no temporary file left behind
  for (const auto& entry : fs::directory_iterator(file.parent_path()))
    EXPECT_EQ(entry.path().string().find(".tmp-"), std::string::npos) << entry.path();
}

TEST(PackingFile, FilesThatAreNotOursAreRefusedClearly) {
  const fs::path text = scratch("notes.h5");
  std::ofstream(text) << "this is not HDF5\n";
  EXPECT_NE(error_loading(text).find("not an HDF5 file"), std::string::npos) << error_loading(text);

  const fs::path foreign = scratch("foreign.h5");
  { H5::H5File f(foreign.string(), H5F_ACC_TRUNC); }
  EXPECT_NE(error_loading(foreign).find("another program"), std::string::npos) << error_loading(foreign);

  const fs::path future = scratch("future.h5");
  {
    H5::H5File f(future.string(), H5F_ACC_TRUNC);
    h5::attribute(f, "format", std::string("granwave-packing"));
    h5::attribute(f, "format_version", std::int64_t{99});
  }
  EXPECT_NE(error_loading(future).find("format version 99"), std::string::npos) << error_loading(future);

  // a good file cut in half
  Progress quiet(true);
  const RelaxedCase relaxed = relax_case(test::small_case(10), quiet);
  const fs::path good = scratch("good.h5"), cut = scratch("cut.h5");
  save_packing(good, relaxed.packing, relaxed.info);
  fs::copy_file(good, cut, fs::copy_options::overwrite_existing);
  fs::resize_file(cut, fs::file_size(good) / 2);
  const std::string m = error_loading(cut);
  EXPECT_NE(m.find(cut.string()), std::string::npos) << m;
  EXPECT_FALSE(m.empty());

  EXPECT_NE(error_loading(scratch("absent.h5")).find("no such file"), std::string::npos);
}

TEST(AtomicOutput, UncommittedOutputLeavesTheOldFile) {
  const fs::path target = scratch("table.md");
  write_text_atomically(target, "old\n");
  {
    AtomicOutput out(target);
    std::ofstream(out.temporary()) << "half-writ";
    // destroyed without commit, as when an error interrupts the writer
  }
  std::ifstream in(target);
  std::string line;
  std::getline(in, line);
  EXPECT_EQ(line, "old");
  EXPECT_FALSE(fs::exists(AtomicOutput(target).temporary()));
}

namespace {

// The chunk shape and filters of a dataset.
struct Storage {
  std::vector<hsize_t> chunk;
  std::vector<H5Z_filter_t> filters;
};
Storage storage_of(const H5::DataSet& set) {
  const H5::DSetCreatPropList create = set.getCreatePlist();
  Storage s;
  s.chunk.resize(static_cast<std::size_t>(set.getSpace().getSimpleExtentNdims()));
  create.getChunk(static_cast<int>(s.chunk.size()), s.chunk.data());
  for (int k = 0; k < create.getNfilters(); ++k) {
    unsigned flags = 0, config = 0;
    std::size_t n = 0;
    char name[64];
    s.filters.push_back(create.getFilter(k, flags, n, nullptr, sizeof name, name, config));
  }
  return s;
}

}  // namespace

// The disk driver on a device that is always full (/dev/full: every write fails with ENOSPC,
// reads give zeros): no call of libhdf5 fails, the data written read back as written (kept in
// memory after the failure), the file closes cleanly, the failure is reported, and libhdf5 goes on
// writing other files whole.
TEST(IoFiles, AFileOnAFullDiskClosesCleanlyReportsTheFailureAndReadsBackWhatWasWritten) {
  if (!fs::exists("/dev/full")) GTEST_SKIP() << "no /dev/full here";
  H5::Exception::dontPrint();
  std::string failure;
  const hid_t access = h5::disk_driver_access(&failure);
  ASSERT_GE(access, 0);
  const hid_t id = H5Fcreate("/dev/full", H5F_ACC_TRUNC, H5P_DEFAULT, access);
  H5Pclose(access);
  ASSERT_GE(id, 0) << failure;
  std::vector<double> values(300000);  // 2.4 MB: written to the device, not only cached
  for (std::size_t i = 0; i < values.size(); ++i) values[i] = std::cos(0.11 * static_cast<double>(i));
  {
    H5::H5File file(id);
    h5::write(file, "values", values, {values.size()});
    H5Fflush(id, H5F_SCOPE_LOCAL);
    EXPECT_EQ(failure, std::strerror(ENOSPC));
    std::vector<double> back(values.size());
    file.openDataSet("values").read(back.data(), H5::PredType::NATIVE_DOUBLE);
    EXPECT_EQ(back, values);
    h5::attribute(file, "after", std::string("the failure"));  // still writable
  }
  EXPECT_GE(H5Fclose(id), 0);
  EXPECT_EQ(failure, std::strerror(ENOSPC)) << "the first failure is the one kept";
  // the next file is written and read whole
  const fs::path next = scratch("after-full.h5");
  h5::write_file_atomically(next, "granwave-checkpoint", [&](H5::H5File& f) { h5::write(f, "position", values, {values.size() / 3, 3}); });
  H5::H5File f = h5::open_checked(next.string(), "granwave-checkpoint");
  std::vector<double> back(values.size());
  f.openDataSet("position").read(back.data(), H5::PredType::NATIVE_DOUBLE);
  EXPECT_EQ(back, values);
}

// The disk driver makes the file as long as libhdf5 allocated it, also where the last bytes
// allocated were never written (a dataset given its space at creation and no values): else the file
// is refused as truncated when it is opened.
TEST(IoFiles, AFileWrittenByTheDiskDriverIsAsLongAsLibhdf5AllocatedIt) {
  H5::Exception::dontPrint();
  const fs::path path = scratch("allocated.h5");
  std::string failure;
  const hid_t access = h5::disk_driver_access(&failure);
  ASSERT_GE(access, 0);
  const hid_t id = H5Fcreate(path.c_str(), H5F_ACC_TRUNC, H5P_DEFAULT, access);
  H5Pclose(access);
  ASSERT_GE(id, 0) << failure;
  const hsize_t n = 1 << 18;  // 2 MB of doubles, allocated last and never written
  const hid_t space = H5Screate_simple(1, &n, nullptr), create = H5Pcreate(H5P_DATASET_CREATE);
  H5Pset_alloc_time(create, H5D_ALLOC_TIME_EARLY);
  H5Pset_fill_time(create, H5D_FILL_TIME_NEVER);
  const hid_t set = H5Dcreate2(id, "unwritten", H5T_NATIVE_DOUBLE, space, H5P_DEFAULT, create, H5P_DEFAULT);
  EXPECT_GE(set, 0);
  H5Dclose(set), H5Pclose(create), H5Sclose(space);
  EXPECT_GE(H5Fclose(id), 0);
  EXPECT_EQ(failure, "");
  EXPECT_GE(fs::file_size(path), n * sizeof(double));
  const hid_t again = H5Fopen(path.c_str(), H5F_ACC_RDONLY, H5P_DEFAULT);
  EXPECT_GE(again, 0) << "refused: " << h5::hdf5_error_detail();
  if (again >= 0) H5Fclose(again);
}

TEST(IoFiles, ADatasetWrittenPieceByPieceIsStoredAndReadAsOneWrittenWhole) {
  // 200,000 rows of 3 doubles (4.8 MB: chunks of 25,000 rows) and 300,000 int32 (1.2 MB: two
  // chunks), written whole in one file and piece by piece in another
  const hsize_t rows = 200000, ints = 300000;
  std::vector<double> values(3 * rows);
  for (std::size_t i = 0; i < values.size(); ++i) values[i] = std::sin(0.37 * static_cast<double>(i)) * 1e-3;
  std::vector<std::int32_t> ids(ints);
  for (std::size_t i = 0; i < ids.size(); ++i) ids[i] = static_cast<std::int32_t>((i * 2654435761u) % 1000003u);
  const fs::path whole = scratch("whole.h5"), pieces = scratch("pieces.h5");
  h5::write_file_atomically(whole, "granwave-checkpoint", [&](H5::H5File& f) {
    h5::write(f, "position", values, {rows, 3});
    H5::Group t = f.createGroup("tangential");
    h5::write(t, "first", ids, {ints});
  });
  std::vector<std::pair<hsize_t, hsize_t>> asked, asked_ints;
  h5::write_file_atomically(pieces, "granwave-checkpoint", [&](H5::H5File& f) {
    h5::write_rows(f, "position", {rows, 3}, std::function<void(hsize_t, hsize_t, double*)>([&](hsize_t first, hsize_t count, double* out) {
                     asked.emplace_back(first, count);
                     std::memcpy(out, values.data() + 3 * first, 3 * count * sizeof(double));
                   }));
    H5::Group t = f.createGroup("tangential");
    h5::write_rows(t, "first", {ints}, std::function<void(hsize_t, hsize_t, std::int32_t*)>([&](hsize_t first, hsize_t count, std::int32_t* out) {
                     asked_ints.emplace_back(first, count);
                     std::memcpy(out, ids.data() + first, count * sizeof(std::int32_t));
                   }));
  });
  H5::H5File a = h5::open_checked(whole.string(), "granwave-checkpoint"), b = h5::open_checked(pieces.string(), "granwave-checkpoint");
  // asked for consecutive pieces of one chunk each, from row 0 to the end
  const Storage sa = storage_of(a.openDataSet("position")), sb = storage_of(b.openDataSet("position"));
  ASSERT_EQ(sa.chunk.size(), 2u);
  EXPECT_LT(sa.chunk[0], rows) << "the case must span several chunks";
  EXPECT_EQ(sb.chunk, sa.chunk);
  EXPECT_EQ(sb.filters, sa.filters);
  for (const auto& [got, chunk_rows, total] : {std::tuple(&asked, sa.chunk[0], rows),
                                                std::tuple(&asked_ints, storage_of(a.openDataSet("tangential/first")).chunk[0], ints)}) {
    ASSERT_FALSE(got->empty());
    hsize_t next = 0;
    for (const auto& [first, count] : *got) {
      EXPECT_EQ(first, next);
      EXPECT_EQ(count, std::min(chunk_rows, total - first));
      next = first + count;
    }
    EXPECT_EQ(next, total);
  }
  EXPECT_EQ(asked_ints.size(), 2u);
  // the same numbers, bit for bit, and so the same checksum
  const auto x = h5::read_doubles(b, "position", "pieces");
  ASSERT_EQ(x.data.size(), values.size());
  EXPECT_EQ(0, std::memcmp(x.data.data(), values.data(), values.size() * sizeof(double)));
  EXPECT_EQ(h5::read_ints(b.openGroup("tangential"), "first", "pieces").data, ids);
  EXPECT_EQ(h5::read_string_attribute(a, "checksum", "whole"), h5::read_string_attribute(b, "checksum", "pieces"));
}

TEST(IoFiles, TheChecksumCoversEveryPieceOfADatasetTooLargeToBeReadWhole) {
  // 400,000 rows of 3 doubles (9.6 MB): the checksum reads it in pieces of about 4 MiB. A value
  // changed in the first, a middle or the last row (through HDF5, so that the chunk's own
  // fletcher32 still holds) is caught by the checksum.
  const hsize_t rows = 400000;
  std::vector<double> values(3 * rows);
  for (std::size_t i = 0; i < values.size(); ++i) values[i] = 1.0 + 1e-6 * static_cast<double>(i % 977);
  for (const hsize_t row : {hsize_t{0}, rows / 2 + 7, rows - 1}) {
    const fs::path p = scratch("large.h5");
    h5::write_file_atomically(p, "granwave-checkpoint", [&](H5::H5File& f) { h5::write(f, "position", values, {rows, 3}); });
    EXPECT_NO_THROW(h5::open_checked(p.string(), "granwave-checkpoint").close());
    {
      H5::H5File f(p.string(), H5F_ACC_RDWR);
      H5::DataSet set = f.openDataSet("position");
      H5::DataSpace space = set.getSpace();
      const hsize_t start[2] = {row, 2}, count[2] = {1, 1};
      space.selectHyperslab(H5S_SELECT_SET, count, start);
      const double changed = 2.5;
      set.write(&changed, H5::PredType::NATIVE_DOUBLE, H5::DataSpace(1, count), space);
    }
    try {
      h5::open_checked(p.string(), "granwave-checkpoint");
      ADD_FAILURE() << "a value changed in row " << row << " went unseen";
    } catch (const Error& e) {
      EXPECT_NE(std::string(e.what()).find("does not match the checksum"), std::string::npos) << e.what();
    }
  }
}
