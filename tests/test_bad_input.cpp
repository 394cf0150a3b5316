// Bad input gets a clear error, and nothing is lost.
//
// One row per bad input: the real `granwave` binary is run on it in a sandbox folder, and each row
// asserts the exit status (2: bad input), that stderr names the key or file AND says how to fix it
// (specific substrings), that no HDF5 error stack or uncaught exception is printed, and that the
// sandbox is byte for byte as it was before: files already there (results.h5, packing.h5,
// analysis.h5 in an output folder) are untouched, and no partial file, temporary `*.tmp-*` file or
// output folder is left behind.
//
// The valid files the bad ones are made from (a tiny relaxed packing, its results and analysis,
// and a record too short for the analysis) are made once per build of the binary and shared by
// the test processes (ctest runs each row as its own process).
#include <gtest/gtest.h>
#include <sys/wait.h>
#include <unistd.h>

#include <H5Cpp.h>

#include <cctype>
#include <cstdlib>
#include <filesystem>
#include <fmt/format.h>
#include <fstream>
#include <functional>
#include <iostream>
#include <map>
#include <random>
#include <sstream>
#include <string>
#include <vector>

#include "granwave/io/config.hpp"
#include "granwave/io/hdf5_util.hpp"
#include "test_files.hpp"

namespace fs = std::filesystem;
using namespace granwave;

