// The command line end to end: run, relax + run --packing, refusals; results readable by h5py.
#include <gtest/gtest.h>
#include <sys/wait.h>

#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <sstream>

#include "granwave/io/hdf5_util.hpp"

namespace fs = std::filesystem;
using namespace granwave;

namespace {

struct Outcome {
  int code;
  std::string output;
};

Outcome run_granwave(const std::string& args) {
  const fs::path log = fs::temp_directory_path() / ("granwave-cli-" + std::to_string(::getpid()) + ".log");
  const std::string command = std::string(GRANWAVE_BINARY) + " " + args + " > " + log.string() + " 2>&1";
  const int status = std::system(command.c_str());
  std::ifstream in(log);
  std::stringstream text;
  text << in.rdbuf();
  return {WIFEXITED(status) ? WEXITSTATUS(status) : -1, text.str()};
}

fs::path workdir() {
  const fs::path dir = fs::temp_directory_path() / ("granwave-cli-" + std::to_string(::getpid()));
  fs::create_directories(dir);
  return dir;
}

fs::path small_case(const std::string& extra = "") {
  const fs::path file = workdir() / "small.toml";
  std::ofstream(file) << "name = \"small\"\n[packing]\nlayers = 30\npolydispersity = 1.0\n[wave]\nduration = 1e-4\n" << extra;
  return file;
}

std::vector<double> sigma_zz(const fs::path& results) {
  H5::H5File f = h5::open_checked(results.string(), "granwave-results");
  return h5::read_doubles(f, "sigma_zz", results.string()).data;
}

}  // namespace

TEST(Cli, HelpListsTheCommands) {
  const Outcome o = run_granwave("--help");
  EXPECT_EQ(o.code, 0);
  for (const char* cmd : {"run", "relax", "config"}) EXPECT_NE(o.output.find(cmd), std::string::npos) << o.output;
  EXPECT_EQ(run_granwave("run --help").code, 0);
}

TEST(Cli, RunWritesResultsAndRelaxPlusRunFromThePackingGivesTheSameNumbers) {
  const fs::path dir = workdir();
  const fs::path config = small_case();
  const Outcome run = run_granwave("run " + config.string() + " --out " + (dir / "direct").string() + " --force --quiet");
  ASSERT_EQ(run.code, 0) << run.output;
  EXPECT_TRUE(fs::exists(dir / "direct" / "results.h5"));
  EXPECT_TRUE(fs::exists(dir / "direct" / "packing.h5"));

  const Outcome relax = run_granwave("relax " + config.string() + " --out " + (dir / "relaxed").string() + " --force --quiet");
  ASSERT_EQ(relax.code, 0) << relax.output;
  EXPECT_NE(relax.output.find("coordination number"), std::string::npos);
  const Outcome again = run_granwave("run " + config.string() + " --packing " + (dir / "relaxed" / "packing.h5").string() +
                                 " --out " + (dir / "from-packing").string() + " --force --quiet");
  ASSERT_EQ(again.code, 0) << again.output;
  EXPECT_EQ(sigma_zz(dir / "direct" / "results.h5"), sigma_zz(dir / "from-packing" / "results.h5"));
}

TEST(Cli, ExistingResultsAreNotOverwrittenWithoutForce) {
  const fs::path dir = workdir() / "kept";
  const fs::path config = small_case();
  ASSERT_EQ(run_granwave("run " + config.string() + " --out " + dir.string() + " --force --quiet").code, 0);
  const auto before = fs::last_write_time(dir / "results.h5");
  const Outcome o = run_granwave("run " + config.string() + " --out " + dir.string() + " --quiet");
  EXPECT_NE(o.code, 0);
  EXPECT_NE(o.output.find("--force"), std::string::npos) << o.output;
  EXPECT_EQ(fs::last_write_time(dir / "results.h5"), before);
}

TEST(Cli, BadConfigExitsNonZeroNamingTheKey) {
  const fs::path bad = workdir() / "bad.toml";
  std::ofstream(bad) << "[wave]\nvelocty = 1e-3\n";
  const Outcome o = run_granwave("run " + bad.string() + " --out " + (workdir() / "bad").string());
  EXPECT_EQ(o.code, 2);
  EXPECT_NE(o.output.find("wave.velocity"), std::string::npos) << o.output;
  EXPECT_FALSE(fs::exists(workdir() / "bad" / "results.h5"));
}

