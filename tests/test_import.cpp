// Packings from other programs (run --packing FILE.data | table) and the LAMMPS export
// (granwave export-lammps DIR): round trips bit for bit, the same wave run, and each bad input
// refused with its line, field and fix (packing/packing_import.hpp, study/export_lammps.hpp).
#include <gtest/gtest.h>
#include <sys/wait.h>
#include <unistd.h>

#include <cstdlib>
#include <filesystem>
#include <fmt/format.h>
#include <fstream>
#include <functional>
#include <random>
#include <regex>
#include <sstream>

#include "granwave/core/error.hpp"
#include "granwave/io/hdf5_util.hpp"
#include "granwave/packing/packing_file.hpp"
#include "granwave/packing/packing_import.hpp"
#include "granwave/study/case_setup.hpp"
#include "granwave/study/export_lammps.hpp"
#include "granwave/study/relax_case.hpp"
#include "test_process.hpp"
#include "test_support.hpp"

namespace fs = std::filesystem;
using namespace granwave;

namespace {

using Outcome = test::CliOutcome;

fs::path workdir() {
  const fs::path dir = fs::temp_directory_path() / ("granwave-import-" + std::to_string(::getpid()));
  fs::create_directories(dir);
  return dir;
}

Outcome run_granwave(const std::string& args) { return test::run_granwave_shell(args, workdir() / "granwave.log"); }

std::string slurp(const fs::path& file) {
  std::ifstream in(file);
  std::stringstream text;
  text << in.rdbuf();
  return text.str();
}

// 4 x 4 x 4 mobile layers, radii a0 +- delta: a polydisperse packing that relaxation moves.
Config tiny_case() { return test::small_case(4, 1.0); }

const RelaxedCase& relaxed_tiny() {
  static const RelaxedCase relaxed = [] {
    Progress quiet(true);
    return relax_case(tiny_case(), quiet);
  }();
  return relaxed;
}

std::string table_text(const Packing& packing, bool frozen_column) {
  std::string t = "# x y z r frozen (m)\n";
  const auto& p = packing.particles;
  for (std::size_t i = 0; i < p.size(); ++i) {
    t += fmt::format("{:.17g} {:.17g} {:.17g} {:.17g}", p.position[i].x, p.position[i].y, p.position[i].z, p.radius[i]);
    t += frozen_column ? fmt::format(" {}\n", int(p.frozen[i])) : std::string("\n");
  }
  return t;
}

void expect_same_packing(const Packing& a, const Packing& b) {
  ASSERT_EQ(a.particles.size(), b.particles.size());
  for (std::size_t i = 0; i < a.particles.size(); ++i) {
    for (int k = 0; k < 3; ++k) ASSERT_EQ(a.particles.position[i][k], b.particles.position[i][k]) << "particle " << i;
    ASSERT_EQ(a.particles.radius[i], b.particles.radius[i]) << "particle " << i;
    ASSERT_EQ(a.particles.mass[i], b.particles.mass[i]) << "particle " << i;
    ASSERT_EQ(a.particles.layer[i], b.particles.layer[i]) << "particle " << i;
    ASSERT_EQ(a.particles.frozen[i], b.particles.frozen[i]) << "particle " << i;
  }
  for (int k = 0; k < 3; ++k) {
    EXPECT_EQ(a.box.lo[k], b.box.lo[k]);
    EXPECT_EQ(a.box.hi[k], b.box.hi[k]);
    EXPECT_EQ(a.box.periodic[k], b.box.periodic[k]);
  }
  EXPECT_EQ(a.layers, b.layers);
  EXPECT_EQ(a.layer_spacing, b.layer_spacing);
  EXPECT_EQ(a.density, b.density);
}

using test::error_of;

std::string lammps_of_tiny() { return lammps_data_text(relaxed_tiny().packing, "test data"); }

std::string import_error(const std::string& text, PackingFormat format) {
  return error_of([&] { import_packing_text(text, format, tiny_case(), "p.dat"); });
}

// Replaces the first match of `pattern` in `text`.
std::string edit(const std::string& text, const std::string& pattern, const std::string& by) {
  return std::regex_replace(text, std::regex(pattern), by, std::regex_constants::format_first_only);
}

// The line of `text` that starts with `prefix` (1-based), 0 if none.
std::size_t line_starting(const std::string& text, const std::string& prefix) {
  std::istringstream in(text);
  std::string line;
  for (std::size_t n = 1; std::getline(in, line); ++n)
    if (line.rfind(prefix, 0) == 0) return n;
  return 0;
}

#define EXPECT_HAS(message, part) EXPECT_NE((message).find(part), std::string::npos) << (message)

std::vector<double> sigma_zz(const fs::path& results) {
  H5::H5File f = h5::open_checked(results.string(), "granwave-results");
  return h5::read_doubles(f, "sigma_zz", results.string()).data;
}

fs::path case_file(const std::string& name, const std::string& text) {
  const fs::path file = workdir() / name;
  std::ofstream(file) << text;
  return file;
}

// The work folder goes when the tests end (kept when one failed, to look at).
class RemoveWorkdir : public ::testing::Environment {
 public:
  void TearDown() override {
    if (!::testing::UnitTest::GetInstance()->Failed()) fs::remove_all(workdir());
  }
};
const auto* const kRemoveWorkdir = ::testing::AddGlobalTestEnvironment(new RemoveWorkdir);

const char* kTinyCase = "name = \"tiny\"\n[packing]\nlayers = 4\npolydispersity = 1.0\n[wave]\nduration = 5e-5\n";

}  // namespace