namespace {

using test::read_file;
using test::snapshot;
using test::write_file;

std::string quote(const fs::path& p) { return "'" + p.string() + "'"; }

struct Outcome {
  int code = -1;
  std::string out, err;
};

// Runs `granwave ARGS` in `dir`; stdout and stderr apart.
Outcome run_granwave(const std::string& args, const fs::path& dir) {
  const fs::path logs = fs::temp_directory_path() / fmt::format("granwave-bad-input-logs-{}", ::getpid());
  fs::create_directories(logs);
  const std::string command = fmt::format("cd {} && {} {} > {} 2> {}", quote(dir), GRANWAVE_BINARY, args,
                                          quote(logs / "out"), quote(logs / "err"));
  const int status = std::system(command.c_str());
  Outcome o;
  o.code = WIFEXITED(status) ? WEXITSTATUS(status) : -1;
  o.out = read_file(logs / "out");
  o.err = read_file(logs / "err");
  return o;
}

bool have_h5py() {
  static const bool yes = std::system("/usr/bin/python3 -c 'import h5py, numpy' > /dev/null 2>&1") == 0;
  return yes;
}

bool python(const std::string& script, const fs::path& file) {
  const fs::path py = fs::temp_directory_path() / fmt::format("granwave-bad-input-{}.py", ::getpid());
  write_file(py, script);
  return std::system(fmt::format("/usr/bin/python3 {} {}", quote(py), quote(file)).c_str()) == 0;
}

// ------------------------------------------------------------------------------ fixtures

const char* kGoodCase = "name = \"bad-input\"\n[packing]\nlayers = 30\n";  // wave.duration automatic
const char* kShortCase = "name = \"bad-input\"\n[packing]\nlayers = 30\n[wave]\nduration = 5e-5\n";

// good/{packing,results,analysis}.h5 of kGoodCase, short/results.h5 of kShortCase (from the same
// packing), good.toml and short.toml. Made once per build of the binary; made in a staging folder
// and renamed into place, so that test processes running side by side never see half of it.
fs::path fixtures() {
  static const fs::path dir = [] {
    std::error_code ec;
    const auto stamp = fs::last_write_time(GRANWAVE_BINARY, ec).time_since_epoch().count();
    const std::size_t key = std::hash<std::string>{}(std::string(GRANWAVE_BINARY) + std::to_string(stamp));
    const fs::path final_dir = fs::temp_directory_path() / fmt::format("granwave-bad-input-fixtures-{:016x}", key);
    if (fs::exists(final_dir / "complete")) return final_dir;
    const fs::path staging = fs::temp_directory_path() / fmt::format("granwave-bad-input-staging-{}", ::getpid());
    fs::remove_all(staging, ec);
    fs::create_directories(staging);
    write_file(staging / "good.toml", kGoodCase);
    write_file(staging / "short.toml", kShortCase);
    const Outcome run = run_granwave("run good.toml --out good --quiet --threads 1", staging);
    EXPECT_EQ(run.code, 0) << run.out << run.err;
    const Outcome analyse = run_granwave("analyse good", staging);
    EXPECT_EQ(analyse.code, 0) << analyse.out << analyse.err;
    const Outcome short_run = run_granwave("run short.toml --packing good/packing.h5 --out short --quiet --threads 1", staging);
    EXPECT_EQ(short_run.code, 0) << short_run.out << short_run.err;
    write_file(staging / "complete", "");
    fs::rename(staging, final_dir, ec);  // fails if another process got there first: use theirs
    if (ec) fs::remove_all(staging, ec);
    return final_dir;
  }();
  return dir;
}

fs::path fixture(const std::string& name) {
  const fs::path p = fixtures() / name;
  if (!fs::exists(p)) ADD_FAILURE() << "fixture " << p << " was not made";
  return p;
}

// ------------------------------------------------------------------------------ file damage

void copy_fixture(const std::string& from_fixture, const fs::path& to) {
  if (to.has_parent_path()) fs::create_directories(to.parent_path());
  fs::copy_file(fixture(from_fixture), to, fs::copy_options::overwrite_existing);
}

void truncate_half(const fs::path& p) { fs::resize_file(p, fs::file_size(p) / 2); }

// Random bytes (fixed seed) over `count` bytes from `offset` (< 0: the middle of the file).
void scribble(const fs::path& p, long offset = -1, std::size_t count = 256) {
  std::string bytes = read_file(p);
  std::size_t start = offset < 0 ? bytes.size() / 2 : static_cast<std::size_t>(offset);
  std::mt19937 random(12345);
  for (std::size_t i = start; i < std::min(bytes.size(), start + count); ++i) bytes[i] = static_cast<char>(random() & 0xff);
  write_file(p, bytes);
}

// An HDF5 file of another program: h5py's when there is one (as a user would make it), else the
// HDF5 C++ API's. Either way: a dataset and an attribute, none of granwave's.
void foreign_hdf5(const fs::path& p) {
  fs::create_directories(p.parent_path());
  if (have_h5py() &&
      python("import h5py, numpy, sys\n"
             "with h5py.File(sys.argv[1], 'w') as f:\n"
             "    f['data'] = numpy.arange(100.0)\n"
             "    f.attrs['creator'] = 'another program'\n",
             p))
    return;
  H5::H5File f(p.string(), H5F_ACC_TRUNC);
  h5::write(f, "data", std::vector<double>(100, 1.0), {100});
  h5::attribute(f, "creator", std::string("another program"));
}

// A granwave file whose format_version says another granwave wrote it (h5py where there is one).
void set_format_version(const fs::path& p, std::int64_t version) {
  if (have_h5py() &&
      python(fmt::format("import h5py, numpy, sys\n"
                         "with h5py.File(sys.argv[1], 'r+') as f:\n"
                         "    f.attrs['format_version'] = numpy.int64({})\n", version),
             p))
    return;
  H5::H5File f(p.string(), H5F_ACC_RDWR);
  f.removeAttr("format_version");
  h5::attribute(f, "format_version", version);
}

void set_format(const fs::path& p, const std::string& format) {
  H5::H5File f(p.string(), H5F_ACC_RDWR);
  f.removeAttr("format");
  h5::attribute(f, "format", format);
}

void png(const fs::path& p) {
  // the PNG signature and the start of an IHDR chunk: what a figure looks like to a reader
  write_file(p, std::string("\x89PNG\r\n\x1a\n\0\0\0\rIHDR\0\0\x02\x80\0\0\x01\xe0\x08\x06\0\0\0", 29));
}


// ------------------------------------------------------------------------------ structure damage
// What an attacker or a careless script does with the HDF5 API (h5py would do the same): change a
// dataset's datatype message or shape, add objects, drop or recompute the checksum. All with the
// HDF5 C/C++ API, so that the rows need no h5py.

// The checksum as an attacker recomputes it after a change (granwave's own digest of the new content).
void recompute_checksum(const fs::path& p) {
  H5::H5File f(p.string(), H5F_ACC_RDWR);
  if (f.attrExists("checksum")) f.removeAttr("checksum");
  h5::write_checksum(f);
}

void drop_checksum(const fs::path& p) {
  H5::H5File f(p.string(), H5F_ACC_RDWR);
  f.removeAttr("checksum");
}

// Rewrites dataset `name` with the file datatype `type`, keeping its bytes (only the datatype
// message changes: the same bytes now mean other numbers). The checksum attribute is kept as it is.
void retype_keeping_bytes(const fs::path& p, const std::string& name, hid_t type) {
  H5::H5File f(p.string(), H5F_ACC_RDWR);
  H5::DataSet set = f.openDataSet(name);
  H5::DataSpace space = set.getSpace();
  std::vector<hsize_t> dims(static_cast<std::size_t>(space.getSimpleExtentNdims()));
  space.getSimpleExtentDims(dims.data());
  const std::size_t element = set.getDataType().getSize();
  const std::size_t bytes = static_cast<std::size_t>(space.getSimpleExtentNpoints()) * element;
  ASSERT_EQ(bytes % H5Tget_size(type), 0u);
  std::vector<unsigned char> raw(bytes);
  set.read(raw.data(), set.getDataType());
  set.close();
  H5Ldelete(f.getId(), name.c_str(), H5P_DEFAULT);
  if (H5Tget_size(type) != element) dims = {bytes / H5Tget_size(type)};
  const hid_t sp = H5Screate_simple(static_cast<int>(dims.size()), dims.data(), nullptr);
  const hid_t d = H5Dcreate2(f.getId(), name.c_str(), type, sp, H5P_DEFAULT, H5P_DEFAULT, H5P_DEFAULT);
  H5Dwrite(d, type, H5S_ALL, H5S_ALL, H5P_DEFAULT, raw.data());
  H5Dclose(d);
  H5Sclose(sp);
}

// IEEE binary64 with the exponent bias 1022 instead of 1023: every value read doubles.
void time_with_exponent_bias_1022(const fs::path& p) {
  const hid_t t = H5Tcopy(H5T_IEEE_F64LE);
  H5Tset_ebias(t, 1022);
  retype_keeping_bytes(p, "time", t);
  H5Tclose(t);
}

void byte_order_flipped(const fs::path& p, const std::string& name) { retype_keeping_bytes(p, name, H5T_IEEE_F64BE); }

// Replaces dataset `name` by `data` of `dims` (native types, as granwave writes them).
template <class T>
void replace(H5::H5File& f, const std::string& name, const std::vector<T>& data, const std::vector<hsize_t>& dims) {
  H5Ldelete(f.getId(), name.c_str(), H5P_DEFAULT);
  const auto slash = name.rfind('/');
  if (slash == std::string::npos) {
    h5::write(f, name, data, dims);
  } else {
    H5::Group g = f.openGroup(name.substr(0, slash));
    h5::write(g, name.substr(slash + 1), data, dims);
  }
}

// The packing's particles, edited by `edit`, written back; the checksum recomputed.
struct PackingArrays {
  std::vector<double> position, radius, lo, hi;
  std::vector<std::int32_t> layer;
  std::vector<std::uint8_t> frozen, periodic;
};

std::function<void(const fs::path&)> edit_packing(std::function<void(PackingArrays&, H5::H5File&)> edit) {
  return [=](const fs::path& p) {
    {
      H5::H5File f(p.string(), H5F_ACC_RDWR);
      PackingArrays a{h5::read_doubles(f, "position", "p").data, h5::read_doubles(f, "radius", "p").data, {}, {},
                      h5::read_ints(f, "layer", "p").data, h5::read_bytes(f, "frozen", "p").data, {}};
      H5::Group box = f.openGroup("box");
      a.lo = h5::read_doubles(box, "lo", "p").data;
      a.hi = h5::read_doubles(box, "hi", "p").data;
      a.periodic = h5::read_bytes(box, "periodic", "p").data;
      edit(a, f);
      const hsize_t n = a.radius.size();
      replace(f, "position", a.position, {n, 3});
      replace(f, "radius", a.radius, {n});
      replace(f, "layer", a.layer, {n});
      replace(f, "frozen", a.frozen, {n});
      replace(f, "box/lo", a.lo, {3});
      replace(f, "box/hi", a.hi, {3});
      replace(f, "box/periodic", a.periodic, {3});
    }
    recompute_checksum(p);
  };
}

void set_attribute(H5::H5File& f, const std::string& name, double value) {
  f.removeAttr(name);
  h5::attribute(f, name, value);
}
void set_attribute(H5::H5File& f, const std::string& name, std::int64_t value) {
  f.removeAttr(name);
  h5::attribute(f, name, value);
}

// A user's annotations, as h5py would add them: an attribute user_note on the root and on a
// dataset, and a group /user with a dataset and an attribute of any type.
void annotate(const fs::path& p) {
  H5::H5File f(p.string(), H5F_ACC_RDWR);
  h5::attribute(f, "user_note", std::string("made on the cluster, run 3"));
  H5::DataSet layer_z = f.openDataSet("layer_z");
  const float weight = 0.5f;
  layer_z.createAttribute("user_weight", H5::PredType::IEEE_F32BE, H5::DataSpace(H5S_SCALAR)).write(H5::PredType::NATIVE_FLOAT, &weight);
  H5::Group user = f.createGroup("user");
  const std::vector<std::int16_t> marks{1, 2, 3};
  const hsize_t n = marks.size();
  user.createDataSet("marks", H5::PredType::STD_I16BE, H5::DataSpace(1, &n)).write(marks.data(), H5::PredType::NATIVE_INT16);
  h5::attribute(user, "by", std::string("a user"));
}

// Flips one byte in the middle of the first chunk of `name` (its data, not its metadata).
void damage_chunk(const fs::path& p, const std::string& name) {
  haddr_t address = 0;
  hsize_t size = 0;
  {
    H5::H5File f(p.string(), H5F_ACC_RDONLY);
    H5::DataSet set = f.openDataSet(name);
    unsigned mask = 0;
    std::vector<hsize_t> offset(static_cast<std::size_t>(set.getSpace().getSimpleExtentNdims()));
    const H5::DataSpace space = set.getSpace();
    ASSERT_GE(H5Dget_chunk_info(set.getId(), space.getId(), 0, offset.data(), &mask, &address, &size), 0);
  }
  std::string bytes = read_file(p);
  ASSERT_LT(address + size / 2, bytes.size());
  bytes[address + size / 2] ^= 0x10;
  write_file(p, bytes);
}

// ------------------------------------------------------------------------------ the table

struct Row {
  std::string name;
  std::function<void(const fs::path& sandbox)> setup;  // writes the inputs into the sandbox
  std::string args;                                    // the command line, run in the sandbox
  std::vector<std::string> expect;                     // on stderr: the key or file, and the fix
  int code = 2;
};

// gtest prints the row by its name (not its bytes).
void PrintTo(const Row& row, std::ostream* os) { *os << row.name; }

std::function<void(const fs::path&)> case_file(const std::string& text, const std::string& name = "case.toml") {
  return [=](const fs::path& s) { write_file(s / name, text); };
}

template <class... F>
std::function<void(const fs::path&)> all(F... steps) {
  return [=](const fs::path& s) { (steps(s), ...); };
}

std::function<void(const fs::path&)> good_case() { return case_file(kGoodCase); }

std::function<void(const fs::path&)> with(const std::string& fixture_name, const std::string& to,
                                          std::function<void(const fs::path&)> damage = nullptr) {
  return [=](const fs::path& s) {
    copy_fixture(fixture_name, s / to);
    if (damage) damage(s / to);
  };
}

std::string min_duration_text() {
  const Config c = parse_config(kShortCase, "short.toml");
  return fmt::format("wave.duration >= {:.4g} s", minimum_analysed_duration(c));
}

std::vector<Row> rows() {
  const std::string run = "run case.toml --out out --quiet ";
  const std::string with_packing = "run case.toml --out out --quiet --packing ";
  std::vector<Row> t;
  // ---- the case file
  t.push_back({"MissingCaseFile", nullptr, "run nothere.toml --out out", {"nothere.toml", "no such case file", "examples in configs/"}});
  t.push_back({"CaseFileIsAFolder", [](const fs::path& s) { fs::create_directories(s / "cases"); }, "run cases --out out",
               {"cases", "is a folder", "give the path of a TOML case file"}});
  t.push_back({"TomlSyntaxError", case_file("[packing]\nlayers = = 3\n"), run,
               {"case.toml:2:", "TOML syntax error", "fix line 2", "key = value"}});
  t.push_back({"TomlUnterminatedString", case_file("name = \"mono\n[packing]\n"), run, {"case.toml:1:", "TOML syntax error", "fix line 1", "double quotes"}});
  t.push_back({"UnknownKey", case_file("[packing]\nradious = 1e-3\n"), run, {"case.toml:2", "radious", "did you mean packing.radius?"}});
  t.push_back({"UnknownTopLevelKey", case_file("nmae = \"x\"\n"), run, {"case.toml:1", "nmae", "did you mean name?"}});
  t.push_back({"UnknownSection", case_file("[wave_]\nvelocity = 1e-3\n"), run, {"[wave_]", "did you mean [wave]?"}});
  // suggestions: the keys of the section first, the names users reach for, then the right key in the wrong section
  t.push_back({"UnknownKeySuggestsAKeyOfItsOwnSection", case_file("[wave]\ntime_stpe = 1e-7\n"), run,
               {"case.toml:2", "wave.time_stpe", "did you mean wave.time_step?"}});
  t.push_back({"ContactLawUnderAnotherNameSuggestsTheLawKey", case_file("[contact]\nlaw = \"hertz\"\n"), run,
               {"case.toml:2", "contact.law", "did you mean contact.model?"}});
  t.push_back({"KeyOfAnotherSectionNamesItsSection", case_file("[packing]\nstiffness = 1e5\n"), run,
               {"case.toml:2", "packing.stiffness", "did you mean contact.stiffness? (a key of [contact], not of [packing])"}});
  t.push_back({"KeyNearNothingListsTheSectionsKeys", case_file("[relaxation]\nzzzz = 1\n"), run,
               {"case.toml:2", "relaxation.zzzz", "the keys of [relaxation] are force_tolerance, kinetic_tolerance, max_steps, time_step"}});
  t.push_back({"SectionInsideASectionSaysSo", case_file("[wave]\ncontact.model = \"hertz\"\n"), run,
               {"case.toml:2", "wave.contact is not a key: [contact] is a section of its own"}});
  t.push_back({"SectionGivenAsAValue", case_file("packing = 3\n"), run, {"case.toml:1", "packing is a section", "under a [packing] line"}});
  t.push_back({"WrongTypeInteger", case_file("[packing]\nlayers = \"many\"\n"), run,
               {"case.toml:2", "packing.layers must be an integer", "e.g. layers = 200"}});
  t.push_back({"WrongTypeNumber", case_file("[contact]\nstiffness = \"stiff\"\n"), run,
               {"contact.stiffness must be a number in N/m", "e.g. stiffness = 100000.0"}});
  t.push_back({"WrongTypeString", case_file("[packing]\nboundary_z = 3\n"), run,
               {"packing.boundary_z must be a string", "e.g. boundary_z = \"frozen_layers\""}});
  t.push_back({"NotOneOfTheChoices", case_file("[packing]\nboundary_z = \"wall\"\n"), run,
               {"packing.boundary_z = \"wall\"", "use one of \"frozen_layers\" | \"periodic\" | \"free\""}});
  t.push_back({"NotFinite", case_file("[packing]\nradius = nan\n"), run, {"packing.radius must be a finite number", "e.g. radius = 0.001"}});
  t.push_back({"ZeroRadius", case_file("[packing]\nradius = 0.0\n"), run, {"case.toml:2", "packing.radius = 0 is out of range", "allowed: > 0 [m]", "e.g. radius = 0.001"}});
  t.push_back({"NegativeRadius", case_file("[packing]\nradius = -1e-3\n"), run, {"packing.radius = -0.001 is out of range", "allowed: > 0 [m]"}});
  t.push_back({"ZeroDensity", case_file("[packing]\ndensity = 0\n"), run, {"packing.density = 0 is out of range", "allowed: > 0 [kg/m^3]", "e.g. density = 2000.0"}});
  t.push_back({"NegativeDensity", case_file("[packing]\ndensity = -2500.0\n"), run, {"packing.density = -2500 is out of range", "allowed: > 0"}});
  t.push_back({"ZeroStiffness", case_file("[contact]\nstiffness = 0.0\n"), run, {"contact.stiffness = 0 is out of range", "allowed: > 0 [N/m]", "e.g. stiffness = 100000.0"}});
  t.push_back({"NegativeStiffness", case_file("[contact]\nstiffness = -1e5\n"), run, {"contact.stiffness = -100000 is out of range", "allowed: > 0 [N/m]"}});
  t.push_back({"ZeroLayers", case_file("[packing]\nlayers = 0\n"), run, {"packing.layers = 0 is out of range", "allowed: >= 2", "e.g. layers = 200"}});
  t.push_back({"NegativeLayers", case_file("[packing]\nlayers = -5\n"), run, {"packing.layers = -5 is out of range", "allowed: >= 2"}});
  t.push_back({"TooFewSpheresPerLayer", case_file("[packing]\nnx = 2\n"), run, {"packing.nx = 2 is out of range", "allowed: >= 3", "e.g. nx = 4"}});
  t.push_back({"ZeroOverlap", case_file("[packing]\noverlap_ratio = 0.0\n"), run, {"packing.overlap_ratio = 0 is out of range", "allowed: > 0 and <= 0.5"}});
  t.push_back({"OverlapAsLargeAsTheRadius", case_file("[packing]\noverlap_ratio = 1.0\n"), run,
               {"packing.overlap_ratio = 1 is out of range", "delta >= radius", "e.g. overlap_ratio = 0.001"}});
  t.push_back({"OverlapLargerThanTheRadius", case_file("[packing]\noverlap_ratio = 2.5\n"), run,
               {"packing.overlap_ratio = 2.5 is out of range", "allowed: > 0 and <= 0.5"}});
  t.push_back({"PolydispersityMakesRadiiZero", case_file("[packing]\npolydispersity = 1000.0\n"), run,
               {"case.toml", "packing.polydispersity = 1000", "radii are zero or negative", "use polydispersity < 1000"}});
  t.push_back({"PolydispersityMakesRadiiNegative", case_file("[packing]\nradius = 2e-3\noverlap_ratio = 0.01\npolydispersity = 300.0\n"), run,
               {"packing.polydispersity = 300", "radii are zero or negative", "use polydispersity < 100"}});
  t.push_back({"NegativePolydispersity", case_file("[packing]\npolydispersity = -1.0\n"), run, {"packing.polydispersity = -1 is out of range", "allowed: >= 0"}});
  t.push_back({"SampleIntervalBelowTheTimeStep", case_file("[wave]\nsample_interval = 1e-8\n"), run,
               {"case.toml", "wave.sample_interval = 1e-08 s is shorter than wave.time_step = 1e-07 s", "use a multiple of the time step, e.g. 1e-06 s"}});
  t.push_back({"TimeStepAboveTheStabilityLimit", case_file("[wave]\ntime_step = 1e-5\nsample_interval = 1e-4\n"), run,
               {"wave.time_step = 1e-05 s is above the stability limit", "k = 1e+05 N/m", "m = 8.378e-06 kg", "a safe value is 4.07e-07 s (1/50 of the contact duration)"}});
  t.push_back({"TimeStepUnstableForStiffContacts", case_file("[contact]\nstiffness = 1e9\n"), run,
               {"wave.time_step = 1e-07 s is above the stability limit", "k = 1e+09 N/m", "a safe value is 4.07e-09 s"}});
  t.push_back({"TimeStepUnstableForLightSpheres", case_file("[packing]\ndensity = 1e-3\n"), run,
               {"wave.time_step = 1e-07 s is above the stability limit", "m = 4.189e-12 kg", "a safe value is 2.88e-10 s"}});
  t.push_back({"RelaxationTimeStepAboveTheStabilityLimit", case_file("[relaxation]\ntime_step = 1e-5\n"), run,
               {"relaxation.time_step = 1e-05 s is above the stability limit", "FIRE grows it to 10x", "a safe value is"}});
  t.push_back({"ExcitedLayerOutsideThePacking", case_file("[packing]\nlayers = 30\n[wave]\nexcited_layer = 30\n"), run,
               {"wave.excited_layer = 30", "below packing.layers = 30", "use a layer 0 .. 29"}});
  t.push_back({"PeriodicWithAnOddLayerCount", case_file("[packing]\nlayers = 31\nboundary_z = \"periodic\"\n"), run,
               {"packing.layers = 31", "even number of layers", "use layers = 32"}});
  t.push_back({"RelaxRefusesABadCaseToo", case_file("[packing]\nradius = 0.0\n"), "relax case.toml --out out", {"packing.radius = 0", "e.g. radius = 0.001"}});
  t.push_back({"ConfigRefusesABadCaseToo", case_file("[contact]\nstifness = 1e5\n"), "config case.toml", {"stifness", "did you mean contact.stiffness?"}});
  // ---- a run too short to reach the analysed layers (granwave run only warns, see below)
  t.push_back({"AnalyseARecordThatEndsBeforeTheAnalysedLayers", with("short/results.h5", "short/results.h5"), "analyse short",
               {"short/results.h5: cannot be analysed: wave.duration = 5e-05 s is too short", "layer 19", min_duration_text(),
                "or wave.duration = 0 (automatic", "run the case again"}});
  // ---- the output folder
  t.push_back({"OutputFolderHoldsResults", all(good_case(), with("good/results.h5", "out/results.h5"), with("good/packing.h5", "out/packing.h5")),
               "run case.toml --out out --quiet", {"--out out", "already holds results.h5", "Use another --out, or --force to replace them"}});
  t.push_back({"OutputFolderHoldsAPacking", all(good_case(), with("good/packing.h5", "out/packing.h5")), "relax case.toml --out out --quiet",
               {"--out out", "already holds packing.h5", "--force"}});
  t.push_back({"OutputFolderHoldsResultsRunFromAPacking",
               all(good_case(), with("good/packing.h5", "p/packing.h5"), with("good/results.h5", "out/results.h5")),
               with_packing + "p/packing.h5", {"--out out", "already holds results.h5", "--force"}});
  t.push_back({"AnalysisAlreadyThere", all(with("good/results.h5", "run/results.h5"), with("good/analysis.h5", "run/analysis.h5")), "analyse run",
               {"run/analysis.h5", "already exists", "--force to replace it"}});
  t.push_back({"OutputFolderIsAFile", all(good_case(), case_file("not a folder\n", "taken")), "run case.toml --out taken --quiet",
               {"--out taken", "not a folder", "give a folder"}});
  t.push_back({"OutputFolderUnderAFile", all(good_case(), case_file("a file\n", "blocker")), "run case.toml --out blocker/sub --quiet",
               {"--out blocker/sub", "blocker is a file, not a folder", "choose another location with --out"}});
  t.push_back({"OutputFolderCannotBeCreated", good_case(), "run case.toml --out /proc/granwave-bad-input/out --quiet",
               {"--out /proc/granwave-bad-input/out", "cannot create the folder in /proc", "not writable", "choose a writable location with --out"}});
  t.push_back({"OutputFolderNotWritable", good_case(), "relax case.toml --out /proc/self --quiet",
               {"--out /proc/self", "the folder is not writable", "choose another with --out"}});
  // ---- the input packing (granwave run CASE --packing FILE)
  t.push_back({"PackingMissing", good_case(), with_packing + "absent.h5", {"absent.h5", "no such file", "the packing.h5 of `granwave relax`"}});
  t.push_back({"PackingTruncated", all(good_case(), with("good/packing.h5", "cut.h5", truncate_half)), with_packing + "cut.h5",
               {"cut.h5", "truncated", "make it again with `granwave relax CASE --out DIR`"}});
  t.push_back({"PackingTruncatedToNothing", all(good_case(), [](const fs::path& s) { write_file(s / "empty.h5", ""); }), with_packing + "empty.h5",
               {"empty.h5", "not an HDF5 file (it is empty)", "granwave relax"}});
  t.push_back({"PackingCorrupted", all(good_case(), with("good/packing.h5", "corrupt.h5", [](const fs::path& p) { scribble(p); })),
               with_packing + "corrupt.h5", {"corrupt.h5", "does not match the checksum", "corrupted", "make it again with `granwave relax"}});
  t.push_back({"PackingHeaderCorrupted", all(good_case(), with("good/packing.h5", "header.h5", [](const fs::path& p) { scribble(p, 0, 64); })),
               with_packing + "header.h5", {"header.h5", "not an HDF5 file", "granwave relax"}});
  t.push_back({"PackingOfAnotherProgram", all(good_case(), [](const fs::path& s) { foreign_hdf5(s / "other" / "data.h5"); }), with_packing + "other/data.h5",
               {"other/data.h5", "written by another program", "give the packing.h5 of `granwave relax`"}});
  t.push_back({"PackingIsAPng", all(good_case(), [](const fs::path& s) { png(s / "figure.png"); }), with_packing + "figure.png",
               {"figure.png", "not an HDF5 file (it is a PNG image)", "give the packing.h5 of `granwave relax`"}});
  t.push_back({"PackingIsATextFile", good_case(), with_packing + "case.toml", {"case.toml: not an HDF5 file (it is a text file)", "granwave relax"}});
  t.push_back({"PackingOfAnIncompatibleVersion", all(good_case(), with("good/packing.h5", "old.h5", [](const fs::path& p) { set_format_version(p, 3); })),
               with_packing + "old.h5", {"old.h5", "format version 3", "incompatible granwave version", "granwave relax"}});
  t.push_back({"PackingIsAResultsFile", all(good_case(), with("good/results.h5", "results.h5")), with_packing + "results.h5",
               {"results.h5", "holds a 'granwave-results', not a 'granwave-packing'", "give the right file (the packing.h5 of `granwave relax`)"}});
  t.push_back({"PackingOfAnotherStiffness", all(case_file(std::string(kGoodCase) + "[contact]\nstiffness = 2e5\n"), with("good/packing.h5", "p.h5")),
               with_packing + "p.h5", {"--packing p.h5", "contact.stiffness = 100000 N/m", "Relax again with this case"}});
  t.push_back({"PackingOfAnotherLattice", all(case_file("[packing]\nlayers = 40\n"), with("good/packing.h5", "p.h5")), with_packing + "p.h5",
               {"--packing p.h5", "different [packing] section", "relax this case first"}});
  // ---- the checkpoint of an interrupted run (granwave run CASE --out DIR --resume reads the one
  // kept in DIR/.granwave-partial/run/, beside the packing the run relaxed)
  const std::string resume = "run case.toml --out out --quiet --resume";
  const std::string ckpt = "out/.granwave-partial/run/checkpoint.h5";
  const auto interrupted = [](std::function<void(const fs::path&)> checkpoint) {
    return all(good_case(), with("good/packing.h5", "out/.granwave-partial/run/packing.h5"), checkpoint);
  };
  t.push_back({"CheckpointIsAPng", interrupted([=](const fs::path& s) { png(s / ckpt); }), resume,
               {ckpt, "not an HDF5 file (it is a PNG image)", "start the run again without --resume"}});
  t.push_back({"CheckpointOfAnotherProgram", interrupted([=](const fs::path& s) { foreign_hdf5(s / ckpt); }), resume,
               {ckpt, "written by another program", "a checkpoint of `granwave run`"}});
  t.push_back({"CheckpointIsAPacking", interrupted(with("good/packing.h5", ckpt)), resume,
               {ckpt, "holds a 'granwave-packing', not a 'granwave-checkpoint'"}});
  t.push_back({"CheckpointTruncated", interrupted(with("good/packing.h5", ckpt, truncate_half)), resume,
               {ckpt, "truncated", "start the run again without --resume"}});
  t.push_back({"CheckpointOfAnIncompatibleVersion",
               interrupted(with("good/packing.h5", ckpt, [](const fs::path& p) {
                 set_format(p, "granwave-checkpoint");
                 set_format_version(p, 3);
               })),
               resume, {ckpt, "format version 3", "incompatible granwave version", "start the run again without --resume"}});
  // ---- the results file (granwave analyse DIR)
  t.push_back({"AnalyseMissingFolder", nullptr, "analyse nowhere", {"nowhere", "no such folder", "granwave run CASE --out DIR"}});
  t.push_back({"AnalyseFolderWithoutResults", [](const fs::path& s) { fs::create_directories(s / "empty"); }, "analyse empty",
               {"empty", "no results.h5 there", "run `granwave run CASE --out empty` first"}});
  t.push_back({"AnalyseGivenTheFileNotTheFolder", with("good/results.h5", "run/results.h5"), "analyse run/results.h5",
               {"run/results.h5", "is a file", "`granwave analyse run`"}});
  t.push_back({"AnalyseTruncatedResults", with("good/results.h5", "run/results.h5", truncate_half), "analyse run",
               {"run/results.h5", "truncated", "run the case again with `granwave run CASE --out DIR`"}});
  t.push_back({"AnalyseCorruptedResults", with("good/results.h5", "run/results.h5", [](const fs::path& p) { scribble(p); }), "analyse run",
               {"run/results.h5", "does not match the checksum", "corrupted", "run the case again with `granwave run"}});
  t.push_back({"AnalyseResultsOfAnotherProgram", [](const fs::path& s) { foreign_hdf5(s / "run" / "results.h5"); }, "analyse run",
               {"run/results.h5", "written by another program", "give the results.h5 of `granwave run`"}});
  t.push_back({"AnalyseResultsOfAnIncompatibleVersion", with("good/results.h5", "run/results.h5", [](const fs::path& p) { set_format_version(p, 3); }),
               "analyse run", {"run/results.h5", "format version 3", "incompatible granwave version", "granwave run CASE"}});
  t.push_back({"AnalyseAPackingNamedResults", with("good/packing.h5", "run/results.h5"), "analyse run",
               {"run/results.h5", "holds a 'granwave-packing', not a 'granwave-results'", "the results.h5 of `granwave run`"}});
  t.push_back({"AnalyseAPngNamedResults", [](const fs::path& s) { png(s / "run" / "results.h5"); }, "analyse run",
               {"run/results.h5", "not an HDF5 file (it is a PNG image)", "the results.h5 of `granwave run`"}});
  // ---- any granwave file (granwave info FILE)
  t.push_back({"InfoMissingFile", nullptr, "info absent.h5", {"absent.h5", "no such file", "check the path"}});
  t.push_back({"InfoTruncatedResults", with("good/results.h5", "results.h5", truncate_half), "info results.h5",
               {"results.h5", "truncated", "give a file written by granwave"}});
  t.push_back({"InfoCorruptedAnalysis", with("good/analysis.h5", "analysis.h5", [](const fs::path& p) { scribble(p); }), "info analysis.h5",
               // (the middle of the file is metadata since datasets are chunked: HDF5 sees the damage first)
               {"analysis.h5", "corrupted", "analyse again with `granwave analyse DIR --force`"}});
  t.push_back({"InfoCorruptedPacking", with("good/packing.h5", "packing.h5", [](const fs::path& p) { scribble(p); }), "info packing.h5",
               {"packing.h5", "does not match the checksum", "granwave relax"}});
  t.push_back({"InfoOfAPng", [](const fs::path& s) { png(s / "figure.png"); }, "info figure.png",
               {"figure.png", "not an HDF5 file (it is a PNG image)", "give a file written by granwave"}});
  t.push_back({"InfoOfAnotherProgramsHdf5", [](const fs::path& s) { foreign_hdf5(s / "data.h5"); }, "info data.h5",
               {"data.h5", "written by another program", "give a file written by granwave"}});
  t.push_back({"InfoOfAnIncompatibleVersion", with("good/analysis.h5", "analysis.h5", [](const fs::path& p) { set_format_version(p, 7); }),
               "info analysis.h5", {"analysis.h5", "format version 7", "incompatible granwave version", "granwave analyse DIR --force"}});
  t.push_back({"InfoOfAnUnknownGranwaveFormat", with("good/results.h5", "future.h5", [](const fs::path& p) { set_format(p, "granwave-future"); }),
               "info future.h5", {"future.h5", "'granwave-future'", "not one this granwave", "give a file written by granwave"}});
  // ---- HDF5 structure and content (the issue "no data lost, no wrong answer accepted")
  // A datatype message changed, the bytes kept (and the checksum attribute kept as it was): the
  // same bytes would mean other numbers (time doubled gave half the speed, 108 instead of 216 m/s).
  t.push_back({"AnalyseResultsWhoseTimeHasAnotherExponentBias", with("good/results.h5", "run/results.h5", time_with_exponent_bias_1022),
               "analyse run", {"run/results.h5", "dataset 'time' is stored as a little-endian 8-byte float", "bias 1022",
                               "not granwave's native double", "changed after granwave wrote it", "run the case again with `granwave run CASE --out DIR`"}});
  t.push_back({"AnalyseResultsWhoseSigmaZzByteOrderIsFlipped",
               with("good/results.h5", "run/results.h5", [](const fs::path& p) { byte_order_flipped(p, "sigma_zz"); }), "analyse run",
               {"run/results.h5", "dataset 'sigma_zz' is stored as a big-endian 8-byte float", "not granwave's native double", "granwave run CASE"}});
  t.push_back({"PackingWhoseRadiusIsOfAnotherType",
               all(good_case(), with("good/packing.h5", "p.h5", [](const fs::path& p) {
                 retype_keeping_bytes(p, "radius", H5T_STD_I64LE);
                 recompute_checksum(p);
               })),
               with_packing + "p.h5", {"p.h5", "dataset 'radius' is stored as a little-endian 8-byte signed integer", "not granwave's native double",
                                       "make it again with `granwave relax CASE --out DIR`"}});
  t.push_back({"InfoOfResultsWithAnotherShape",
               with("good/results.h5", "results.h5", [](const fs::path& p) {
                 {
                   H5::H5File f(p.string(), H5F_ACC_RDWR);
                   const auto z = h5::read_doubles(f, "layer_z", "p");
                   replace(f, "layer_z", z.data, {z.dims[0], 1});
                 }
                 recompute_checksum(p);
               }),
               "info results.h5", {"results.h5", "dataset 'layer_z' has 2 dimensions, not the 1 dimension granwave writes", "granwave run CASE"}});
  t.push_back({"InfoOfResultsWithAnExtraAttribute",
               with("good/results.h5", "results.h5", [](const fs::path& p) {
                 {
                   H5::H5File f(p.string(), H5F_ACC_RDWR);
                   h5::attribute(f, "sigma_zz0_fixed", 1.0);
                 }
                 recompute_checksum(p);
               }),
               "info results.h5", {"results.h5", "attribute 'sigma_zz0_fixed'", "not part of a granwave results file",
                                   "annotations go in the group /user or in attributes named user_*", "user_sigma_zz0_fixed"}});
  t.push_back({"PackingWithAnExtraDataset",
               all(good_case(), with("good/packing.h5", "p.h5", [](const fs::path& p) {
                 {
                   H5::H5File f(p.string(), H5F_ACC_RDWR);
                   H5::Group box = f.openGroup("box");
                   h5::write(box, "shift", std::vector<double>{0, 0, 1e-3}, {3});
                 }
                 recompute_checksum(p);
               })),
               with_packing + "p.h5", {"p.h5", "a dataset 'box/shift'", "not part of a granwave packing file", "/user", "user_*"}});
  t.push_back({"InfoOfAnnotatedResults", with("good/results.h5", "results.h5", annotate), "info results.h5", {}, 0});
  t.push_back({"InfoOfAnnotatedPacking", with("good/packing.h5", "packing.h5", [](const fs::path& p) {
                 H5::H5File f(p.string(), H5F_ACC_RDWR);
                 h5::attribute(f, "user_note", std::string("relaxed twice"));
                 f.createGroup("user");
               }),
               "info packing.h5", {}, 0});
  t.push_back({"InfoOfAFileWrittenWithTheOldChecksum", with("good/results.h5", "results.h5", [](const fs::path& p) {
                 H5::H5File f(p.string(), H5F_ACC_RDWR);
                 f.removeAttr("checksum");
                 h5::attribute(f, "checksum", h5::legacy_content_checksum(f));
               }),
               "info results.h5", {}, 0});
  t.push_back({"InfoOfAnOldChecksumFileWithAFlippedByteOrder", with("good/results.h5", "results.h5", [](const fs::path& p) {
                 {
                   H5::H5File f(p.string(), H5F_ACC_RDWR);
                   f.removeAttr("checksum");
                   h5::attribute(f, "checksum", h5::legacy_content_checksum(f));
                 }
                 byte_order_flipped(p, "sigma_zz");  // the old digest of raw bytes would not see it
               }),
               "info results.h5", {"results.h5", "dataset 'sigma_zz' is stored as a big-endian 8-byte float", "granwave run CASE"}});
  t.push_back({"InfoOfResultsWithADamagedChunk", with("good/results.h5", "results.h5", [](const fs::path& p) { damage_chunk(p, "sigma_zz"); }),
               "info results.h5", {"results.h5", "dataset 'sigma_zz' is corrupted", "fletcher32", "run the case again"}});
  t.push_back({"InfoOfResultsWithoutChecksum", with("good/results.h5", "results.h5", drop_checksum), "info results.h5",
               {"results.h5: has no checksum", "cannot tell whether it was changed", "--accept-unchecked"}});
  t.push_back({"InfoOfResultsWithoutChecksumAccepted", with("good/results.h5", "results.h5", drop_checksum), "info results.h5 --accept-unchecked", {}, 0});
  t.push_back({"PackingWithoutChecksum", all(good_case(), with("good/packing.h5", "p.h5", drop_checksum)), with_packing + "p.h5",
               {"p.h5: has no checksum", "make it again with `granwave relax CASE --out DIR`", "--accept-unchecked"}});
  t.push_back({"AnalyseResultsWithoutChecksum", with("good/results.h5", "run/results.h5", drop_checksum), "analyse run",
               {"run/results.h5: has no checksum", "--accept-unchecked"}});
  // The packing's content against its case (the checksum recomputed, so only this check sees it).
  const auto packing_row = [&](const std::string& name, std::function<void(PackingArrays&, H5::H5File&)> edit,
                               std::vector<std::string> expect) {
    expect.insert(expect.begin(), "p.h5");
    expect.push_back("make it again with `granwave relax CASE --out DIR`");
    t.push_back({name, all(good_case(), with("good/packing.h5", "p.h5", edit_packing(edit))), with_packing + "p.h5", expect});
  };
  packing_row("PackingWithAParticleOnTopOfAnother", [](PackingArrays& a, H5::H5File&) {
    for (int k = 0; k < 3; ++k) a.position[3 * 40 + k] = a.position[3 * 41 + k];
  }, {"particle 40 (layer", "and particle 41", "overlap by", "(10 delta + 2 da)"});
  packing_row("PackingWithAParticle1umFromAnother", [](PackingArrays& a, H5::H5File&) {
    for (int k = 0; k < 3; ++k) a.position[3 * 40 + k] = a.position[3 * 41 + k];
    a.position[3 * 40] += 1e-6;
  }, {"particle 40", "particle 41", "centres 1e-06 m apart"});
  packing_row("PackingWithAParticleOutsideTheBox", [](PackingArrays& a, H5::H5File&) { a.position[3 * 40 + 2] = a.hi[2] + 0.01; },
              {"particle 40", "lies outside the box along z"});
  packing_row("PackingWithTheDensityDoubled", [](PackingArrays&, H5::H5File& f) {
    set_attribute(f, "density", 2 * h5::read_double_attribute(f, "density", "p"));
  }, {"attribute density = 4000 kg/m^3", "packing.density = 2000"});
  packing_row("PackingWithEveryFrozenFlagCleared", [](PackingArrays& a, H5::H5File&) { std::fill(a.frozen.begin(), a.frozen.end(), 0); },
              {"particle 0 (layer -1", "is not frozen", "the boundary layers -1 and packing.layers are frozen"});
  packing_row("PackingWithLayersChanged", [](PackingArrays&, H5::H5File& f) { set_attribute(f, "layers", std::int64_t{31}); },
              {"attribute layers = 31", "packing.layers = 30"});
  packing_row("PackingPeriodicAlongZ", [](PackingArrays& a, H5::H5File&) { a.periodic[2] = 1; },
              {"box/periodic = (1, 1, 1)", "periodic along x and y only"});
  packing_row("PackingWith16ParticlesRemoved", [](PackingArrays& a, H5::H5File&) {
    a.position.resize(a.position.size() - 48);
    for (auto* v : {&a.radius}) v->resize(v->size() - 16);
    a.layer.resize(a.layer.size() - 16);
    a.frozen.resize(a.frozen.size() - 16);
  }, {"layer 30 holds 0 particles", "nx * ny = 4 x 4 = 16 in every layer"});
  // ---- the command line
  t.push_back({"MissingCaseArgument", nullptr, "run", {"case is required", "Run with --help"}});
  t.push_back({"UnknownOption", good_case(), "run case.toml --outt out", {"--outt", "Run with --help"}});
  t.push_back({"NegativeThreadCount", good_case(), "run case.toml --out out --threads -1", {"--threads", "not a thread count", "e.g. --threads 4"}});
  // ---- accepted configs that crashed or meant something else (each refused in parse_config,
  // before the output folder is touched)
  // the run's counts and sizes
  t.push_back({"DurationOf1e12SecondsIsImplausible", case_file("[wave]\nduration = 1e12\n"), run,
               {"case.toml:2", "wave.duration = 1e+12 s is outside the plausible range 0 or 1e-12 .. 1000 s", "e.g. duration = 0.0"}});
  t.push_back({"StiffnessOf1eMinus300IsImplausible", case_file("[contact]\nstiffness = 1e-300\n"), run,
               {"contact.stiffness = 1e-300 N/m is outside the plausible range 0.001 .. 1e+15 N/m", "e.g. stiffness = 100000.0"}});
  t.push_back({"RadiusOf1eMinus300IsImplausible", case_file("[packing]\nradius = 1e-300\n"), run,
               {"packing.radius = 1e-300 m is outside the plausible range 1e-09 .. 10 m", "e.g. radius = 0.001"}});
  t.push_back({"MoreThan1e12StepsFromTheDurationAndTheStep", case_file("[wave]\nduration = 1000\ntime_step = 1e-15\n"), run,
               {"wave.duration = 1000 s with wave.time_step = 1e-15 s makes 1e+18 steps, more than the 1e+12 a run may take",
                "use a shorter wave.duration or a larger wave.time_step"}});
  t.push_back({"MoreThan1e12StepsFromTheAutomaticDuration",
               case_file("[packing]\nlayers = 30\nradius = 10\ndensity = 1e5\n[contact]\nstiffness = 1e-3\n"), run,
               {"wave.duration = 0 (automatic: ", "with wave.time_step = 1e-07 s makes", "more than the 1e+12 a run may take",
                "use a shorter wave.duration or a larger wave.time_step"}});
  t.push_back({"DurationShorterThanOneStep", case_file("[wave]\nduration = 1e-9\n"), run,
               {"wave.duration = 1e-09 s is shorter than half a wave.time_step = 1e-07 s", "use wave.duration >= 1e-07 s"}});
  t.push_back({"RecordingLargerThanTheMachinesMemory", case_file("[wave]\nduration = 1000\nsample_interval = 1e-7\n"), run,
               {"the wave run would need about", "TB of memory", "a recording of 10000000001 samples x 200 layers",
                "but this machine has", "use a longer wave.sample_interval (e.g."}});
  t.push_back({"ParticlesLargerThanTheMachinesMemory", case_file("[packing]\nnx = 2000\nny = 2000\nlayers = 1000\n"), run,
               {"the wave run would need about", "4008000000 spheres", "but this machine has",
                "use fewer spheres (packing.nx, packing.ny, packing.layers)"}});
  t.push_back({"MoreSpheresThan32BitIndices", case_file("[packing]\nnx = 100000\nny = 100000\nlayers = 1000\n"), run,
               {"10020000000000 spheres", "32-bit particle indices", "use fewer spheres"}});
  // sampling
  t.push_back({"SampleIntervalBetweenTwoMultiplesOfTheStep", case_file("[wave]\nsample_interval = 1.5e-7\n"), run,
               {"wave.sample_interval = 1.5e-07 s is not a whole multiple of wave.time_step = 1e-07 s", "use 1e-07 s or 2e-07 s"}});
  t.push_back({"SampleIntervalJustOffAMultipleOfTheStep", case_file("[wave]\nsample_interval = 1.05e-6\n"), run,
               {"wave.sample_interval = 1.05e-06 s is not a whole multiple", "use 1e-06 s or 1.1e-06 s"}});
  t.push_back({"SampleIntervalLongerThanTheDuration", case_file("[wave]\nduration = 1e-4\nsample_interval = 1e-3\n"), run,
               {"wave.sample_interval = 0.001 s is longer than the run (wave.duration = 0.0001 s)", "nothing but t = 0",
                "use wave.sample_interval <= 0.0001 s, e.g. 1e-06 s"}});
  t.push_back({"SampleIntervalLongerThanTheAutomaticDuration", case_file("[packing]\nlayers = 30\n[wave]\nsample_interval = 1e-3\n"), run,
               {"wave.sample_interval = 0.001 s is longer than the run (wave.duration = 0 (automatic: ", "use wave.sample_interval <="}});
  // integers that used to be narrowed to int
  t.push_back({"ExcitedLayerThatWrapsToLayer1", case_file("[packing]\nlayers = 30\n[wave]\nexcited_layer = 4294967297\n"), run,
               {"wave.excited_layer = 4294967297 is out of range", "allowed: >= 0 and <= 999999", "e.g. excited_layer = 0"}});
  t.push_back({"ExcitedLayerThatWrapsToANegativeLayer", case_file("[packing]\nlayers = 30\n[wave]\nexcited_layer = 2147483648\n"), run,
               {"wave.excited_layer = 2147483648 is out of range", "allowed: >= 0 and <= 999999"}});
  t.push_back({"ExcitedLayerThatWrapsTo30", case_file("[packing]\nlayers = 30\n[wave]\nexcited_layer = 4294967326\n"), run,
               {"wave.excited_layer = 4294967326 is out of range", "allowed: >= 0 and <= 999999"}});
  t.push_back({"LayersBeyondTomlIntegers", case_file("[packing]\nlayers = 99999999999999999999\n"), run,
               {"case.toml:2:", "TOML syntax error", "packing.layers = 99999999999999999999 is beyond the 64-bit integers of TOML",
                "allowed: >= 2 and <= 1000000", "fix line 2, e.g. layers = 200"}});
  t.push_back({"StiffnessBeyondTheLargestDouble", case_file("[contact]\nstiffness = 1e400\n"), run,
               {"case.toml:2:", "contact.stiffness = 1e400 is beyond the largest double", "plausible 0.001 .. 1e+15 N/m", "fix line 2, e.g. stiffness = 100000.0"}});
  // damping and the stability limit
  t.push_back({"DampingAboveTheCriticalDamping", case_file("[contact]\ndamping = 25\n"), run,
               {"contact.damping = 25 kg/s is above the critical damping of a contact, 2 sqrt(k m_red) = 1.294 kg/s",
                "use contact.damping <= 1.294 kg/s"}});
  t.push_back({"DampingJustAboveTheCriticalDamping", case_file("[contact]\ndamping = 1.3\n"), run,
               {"contact.damping = 1.3 kg/s is above the critical damping", "use contact.damping <= 1.294 kg/s"}});
  t.push_back({"TimeStepAboveTheDampedStabilityLimit", case_file("[contact]\ndamping = 1.0\n[wave]\ntime_step = 8e-7\nsample_interval = 8e-6\n"), run,
               {"wave.time_step = 8e-07 s is above the stability limit of velocity Verlet (6.753e-07 s", "gamma_n = 1 kg/s",
                "a safe value is 3.38e-07 s (half the stability limit)"}});
  t.push_back({"NoStableStepInThePlausibleRange", case_file("[packing]\nradius = 1e-9\ndensity = 1e-3\n[contact]\nstiffness = 1e15\n"), run,
               {"wave.time_step = 1e-07 s is above the stability limit", "a safe value is 2.88e-24 s",
                "below the plausible steps (>= 1e-15 s): use softer contacts (contact.stiffness) or heavier spheres"}});
  // every key of the schema at the edges of its C++ type (integers) or of doubles (reals)
  for (const KeyInfo& key : schema_keys()) {
    const auto dot = key.name.find('.');
    if (key.kind == KeyKind::Text || dot == std::string::npos) continue;
    const std::string section = key.name.substr(0, dot), name = key.name.substr(dot + 1);
    std::string camel;  // packing.nx -> PackingNx
    for (std::size_t i = 0; i < key.name.size(); ++i) {
      const char ch = key.name[i];
      if (ch == '.' || ch == '_') continue;
      const bool upper = i == 0 || key.name[i - 1] == '.' || key.name[i - 1] == '_';
      camel += upper ? static_cast<char>(std::toupper(static_cast<unsigned char>(ch))) : ch;
    }
    const auto value = [&](const std::string& v) { return case_file(fmt::format("[{}]\n{} = {}\n", section, name, v)); };
    const std::string example = fmt::format("e.g. {} = ", name);
    if (key.kind == KeyKind::Integer) {
      t.push_back({camel + "At2To31IsOutOfRange", value("2147483648"), run, {"case.toml:2", key.name + " = 2147483648 is out of range", "allowed: >=", example}});
      t.push_back({camel + "At2To32Plus1IsOutOfRange", value("4294967297"), run, {"case.toml:2", key.name + " = 4294967297 is out of range", "allowed: >=", example}});
      t.push_back({camel + "At2To63IsBeyondTomlIntegers", value("9223372036854775808"), run,
                   {"case.toml:2:", key.name + " = 9223372036854775808 is beyond the 64-bit integers of TOML", "allowed: >=", "fix line 2", example}});
    } else {
      t.push_back({camel + "SubnormalIsRefused", value("1e-320"), run, {"case.toml:2", key.name + " = 1e-320 is a subnormal number", "plausible: ", example}});
      t.push_back({camel + "At1e300IsRefused", value("1e300"), run, {"case.toml:2", key.name + " = 1e+300", example}});
      t.push_back({camel + "InfiniteIsRefused", value("inf"), run, {"case.toml:2", key.name + " must be a finite number", example}});
    }
  }
  return t;
}

fs::path fresh_sandbox(const std::string& name) {
  const fs::path dir = fs::temp_directory_path() / fmt::format("granwave-bad-input-{}-{}", ::getpid(), name);
  fs::remove_all(dir);
  fs::create_directories(dir);
  return dir;
}

class BadInput : public ::testing::TestWithParam<Row> {};

}  // namespace