TEST(Cli, PackingOfAnotherCaseIsRefused) {
  const fs::path dir = workdir();
  ASSERT_EQ(run_granwave("relax " + small_case().string() + " --out " + (dir / "p").string() + " --force --quiet").code, 0);
  const Outcome o = run_granwave("run " + small_case("[contact]\nstiffness = 2e5\n").string() + " --packing " +
                             (dir / "p" / "packing.h5").string() + " --out " + (dir / "q").string() + " --force --quiet");
  EXPECT_EQ(o.code, 2);
  EXPECT_NE(o.output.find("stiffness"), std::string::npos) << o.output;
}

TEST(Cli, ResultsAreReadableWithH5py) {
  if (std::system("/usr/bin/python3 -c 'import h5py' > /dev/null 2>&1") != 0) GTEST_SKIP() << "no python3-h5py";
  const fs::path dir = workdir() / "h5py";
  ASSERT_EQ(run_granwave("run " + small_case().string() + " --out " + dir.string() + " --force --quiet").code, 0);
  const std::string script =
      "import h5py, sys\n"
      "f = h5py.File(sys.argv[1], 'r')\n"
      "nt, nl = f['sigma_zz'].shape\n"
      "assert f.attrs['format'] == 'granwave-results', f.attrs['format']\n"
      "assert nl == 30 and f['time'].shape == (nt,) and f['stress'].shape == (nt, nl, 3, 3)\n"
      "assert f['layer_z'].shape == (nl,) and f.attrs['sigma_zz0'] > 0\n"
      "assert 'polydispersity = 1.0' in f.attrs['config']\n"
      "s = f['sigma_zz'][:] / f.attrs['sigma_zz0']\n"
      "assert abs(s[0] - f['sigma_zz_scaled'][0]).max() < 1e-12\n";
  const fs::path py = dir / "check.py";
  std::ofstream(py) << script;
  EXPECT_EQ(std::system(("/usr/bin/python3 " + py.string() + " " + (dir / "results.h5").string()).c_str()), 0);
}

TEST(Cli, VtkFramesAndContactNetworkForParaView) {
  const fs::path dir = workdir() / "vtk-run";
  const fs::path config = small_case();
  const Outcome run = run_granwave("run " + config.string() + " --out " + dir.string() +
                                   " --force --quiet --vtk-times 0,5e-5 --vtk-every 5e-5 --vtk-contacts 0");
  ASSERT_EQ(run.code, 0) << run.output;
  for (const char* f : {"particles_0000.vtu", "particles_0001.vtu", "particles_0002.vtu", "particles.pvd", "contacts.vtu"})
    EXPECT_TRUE(fs::exists(dir / "vtk" / f)) << f;
  EXPECT_FALSE(fs::exists(dir / "vtk" / "particles_0003.vtu"));
  // a time outside the run is bad input, and nothing is written
  const Outcome late = run_granwave("run " + config.string() + " --out " + (workdir() / "vtk-late").string() +
                                    " --quiet --vtk-times 1");
  EXPECT_EQ(late.code, 2) << late.output;
  EXPECT_NE(late.output.find("--vtk-times"), std::string::npos) << late.output;
  EXPECT_FALSE(fs::exists(workdir() / "vtk-late" / "results.h5"));
}