TEST(Import, ALammpsDataFileOfARelaxedPackingReadsBackBitForBit) {
  const Packing back = import_packing_text(lammps_of_tiny(), PackingFormat::LammpsData, tiny_case(), "p.data");
  expect_same_packing(relaxed_tiny().packing, back);
}

TEST(Import, ATableOfARelaxedPackingReadsBackBitForBitWithOrWithoutItsFrozenColumn) {
  for (bool frozen_column : {true, false}) {
    const Packing back = import_packing_text(table_text(relaxed_tiny().packing, frozen_column), PackingFormat::Table, tiny_case(), "p.txt");
    expect_same_packing(relaxed_tiny().packing, back);
  }
}

TEST(Import, TheFormatIsToldByContent) {
  const fs::path dir = workdir();
  std::ofstream(dir / "a.txt") << lammps_of_tiny();
  std::ofstream(dir / "b.data") << table_text(relaxed_tiny().packing, false);
  save_packing(dir / "c.bin", relaxed_tiny().packing, relaxed_tiny().info);
  EXPECT_EQ(detect_packing_format(dir / "a.txt"), PackingFormat::LammpsData);
  EXPECT_EQ(detect_packing_format(dir / "b.data"), PackingFormat::Table);
  EXPECT_EQ(detect_packing_format(dir / "c.bin"), PackingFormat::Granwave);
  // text that is neither (a case file) goes to the HDF5 reader, which says what it is
  std::ofstream(dir / "d.toml") << "name = \"x\"\n";
  EXPECT_EQ(detect_packing_format(dir / "d.toml"), PackingFormat::Granwave);
  EXPECT_FALSE(has_hdf5_signature(dir / "d.toml"));
  EXPECT_TRUE(has_hdf5_signature(dir / "c.bin"));
  // and the reader follows it
  expect_same_packing(relaxed_tiny().packing, import_packing(dir / "a.txt", tiny_case()));
  expect_same_packing(relaxed_tiny().packing, import_packing(dir / "b.data", tiny_case()));
}

TEST(Import, ATableLineWithThreeColumnsIsRefusedWithItsLineNumber) {
  std::string t = table_text(relaxed_tiny().packing, false);
  t = edit(t, "\n([^ \n]+ [^ \n]+ [^ \n]+) [^ \n]+\n", "\n$1\n");  // line 2 loses its radius
  const std::string e = import_error(t, PackingFormat::Table);
  EXPECT_HAS(e, "p.dat (table x y z r [frozen], read as SI units");
  EXPECT_HAS(e, "line 2: 3 columns, expected x y z r [frozen]");
}