TEST_P(BadInput, ExitsWithAClearMessageAndLosesNothing) {
  const Row& row = GetParam();
  const fs::path sandbox = fresh_sandbox(row.name);
  if (row.setup) row.setup(sandbox);
  const auto before = snapshot(sandbox);

  const Outcome o = run_granwave(row.args, sandbox);
  const std::string context = fmt::format("granwave {}\nstderr: {}\nstdout: {}", row.args, o.err, o.out);
  std::cout << fmt::format("[ row      ] granwave {} -> exit {}: {}", row.args, o.code, o.err);  // the table, for the log
  EXPECT_EQ(o.code, row.code) << context;
  for (const auto& s : row.expect) EXPECT_NE(o.err.find(s), std::string::npos) << "missing \"" << s << "\" in\n" << context;
  // one clear line, not HDF5's error stack, an uncaught exception or an abort
  for (const char* noise : {"HDF5-DIAG", "#000:", "terminate called", "H5::", "Aborted", "Segmentation"})
    EXPECT_EQ(o.err.find(noise), std::string::npos) << context;

  // Nothing lost, nothing partial: the sandbox is byte for byte what it was.
  const auto after = snapshot(sandbox);
  for (const auto& [name, bytes] : before) {
    const auto it = after.find(name);
    if (it == after.end()) ADD_FAILURE() << name << " was removed\n" << context;
    else EXPECT_TRUE(it->second == bytes) << name << " was changed\n" << context;
  }
  for (const auto& [name, bytes] : after) {
    EXPECT_TRUE(before.count(name)) << name << " was left behind by a refused command\n" << context;
    EXPECT_EQ(name.find(".tmp-"), std::string::npos) << name << "\n" << context;
  }
  if (!HasFailure()) fs::remove_all(sandbox);
}