TEST(Cli, TheCasesAnalysisSectionAndSetOverridesAreTheSettingsTheAnalysisRecords) {
  const fs::path dir = workdir() / "analysis-settings";
  const fs::path config = workdir() / "analysed.toml";
  std::ofstream(config) << "name = \"analysed\"\n[packing]\nlayers = 30\npolydispersity = 1.0\n[wave]\nduration = 3e-4\n"
                           "[analysis]\nreference_layer = 8\nfit_first_layer = 5\nfit_last_layer = 20\n";
  ASSERT_EQ(run_granwave("run " + config.string() + " --out " + dir.string() + " --force --quiet").code, 0);
  auto recorded = [&](const char* name) {
    H5::H5File f = h5::open_checked((dir / "analysis.h5").string(), "granwave-analysis");
    return h5::read_int_attribute(f.openGroup("settings"), name, "analysis.h5");
  };
  auto used = [&] {
    H5::H5File f = h5::open_checked((dir / "analysis.h5").string(), "granwave-analysis");
    return h5::read_int_attribute(f.openGroup("speed").openGroup("main_lobe"), "used", "analysis.h5");
  };
  const Outcome first = run_granwave("analyse " + dir.string() + " --force");
  ASSERT_EQ(first.code, 0) << first.output;
  EXPECT_EQ(recorded("reference_layer"), 8);
  EXPECT_EQ(recorded("lobe_fit_first"), 5);
  EXPECT_EQ(recorded("lobe_fit_last"), 21);  // one past the last layer
  EXPECT_EQ(used(), 16);
  EXPECT_NE(first.output.find("layers 5-20 from the source"), std::string::npos) << first.output;

  const Outcome narrower = run_granwave("analyse " + dir.string() + " --force --set fit_last_layer=15 --set analysis.gate_margin=1.2");
  ASSERT_EQ(narrower.code, 0) << narrower.output;
  EXPECT_EQ(recorded("lobe_fit_last"), 16);
  EXPECT_EQ(used(), 11);

  // a typo names the key and the fix, and leaves the analysis as it was
  std::ifstream before_in(dir / "analysis.h5", std::ios::binary);
  const std::string before((std::istreambuf_iterator<char>(before_in)), {});
  const Outcome typo = run_granwave("analyse " + dir.string() + " --force --set fit_lst_layer=12");
  EXPECT_EQ(typo.code, 2) << typo.output;
  EXPECT_NE(typo.output.find("analysis.fit_last_layer"), std::string::npos) << typo.output;
  const Outcome range = run_granwave("analyse " + dir.string() + " --force --set fit_last_layer=4");
  EXPECT_EQ(range.code, 2) << range.output;
  EXPECT_NE(range.output.find("fit_first_layer + 2"), std::string::npos) << range.output;
  std::ifstream after_in(dir / "analysis.h5", std::ios::binary);
  EXPECT_EQ(std::string((std::istreambuf_iterator<char>(after_in)), {}), before);
}

TEST(Cli, ASweepOfKickVelocitiesWithoutOpeningContactsGivesOneSpeedAndItsTableAndFigure) {
  // A linear-spring packing whose contacts all stay closed responds linearly: the signal scales
  // with v0, so the main lobe's speed is the same at every v0; at 10x more some contacts open.
  const fs::path dir = workdir() / "sweep";
  const fs::path config = workdir() / "sweep.toml";
  std::ofstream(config) << "name = \"sweep\"\n[packing]\nlayers = 30\npolydispersity = 1.0\n[wave]\nduration = 3e-4\n"
                           "[analysis]\nreference_layer = 8\nfit_first_layer = 5\nfit_last_layer = 20\n";
  const Outcome o = run_granwave("sweep " + config.string() + " --velocity 1e-5,1e-4,1e-1 --out " + dir.string() + " --force --quiet");
  ASSERT_EQ(o.code, 0) << o.output;
  for (const char* f : {"packing.h5", "sweep.csv", "sweep.md", "sweep.png", "v0-1e-05/results.h5", "v0-0.0001/analysis.h5",
                        "v0-0.1/analysis.h5"})
    EXPECT_TRUE(fs::exists(dir / f)) << f;
  std::ifstream csv(dir / "sweep.csv");
  std::string header, line;
  std::getline(csv, header);
  EXPECT_EQ(header.rfind("velocity,v_theory,v_relaxed,v_main_lobe,", 0), 0u) << header;
  std::vector<std::vector<double>> rows;
  while (std::getline(csv, line)) {
    std::vector<double> row;
    std::istringstream in(line);
    for (std::string cell; std::getline(in, cell, ',');) row.push_back(std::stod(cell));
    rows.push_back(row);
  }
  ASSERT_EQ(rows.size(), 3u);
  // columns: velocity 0, v_main_lobe 3, contact_ends 8, opened_max 9
  EXPECT_EQ(rows[0][9], 0.0);
  EXPECT_EQ(rows[1][9], 0.0);
  EXPECT_NEAR(rows[1][3], rows[0][3], 1e-6 * rows[0][3]);  // linear: the same speed
  EXPECT_GT(rows[2][9], 0.0);                              // 0.1 m/s opens contacts
  EXPECT_GT(rows[0][8], 0.0);
  // a bad list names the option
  const Outcome bad = run_granwave("sweep " + config.string() + " --velocity 1e-4,0 --out " + (workdir() / "sweep-bad").string());
  EXPECT_EQ(bad.code, 2) << bad.output;
  EXPECT_NE(bad.output.find("--velocity"), std::string::npos) << bad.output;
}