TEST(Import, ANonNumberInATableIsRefusedNamingItsColumn) {
  std::string t = table_text(relaxed_tiny().packing, true);
  t = edit(t, "\n([^ \n]+) [^ \n]+ ", "\n$1 abc ");
  EXPECT_HAS(import_error(t, PackingFormat::Table), "line 2: column 2 (y) is 'abc', not a finite number");
}

TEST(Import, ANegativeRadiusIsRefused) {
  std::string t = table_text(relaxed_tiny().packing, false);
  t = edit(t, "\n([^ \n]+ [^ \n]+ [^ \n]+) ([^ \n]+)\n", "\n$1 -$2\n");
  EXPECT_HAS(import_error(t, PackingFormat::Table), "line 2: column 4 (r) is -");
  EXPECT_HAS(import_error(t, PackingFormat::Table), "a radius must be positive");
  // and a negative diameter in LAMMPS data
  std::string l = lammps_of_tiny();
  l = edit(l, "\n1 2 ", "\n1 2 -");
  EXPECT_HAS(import_error(l, PackingFormat::LammpsData), "column 3 (diameter) of atom 1 is -");
}

TEST(Import, ALayerWithAnAtomTooManyIsRefusedWithTheLayerCounts) {
  // atom 1 (bottom boundary layer) moved up by one layer spacing: layer -1 holds 15, layer 0 17
  Packing moved = relaxed_tiny().packing;
  moved.particles.position[0].z += moved.layer_spacing;
  const std::string e = import_error(lammps_data_text(moved, "t"), PackingFormat::LammpsData);
  EXPECT_HAS(e, "layer -1 (z = ");
  EXPECT_HAS(e, "holds 15 spheres");
  EXPECT_HAS(e, "the case has nx x ny = 4 x 4 = 16 in every layer");
}

TEST(Import, AnAtomBetweenTwoLayersIsRefused) {
  Packing moved = relaxed_tiny().packing;
  moved.particles.position[40].z += 0.5 * moved.layer_spacing;  // layer 1 -> between 1 and 2
  const std::string data = lammps_data_text(moved, "t");
  const std::string e = import_error(data, PackingFormat::LammpsData);
  EXPECT_HAS(e, fmt::format("atom 41 (line {}) at z = ", line_starting(data, "41 1 ")));
  EXPECT_HAS(e, "is between layers 1 and 2 of the case");
  EXPECT_HAS(e, "is this the packing of this case");
}

TEST(Import, AWrongAtomCountIsRefused) {
  const std::string t = table_text(relaxed_tiny().packing, false);
  const std::string shorter = t.substr(0, t.rfind('\n', t.size() - 2) + 1);  // the last sphere dropped
  EXPECT_HAS(import_error(shorter, PackingFormat::Table), "holds 95 spheres, but the case has nx x ny = 4 x 4 spheres in each of its 6 layers");
  // LAMMPS: the header's count against the Atoms section
  std::string l = edit(lammps_of_tiny(), "\n96 atoms\n", "\n97 atoms\n");
  EXPECT_HAS(import_error(l, PackingFormat::LammpsData), "the Atoms section has 96 lines, but the header (line 3) says 97 atoms");
}

TEST(Import, ALammpsBoxOtherThanTheCasesIsRefused) {
  std::string l = edit(lammps_of_tiny(), "\n0 ([^ \n]+) xlo xhi", "\n0 0.01 xlo xhi");
  const std::string e = import_error(l, PackingFormat::LammpsData);
  EXPECT_HAS(e, "line 6: xlo xhi = 0 0.01 m, but the case's box along x is 0 .. ");
  EXPECT_HAS(e, "nx l, l = 2 a0 - delta");
}

TEST(Import, ALammpsFileInMillimetresIsRefusedWithTheUnitsItAssumes) {
  Packing mm = relaxed_tiny().packing;
  for (auto& r : mm.particles.radius) r *= 1000.0;
  for (auto& x : mm.particles.position) x = 1000.0 * x;
  for (int a = 0; a < 3; ++a) mm.box.lo[a] *= 1000.0, mm.box.hi[a] *= 1000.0;
  const std::string e = import_error(lammps_data_text(mm, "mm"), PackingFormat::LammpsData);
  EXPECT_HAS(e, "read as SI units: m, kg/m^3");
  EXPECT_HAS(e, "times the case's");
  EXPECT_HAS(e, "divide lengths by 1000");
}