INSTANTIATE_TEST_SUITE_P(Table, BadInput, ::testing::ValuesIn(rows()),
                         [](const ::testing::TestParamInfo<Row>& info) { return info.param.name; });

TEST(BadInputTable, HasAtLeast25Rows) { EXPECT_GE(rows().size(), 25u); }

// The short record of the table's analyse row: `granwave run` warns, with the minimum duration,
// and runs (a short run is a fine timing run; bench/cases/large.toml is one).
TEST(BadInputRun, ARunTooShortForTheAnalysisWarnsAndRuns) {
  const fs::path sandbox = fresh_sandbox("short-run");
  write_file(sandbox / "short.toml", kShortCase);
  copy_fixture("good/packing.h5", sandbox / "p" / "packing.h5");
  const Outcome o = run_granwave("run short.toml --packing p/packing.h5 --out out --quiet --threads 1", sandbox);
  EXPECT_EQ(o.code, 0) << o.err;
  EXPECT_NE(o.err.find("granwave: warning: wave.duration = 5e-05 s is too short for the analysis"), std::string::npos) << o.err;
  EXPECT_NE(o.err.find(min_duration_text()), std::string::npos) << o.err;
  EXPECT_NE(o.err.find("`granwave analyse` will refuse this record"), std::string::npos) << o.err;
  EXPECT_TRUE(fs::exists(sandbox / "out" / "results.h5"));
  // the automatic duration and the reference configs pass
  EXPECT_EQ(analysis_duration_problem(parse_config(kGoodCase, "good.toml")), "");
  for (const char* c : {"monodisperse.toml", "poly-half-delta.toml", "poly-delta.toml", "poly-2delta.toml"})
    EXPECT_EQ(analysis_duration_problem(load_config(fs::path(GRANWAVE_SOURCE_DIR) / "configs" / c)), "") << c;
  if (!HasFailure()) fs::remove_all(sandbox);
}

