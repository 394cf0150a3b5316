// granwave against LAMMPS (Debian's /usr/bin/lmp, GRANULAR package) on the same wave experiment,
// run by bench/compare_lammps.py:
//   - bench/cases/paper.toml, 4 x 4 x 200 spheres, linear spring (pair_style gran/hooke), 20,000 steps;
//   - bench/cases/hertz.toml, the same packing with the Hertz law (pair_style granular
//     hertz/material E 0 nu tangential linear_nohistory 0 0 damping viscoelastic), 5,000 steps;
//   - bench/cases/hertz_mindlin.toml, Hertz + Mindlin with friction 0.5 (tangential mindlin NULL 0 0.5),
//     5,000 steps (pair granular is slow: --steps keeps each test within a minute or two);
//   - bench/cases/poly_2delta.toml, 4 x 4 x 80 spheres with radii a0 +- 2 delta (linear spring),
//     8,000 steps. Its layer stress is granwave's Love-Weber sum (arm = r - overlap/2) evaluated
//     by compare_lammps.py on LAMMPS's dumped positions (--stress positions, the script's default
//     for unequal radii), after that sum has reproduced granwave's own rest stress; LAMMPS's
//     compute stress/atom splits each pair's virial half-and-half, which is granwave's sum for
//     equal radii only (the monodisperse cases compare that virial).
// The per-layer sigma_zz(t) and the kinetic energy must agree within 1e-4 of the signal's maximum
// (they agree to about 1e-6: round-off). Skipped where LAMMPS or python3-h5py is missing
// (scripts/install-deps.sh --bench installs LAMMPS).
#include <gtest/gtest.h>
#include <sys/wait.h>
#include <unistd.h>

#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <regex>
#include <sstream>
#include <string>

namespace fs = std::filesystem;

namespace {

constexpr const char* kLammps = "/usr/bin/lmp";
constexpr const char* kPython = "/usr/bin/python3";
constexpr double kTolerance = 1e-4;

int shell(const std::string& command) {
  const int status = std::system(command.c_str());
  return WIFEXITED(status) ? WEXITSTATUS(status) : -1;
}

std::string slurp(const fs::path& file) {
  std::ifstream in(file);
  std::stringstream text;
  text << in.rdbuf();
  return text.str();
}

// A number from the flat JSON that compare_lammps.py writes; NaN when the key is missing.
double json_number(const std::string& json, const std::string& key) {
  const std::regex re("\"" + key + "\":\\s*([-+0-9.eE]+)");
  std::smatch m;
  return std::regex_search(json, m, re) ? std::stod(m[1].str()) : std::nan("");
}

// Skips the test (returns a reason) where LAMMPS, its pair style or python3's numpy/h5py is missing.
std::string missing_tools(const std::string& pair_style) {
  if (::access(kLammps, X_OK) != 0)
    return std::string(kLammps) + " not found: install LAMMPS with scripts/install-deps.sh --bench (Debian's lammps)";
  if (shell(std::string(kPython) + " -c 'import numpy, h5py' > /dev/null 2>&1") != 0)
    return std::string(kPython) + " lacks numpy/h5py (python3-numpy, python3-h5py)";
  if (shell(std::string(kLammps) + " -h 2>/dev/null | grep -qw '" + pair_style + "'") != 0)
    return std::string(kLammps) + " has no pair style " + pair_style + " (LAMMPS built without the GRANULAR package)";
  return "";
}

// A string value from the same JSON; empty when the key is missing.
std::string json_string(const std::string& json, const std::string& key) {
  const std::regex re("\"" + key + "\":\\s*\"([^\"]*)\"");
  std::smatch m;
  return std::regex_search(json, m, re) ? m[1].str() : std::string();
}

// bench/compare_lammps.py on a bench case, shortened to `steps` (0: the case's own duration);
// checks the two measures and the equilibrium stresses, and that the run had the expected length.
// numbers (if given) receives the JSON, for checks of the case's own.
void expect_agreement(const std::string& case_name, int steps, double expected_steps, double expected_samples,
                      std::string* numbers_out = nullptr) {
  const fs::path work =
      fs::temp_directory_path() / ("granwave-lammps-" + case_name + "-" + std::to_string(::getpid()));
  fs::remove_all(work);
  fs::create_directories(work);
  const fs::path json = work / "comparison.json";
  const fs::path log = work / "compare.log";
  const std::string source = GRANWAVE_SOURCE_DIR;
  const std::string command = std::string(kPython) + " " + source + "/bench/compare_lammps.py --case " + source +
                              "/bench/cases/" + case_name + ".toml" +
                              (steps > 0 ? " --steps " + std::to_string(steps) : std::string()) + " --granwave " +
                              GRANWAVE_BINARY + " --lmp " + kLammps + " --threads 1 --work " + work.string() +
                              " --json " + json.string() + " > " + log.string() + " 2>&1";
  const int code = shell(command);
  const std::string output = slurp(log);
  ASSERT_TRUE(code == 0 || code == 1) << "compare_lammps.py failed (status " << code << "):\n" << output;
  ASSERT_TRUE(fs::exists(json)) << output;

  const std::string numbers = slurp(json);
  if (numbers_out) *numbers_out = numbers;
  const double stress = json_number(numbers, "stress_rel_diff");
  const double kinetic = json_number(numbers, "kinetic_rel_diff");
  const double equilibrium = json_number(numbers, "equilibrium_rel_diff");
  EXPECT_EQ(json_number(numbers, "steps"), expected_steps) << numbers;
  EXPECT_EQ(json_number(numbers, "samples"), expected_samples) << numbers;
  EXPECT_LE(equilibrium, kTolerance) << "equilibrium layer stress differs\n" << output;
  EXPECT_LE(stress, kTolerance) << "per-layer sigma_zz(t): max |LAMMPS - granwave| / max |sigma_zz - sigma_zz0|\n"
                                << output;
  EXPECT_LE(kinetic, kTolerance) << "kinetic energy: max |LAMMPS - granwave| / max KE\n" << output;
  EXPECT_EQ(code, 0) << output;
  std::cout << output;
  if (!::testing::Test::HasFailure()) fs::remove_all(work);
}

}  // namespace