TEST(Import, ADensityOtherThanTheCasesIsRefused) {
  std::string l = edit(lammps_of_tiny(), "\n1 2 ([^ \n]+) 2000 ", "\n1 2 $1 2 ");
  const std::string e = import_error(l, PackingFormat::LammpsData);
  EXPECT_HAS(e, "column 4 (density) of atom 1 is 2, but the case has packing.density = 2000 kg/m^3");
  EXPECT_HAS(e, "multiply densities by 1000");
}

TEST(Import, VelocitiesAreReadOnlyWhenZero) {
  std::string zero = lammps_of_tiny() + "\nVelocities\n\n";
  for (int i = 1; i <= 96; ++i) zero += fmt::format("{} 0 0 0 0 0 0\n", i);
  expect_same_packing(relaxed_tiny().packing, import_packing_text(zero, PackingFormat::LammpsData, tiny_case(), "v.data"));
  const std::string moving = edit(zero, "\n7 0 0 0 ", "\n7 0 0 1e-3 ");
  const std::string e = import_error(moving, PackingFormat::LammpsData);
  EXPECT_HAS(e, "atom 7 has a velocity '1e-3' (column 4)");
  EXPECT_HAS(e, "remove the Velocities section or set it to zero");
}

TEST(Import, AnAtomStyleOtherThanSphereIsRefused) {
  const std::string l = edit(lammps_of_tiny(), "Atoms # sphere", "Atoms # atomic");
  EXPECT_HAS(import_error(l, PackingFormat::LammpsData), "line 10: Atoms # atomic: granwave reads atom_style sphere");
  const std::string bonds = edit(lammps_of_tiny(), "\n2 atom types\n", "\n2 atom types\n3 bonds\n");
  EXPECT_HAS(import_error(bonds, PackingFormat::LammpsData), "line 5: '3 bonds': granwave reads spheres only");
}

TEST(Import, AFrozenColumnAgainstTheBoundaryLayersIsRefused) {
  std::string t = table_text(relaxed_tiny().packing, true);
  t = edit(t, " 1\n", " 0\n");  // the first sphere of layer -1 made mobile
  const std::string e = import_error(t, PackingFormat::Table);
  EXPECT_HAS(e, "line 2: frozen = 0, but the sphere of line 2 is in the boundary layer -1");
  EXPECT_HAS(e, "set frozen to 1 there, or leave the column out");
}

// End to end: relax, run from packing.h5; export-lammps; run from the exported packing.data and
// from a table of it: the same signal, bit for bit (the imported packing is relaxed first, and a
// packing already at equilibrium is not moved).
TEST(Import, ALammpsDataFileOfARelaxedPackingRunsToTheSameSignalAsItsPackingFile) {
  const fs::path dir = workdir() / "roundtrip";
  fs::remove_all(dir);
  const fs::path config = case_file("tiny.toml", kTinyCase);
  const Outcome run = run_granwave("run " + config.string() + " --out " + (dir / "run").string() + " --quiet");
  ASSERT_EQ(run.code, 0) << run.output;
  const Outcome exported = run_granwave("export-lammps " + (dir / "run").string());
  ASSERT_EQ(exported.code, 0) << exported.output;
  ASSERT_TRUE(fs::exists(dir / "run" / kLammpsDataFile));
  ASSERT_TRUE(fs::exists(dir / "run" / kLammpsScriptFile));
  const Outcome from_data = run_granwave("run " + config.string() + " --packing " + (dir / "run" / kLammpsDataFile).string() +
                                         " --out " + (dir / "from-data").string() + " --quiet");
  ASSERT_EQ(from_data.code, 0) << from_data.output;
  EXPECT_HAS(from_data.output, "imported");
  const auto reference = sigma_zz(dir / "run" / "results.h5");
  EXPECT_EQ(reference, sigma_zz(dir / "from-data" / "results.h5"));
  // the run folder holds the packing it started from, in granwave's format
  const Packing original = load_packing(dir / "run" / "packing.h5");
  expect_same_packing(original, load_packing(dir / "from-data" / "packing.h5"));

  std::ofstream(dir / "packing.txt") << table_text(original, false);
  const Outcome from_table = run_granwave("run " + config.string() + " --packing " + (dir / "packing.txt").string() + " --out " +
                                          (dir / "from-table").string() + " --quiet --no-relax");
  ASSERT_EQ(from_table.code, 0) << from_table.output;
  EXPECT_EQ(reference, sigma_zz(dir / "from-table" / "results.h5"));
}