// --force is the one way to replace results, granwave's own only; it leaves no temporary file either.
TEST(BadInputRun, ForceReplacesResultsAndLeavesNoTemporaryFile) {
  const fs::path sandbox = fresh_sandbox("force");
  write_file(sandbox / "case.toml", kGoodCase);
  copy_fixture("good/packing.h5", sandbox / "out" / "packing.h5");
  copy_fixture("good/results.h5", sandbox / "out" / "results.h5");
  const std::string old_results = read_file(sandbox / "out" / "results.h5");
  // a results.h5 that granwave did not write is refused even with --force
  write_file(sandbox / "other" / "results.h5", "old results");
  const Outcome refused = run_granwave("run case.toml --packing out/packing.h5 --out other --quiet --threads 1 --force", sandbox);
  EXPECT_EQ(refused.code, 2) << refused.err;
  EXPECT_NE(refused.err.find("other/results.h5 is not a file granwave wrote"), std::string::npos) << refused.err;
  EXPECT_EQ(read_file(sandbox / "other" / "results.h5"), "old results");
  const Outcome o = run_granwave("run case.toml --packing out/packing.h5 --out out --quiet --threads 1 --force", sandbox);
  EXPECT_EQ(o.code, 0) << o.err;
  EXPECT_NE(read_file(sandbox / "out" / "results.h5"), old_results);
  EXPECT_EQ(read_file(sandbox / "out" / "packing.h5"), read_file(fixture("good/packing.h5")));  // an input: kept
  for (const auto& entry : fs::recursive_directory_iterator(sandbox))
    EXPECT_EQ(entry.path().string().find(".tmp-"), std::string::npos) << entry.path();
  const Outcome info = run_granwave("info out/results.h5", sandbox);
  EXPECT_EQ(info.code, 0) << info.err;
  EXPECT_NE(info.out.find("granwave-results"), std::string::npos) << info.out;
  if (!HasFailure()) fs::remove_all(sandbox);
}