TEST(Lammps, HertzCaseAgreesWithLammpsWithin1e4OfTheSignal) {
  const std::string missing = missing_tools("granular");
  if (!missing.empty()) GTEST_SKIP() << missing;
  expect_agreement("hertz", 5000, 5000.0, 501.0);
}

TEST(Lammps, HertzMindlinCaseAgreesWithLammpsWithin1e4OfTheSignal) {
  const std::string missing = missing_tools("granular");
  if (!missing.empty()) GTEST_SKIP() << missing;
  expect_agreement("hertz_mindlin", 5000, 5000.0, 501.0);
}

TEST(Lammps, PaperCaseAgreesWithLammpsWithin1e4OfTheSignal) {
  const std::string missing = missing_tools("gran/hooke");
  if (!missing.empty()) GTEST_SKIP() << missing;
  expect_agreement("paper", 0, 20000.0, 2001.0);
}

// Radii uniform in a0 +- da, da = 2 delta: LAMMPS's half-and-half virial split is not granwave's
// arm = r - overlap/2 (it misses by about a quarter of the signal), so the stress is granwave's sum
// on LAMMPS's positions, dumped at every sample.
TEST(Lammps, APolydisperse2DeltaPackingAgreesWithLammpsWithin1e4OfTheSignal) {
  const std::string missing = missing_tools("gran/hooke");
  if (!missing.empty()) GTEST_SKIP() << missing;
  std::string numbers;
  expect_agreement("poly_2delta", 0, 8000.0, 801.0, &numbers);
  EXPECT_EQ(json_string(numbers, "stress_definition"), "positions") << numbers;
  EXPECT_EQ(json_number(numbers, "dumped_frames"), 801.0) << numbers;
  // the Python sum is granwave's: on granwave's packing it gives granwave's rest stress to round-off
  EXPECT_LE(json_number(numbers, "definition_check_rel"), 1e-9) << numbers;
  // and the radii do differ enough for the virial split to fail: the case tests what it claims
  EXPECT_GT(json_number(numbers, "virial_stress_rel_diff"), 1e-2) << numbers;
}