TEST(Import, ABadImportedPackingLeavesTheOutputFolderAloneAndNamesTheLine) {
  const fs::path dir = workdir() / "bad";
  fs::remove_all(dir);
  const fs::path config = case_file("tiny.toml", kTinyCase);
  const fs::path table = workdir() / "bad.txt";
  std::ofstream(table) << "# a table\n0 0 0\n";
  const Outcome o = run_granwave("run " + config.string() + " --packing " + table.string() + " --out " + dir.string() + " --quiet");
  EXPECT_EQ(o.code, 2);
  EXPECT_HAS(o.output, table.string() + " (table x y z r [frozen], read as SI units: m, kg/m^3): line 2: 3 columns");
  EXPECT_FALSE(fs::exists(dir));
  // a file that is no packing at all: the HDF5 reader's message, and the formats granwave reads
  const Outcome neither = run_granwave("run " + config.string() + " --packing " + config.string() + " --out " + dir.string() + " --quiet");
  EXPECT_EQ(neither.code, 2);
  EXPECT_HAS(neither.output, "not an HDF5 file (it is a text file)");
  EXPECT_HAS(neither.output, "granwave also reads LAMMPS data files");
  EXPECT_FALSE(fs::exists(dir));
  // --no-relax is for imported packings only
  const Outcome n = run_granwave("run " + config.string() + " --no-relax --out " + dir.string() + " --quiet");
  EXPECT_EQ(n.code, 2);
  EXPECT_HAS(n.output, "--no-relax: applies to a packing imported");
}

TEST(Import, ExportLammpsRefusesToOverwriteWithoutForceAndReplacesItsOwnFilesWithIt) {
  const fs::path dir = workdir() / "export";
  fs::remove_all(dir);
  const fs::path config = case_file("tiny.toml", kTinyCase);
  ASSERT_EQ(run_granwave("relax " + config.string() + " --out " + dir.string() + " --quiet").code, 0);
  const Outcome first = run_granwave("export-lammps " + dir.string() + " --out " + (dir / "lmp").string());
  ASSERT_EQ(first.code, 0) << first.output;
  const std::string before = slurp(dir / "lmp" / kLammpsScriptFile);
  EXPECT_EQ(before.rfind(kLammpsScriptHeader, 0), 0u);
  EXPECT_HAS(before, "pair_style      gran/hooke ${k} 0.0 0.0 0.0 0.0 0");
  EXPECT_HAS(before, "variable        k index 100000");
  EXPECT_HAS(before, "variable        dt index 9.9999999999999995e-08");
  const Outcome again = run_granwave("export-lammps " + dir.string() + " --out " + (dir / "lmp").string());
  EXPECT_EQ(again.code, 2);
  EXPECT_HAS(again.output, "--force");
  EXPECT_EQ(slurp(dir / "lmp" / kLammpsScriptFile), before);
  EXPECT_EQ(run_granwave("export-lammps " + dir.string() + " --out " + (dir / "lmp").string() + " --force").code, 0);
  // a file of the user's under that name is not granwave's: kept even with --force
  std::ofstream(dir / "lmp" / kLammpsDataFile) << "my own notes\n";
  const Outcome user = run_granwave("export-lammps " + dir.string() + " --out " + (dir / "lmp").string() + " --force");
  EXPECT_EQ(user.code, 2) << user.output;
  EXPECT_EQ(slurp(dir / "lmp" / kLammpsDataFile), "my own notes\n");
}