// ---- the edge cases that are valid: they run to the end (exit 0) and write their results.
namespace {

Outcome run_valid_case(const std::string& name, const std::string& extra, bool own_packing = false) {
  const fs::path sandbox = fresh_sandbox(name);
  write_file(sandbox / "case.toml", std::string(kGoodCase) + extra);
  std::string args = "run case.toml --out out --quiet --threads 1";
  if (!own_packing) {
    copy_fixture("good/packing.h5", sandbox / "p" / "packing.h5");
    args += " --packing p/packing.h5";
  }
  Outcome o = run_granwave(args, sandbox);
  EXPECT_EQ(o.code, 0) << o.err;
  EXPECT_TRUE(fs::exists(sandbox / "out" / "results.h5")) << o.err;
  EXPECT_EQ(o.err.find("blew up"), std::string::npos) << o.err;
  if (!::testing::Test::HasFailure()) fs::remove_all(sandbox);
  return o;
}

}  // namespace

TEST(BadInputValid, AWaveRunWithoutAKickRunsToTheEnd) { run_valid_case("no-kick", "[wave]\nvelocity = 0.0\n"); }

TEST(BadInputValid, AWaveRunWithATinyKickRunsToTheEnd) { run_valid_case("tiny-kick", "[wave]\nvelocity = 1e-12\n"); }

TEST(BadInputValid, ASampleIntervalOfTwoTimeStepsRuns) { run_valid_case("two-steps", "[wave]\nsample_interval = 2e-7\n"); }

TEST(BadInputValid, HalfTheCriticalDampingRelaxesAndRuns) {
  const double half = 0.5 * critical_damping(parse_config(kGoodCase, "good.toml"));
  run_valid_case("half-critical", fmt::format("[contact]\ndamping = {}\n", half), /*own_packing=*/true);
}

// User annotations (attributes user_*, the group /user) are left alone: `granwave analyse` reads
// an annotated results file, and `granwave run` an annotated packing.
TEST(BadInputRun, AnnotatedFilesAreReadAsIfTheAnnotationsWereNotThere) {
  const fs::path sandbox = fresh_sandbox("annotated");
  copy_fixture("good/results.h5", sandbox / "run" / "results.h5");
  annotate(sandbox / "run" / "results.h5");
  const Outcome analyse = run_granwave("analyse run", sandbox);
  EXPECT_EQ(analyse.code, 0) << analyse.err;
  EXPECT_EQ(read_file(sandbox / "run" / "analysis.h5").empty(), false);
  const Outcome info = run_granwave("info run/results.h5", sandbox);
  EXPECT_EQ(info.code, 0) << info.err;
  EXPECT_NE(info.out.find("user_note"), std::string::npos) << info.out;
  write_file(sandbox / "case.toml", kGoodCase);
  copy_fixture("good/packing.h5", sandbox / "p" / "packing.h5");
  {
    H5::H5File f((sandbox / "p" / "packing.h5").string(), H5F_ACC_RDWR);
    h5::attribute(f, "user_note", std::string("relaxed on the cluster"));
    H5::Group user = f.createGroup("user");
    h5::attribute(user, "by", std::string("a user"));
  }
  const Outcome run = run_granwave("run case.toml --packing p/packing.h5 --out out --quiet --threads 1", sandbox);
  EXPECT_EQ(run.code, 0) << run.err;
  if (!HasFailure()) fs::remove_all(sandbox);
}