TEST(Import, ExportLammpsRefusesALawWithoutALammpsInput) {
  Config c = tiny_case();
  c.contact.damping = 1e-3;
  EXPECT_HAS(error_of([&] { lammps_export(relaxed_tiny().packing, c, "p"); }), "contact.damping = 0.001 kg/s has no LAMMPS input here");
}

// An imported packing is relaxed before the kick: the case's own lattice, unrelaxed (radii a0 +-
// delta at the ideal positions), given as a table, runs to the same signal, bit for bit, as a
// plain run that builds and relaxes it; with --no-relax it does not (and its packing.h5 says so).
TEST(Import, AnUnrelaxedTableOfTheCasesLatticeIsRelaxedToTheSameRunAsAPlainRun) {
  const fs::path dir = workdir() / "relax";
  fs::remove_all(dir);
  const fs::path config = case_file("tiny.toml", kTinyCase);
  ASSERT_EQ(run_granwave("run " + config.string() + " --out " + (dir / "plain").string() + " --quiet").code, 0);
  const Packing lattice = build_packing(load_config(config));
  fs::create_directories(dir);
  std::ofstream(dir / "lattice.txt") << table_text(lattice, true);
  const Outcome relaxed = run_granwave("run " + config.string() + " --packing " + (dir / "lattice.txt").string() + " --out " +
                                       (dir / "imported").string() + " --quiet");
  ASSERT_EQ(relaxed.code, 0) << relaxed.output;
  EXPECT_HAS(relaxed.output, "relaxed in ");
  const auto reference = sigma_zz(dir / "plain" / "results.h5");
  EXPECT_EQ(reference, sigma_zz(dir / "imported" / "results.h5"));
  expect_same_packing(load_packing(dir / "plain" / "packing.h5"), load_packing(dir / "imported" / "packing.h5"));

  const Outcome as_is = run_granwave("run " + config.string() + " --packing " + (dir / "lattice.txt").string() + " --out " +
                                     (dir / "as-is").string() + " --quiet --no-relax");
  ASSERT_EQ(as_is.code, 0) << as_is.output;
  EXPECT_NE(reference, sigma_zz(dir / "as-is" / "results.h5"));
  PackingInfo info;
  load_packing(dir / "as-is" / "packing.h5", &info);
  EXPECT_FALSE(info.relaxed);
  // and export-lammps says so in what it prints
  const Outcome exported = run_granwave("export-lammps " + (dir / "as-is").string());
  ASSERT_EQ(exported.code, 0) << exported.output;
  EXPECT_HAS(exported.output, "this packing was not relaxed");
}

// Damaged files: every cut of a LAMMPS data file and of a table at a line end, and bytes changed
// at random (seeded), give a packing or a granwave Error, never another exception or a crash.
TEST(Import, EveryCutAndByteChangeOfADataFileOrTableIsAPackingOrAClearError) {
  std::mt19937_64 random(15);
  const std::string bytes = std::string("0123456789 -+.eE#\n\tAtomsxlo") + std::string(1, '\0') + "\xff";
  for (const auto& [format, text] : {std::pair{PackingFormat::LammpsData, lammps_of_tiny()},
                                     std::pair{PackingFormat::Table, table_text(relaxed_tiny().packing, true)}}) {
    std::vector<std::string> variants;
    for (std::size_t at = text.find('\n'); at != std::string::npos; at = text.find('\n', at + 1)) variants.push_back(text.substr(0, at));
    for (int k = 0; k < 300; ++k) {
      std::string v = text;
      for (int flips = 1 + static_cast<int>(random() % 3); flips > 0; --flips)
        v[random() % v.size()] = bytes[random() % bytes.size()];
      variants.push_back(v);
    }
    std::size_t accepted = 0;
    for (const auto& v : variants) {
      try {
        import_packing_text(v, format, tiny_case(), "damaged");
        ++accepted;
      } catch (const Error& e) {
        EXPECT_HAS(std::string(e.what()), "damaged (");
      } catch (const std::exception& e) {
        ADD_FAILURE() << "not a granwave Error: " << e.what() << "\n--- input\n" << v;
      }
    }
    EXPECT_LT(accepted, variants.size());  // damage is noticed (most cuts drop spheres)
  }
}