// A packing without checksum runs with --accept-unchecked (and is still validated).
TEST(BadInputRun, APackingWithoutChecksumRunsWithAcceptUnchecked) {
  const fs::path sandbox = fresh_sandbox("unchecked");
  write_file(sandbox / "case.toml", kGoodCase);
  copy_fixture("good/packing.h5", sandbox / "p" / "packing.h5");
  drop_checksum(sandbox / "p" / "packing.h5");
  const Outcome o = run_granwave("run case.toml --packing p/packing.h5 --out out --quiet --threads 1 --accept-unchecked", sandbox);
  EXPECT_EQ(o.code, 0) << o.err;
  EXPECT_TRUE(fs::exists(sandbox / "out" / "results.h5"));
  if (!HasFailure()) fs::remove_all(sandbox);
}

// A full disk: `granwave run` on a small tmpfs (mounted in a private mount namespace, so nothing
// outside the test sees it) exits 2 with a clear message, does not crash at exit (it did: a failed
// HDF5 close left a file that crashed H5close), and leaves no temporary file. Sizes that fail a
// checkpoint and the results file.
TEST(BadInputRun, ARunOnAFullDiskExitsWithAClearMessageAndLeavesNoTemporary) {
  if (std::system("unshare -m sh -c 'd=$(mktemp -d) && mount -t tmpfs -o size=64k tmpfs $d && umount $d; s=$?; rmdir $d; exit $s' "
                  "> /dev/null 2>&1") != 0) {
    GTEST_SKIP() << "cannot mount a tmpfs in a private mount namespace here (needs root or user namespaces: unshare -m)";
  }
  const fs::path sandbox = fresh_sandbox("full-disk");
  write_file(sandbox / "case.toml", kGoodCase);
  copy_fixture("good/packing.h5", sandbox / "p" / "packing.h5");
  fs::create_directories(sandbox / "full");
  // (size, checkpoints): the first checkpoint does not fit; no checkpoints and the results do not fit
  // (about 710 kB in format version 2, sigma_zz and the contacts deflated; 1 MB in version 1,
  // when this was 600k).
  // Either way nothing resumable was written, so the folder the run created is gone again.
  for (const auto& [size, options] : std::vector<std::pair<std::string, std::string>>{{"100k", ""}, {"300k", "--checkpoint-every -1"}}) {
    const std::string inner = fmt::format(
        "mount -t tmpfs -o size={} tmpfs full && {} run case.toml --packing p/packing.h5 --out full/out --quiet --threads 1 {} "
        "2> err; echo $? > code; ls -A -R full > left 2> /dev/null; true", size, GRANWAVE_BINARY, options);
    const std::string command = fmt::format("cd {} && unshare -m sh -c {}", quote(sandbox), quote(inner));
    ASSERT_EQ(std::system(command.c_str()), 0) << command;
    const std::string err = read_file(sandbox / "err"), left = read_file(sandbox / "left");
    EXPECT_EQ(read_file(sandbox / "code"), "2\n") << size << ": " << err;
    EXPECT_NE(err.find("full/out/"), std::string::npos) << err;
    EXPECT_NE(err.find("No space left on device"), std::string::npos) << err;
    EXPECT_NE(err.find("is the disk full"), std::string::npos) << err;
    for (const char* noise : {"HDF5-DIAG", "#000:", "terminate called", "H5::", "Segmentation", "~"})
      EXPECT_EQ(err.find(noise), std::string::npos) << err;
    EXPECT_EQ(left.find(".tmp-"), std::string::npos) << "left on the full disk: " << left;
    EXPECT_EQ(left.find("results.h5"), std::string::npos) << "left on the full disk: " << left;
  }
  if (!HasFailure()) fs::remove_all(sandbox);
}
