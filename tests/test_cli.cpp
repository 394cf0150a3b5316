// The command line end to end: run, relax + run --packing, refusals; results readable by h5py.
#include <gtest/gtest.h>
#include <sys/wait.h>

#include <fmt/format.h>

#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <map>
#include <sstream>

#include "granwave/io/hdf5_util.hpp"
#include "test_process.hpp"

namespace fs = std::filesystem;
using namespace granwave;

namespace {

using Outcome = test::CliOutcome;

Outcome run_granwave(const std::string& args) {
  return test::run_granwave_shell(args, fs::temp_directory_path() / ("granwave-cli-" + std::to_string(::getpid()) + ".log"));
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
      "assert 'sigma_zz_scaled' not in f, 'a derived dataset, stored only on request'\n"
      "assert f['sigma_zz'].dims[0][0].name == '/time' and f['sigma_zz'].dims[1][0].name == '/layer_z'\n"
      "assert f['stress'].attrs['units'] == 'Pa' and f['sigma_zz'].attrs['long_name']\n"
      "assert (f['sigma_zz'][:] == f['stress'][:, :, 2, 2]).all()\n";
  const fs::path py = dir / "check.py";
  std::ofstream(py) << script;
  EXPECT_EQ(std::system(("/usr/bin/python3 " + py.string() + " " + (dir / "results.h5").string()).c_str()), 0);
}

TEST(Cli, TheDerivedDatasetsAreStoredWhenTheCaseAsksForThem) {
  if (std::system("/usr/bin/python3 -c 'import h5py' > /dev/null 2>&1") != 0) GTEST_SKIP() << "no python3-h5py";
  const fs::path dir = workdir() / "derived";
  const Outcome run = run_granwave("run " + small_case("[output]\nderived = \"all\"\n").string() + " --out " + dir.string() + " --force --quiet");
  ASSERT_EQ(run.code, 0) << run.output;
  const std::string script =
      "import h5py, sys\n"
      "f = h5py.File(sys.argv[1], 'r')\n"
      "s = f['sigma_zz'][:] / f.attrs['sigma_zz0']\n"
      "assert (s == f['sigma_zz_scaled'][:]).all()\n"
      "assert f['sigma_zz_scaled'].attrs['units'] == '1' and f['sigma_zz_scaled'].dims[0][0].name == '/time'\n";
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
  // a key of the run (not of [analysis]) would be taken and change nothing: refused, with the fix
  const Outcome run_key = run_granwave("analyse " + dir.string() + " --force --set contact.stiffness=2e5");
  EXPECT_EQ(run_key.code, 2) << run_key.output;
  EXPECT_NE(run_key.output.find("changes only [analysis] keys; to change [contact], edit the case and run it again"),
            std::string::npos) << run_key.output;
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

TEST(Cli, TheRelaxationSaysItsStepLimitIsABoundAndThenHowManyStepsItTook) {
  // (not a terminal: one line when the phase starts, one when it ends)
  const fs::path dir = workdir() / "relax-log";
  const Outcome o = run_granwave("relax " + small_case().string() + " --out " + dir.string() + " --force --threads 1");
  ASSERT_EQ(o.code, 0) << o.output;
  EXPECT_NE(o.output.find("relax small: started (at most 2000000 steps)"), std::string::npos) << o.output;
  EXPECT_EQ(o.output.find("started (2000000 steps)"), std::string::npos) << o.output;
  const auto end = o.output.find("relax small: converged after ");
  ASSERT_NE(end, std::string::npos) << o.output;
  const long steps = std::stol(o.output.substr(end + std::string("relax small: converged after ").size()));
  EXPECT_GT(steps, 0);
  EXPECT_LT(steps, 2000000);
}

namespace {

// A stand-in for python: prints `lines` lines on stdout, one on stderr, and exits with `code`.
fs::path fake_python(const std::string& name, int lines, int code) {
  const fs::path file = workdir() / name;
  std::ofstream(file) << "#!/bin/sh\ni=0\nwhile [ $i -lt " << lines << " ]; do i=$((i+1)); echo \"figure script line $i\"; done\n"
                      << "echo 'figure script to stderr' >&2\nexit " << code << "\n";
  fs::permissions(file, fs::perms::owner_all);
  return file;
}

std::size_t count(const std::string& text, const std::string& what) {
  std::size_t n = 0;
  for (auto at = text.find(what); at != std::string::npos; at = text.find(what, at + 1)) ++n;
  return n;
}

}  // namespace

TEST(Cli, AQuietSweepPrintsItsTableButNotTheFigureScriptsOutputUnlessTheScriptFails) {
  const fs::path config = workdir() / "quiet-sweep.toml";
  std::ofstream(config) << "name = \"quiet\"\n[packing]\nlayers = 30\npolydispersity = 1.0\n[wave]\nduration = 3e-4\n"
                           "[analysis]\nreference_layer = 8\nfit_first_layer = 5\nfit_last_layer = 20\n";
  const std::string sweep = "sweep " + config.string() + " --velocity 1e-4 --threads 1 --python ";
  const Outcome quiet = run_granwave(sweep + fake_python("talkative.sh", 20, 0).string() + " --out " +
                                     (workdir() / "quiet-sweep").string() + " --force --quiet");
  ASSERT_EQ(quiet.code, 0) << quiet.output;
  EXPECT_EQ(quiet.output.find("figure script line"), std::string::npos) << quiet.output;
  EXPECT_EQ(quiet.output.find("[granwave]"), std::string::npos) << quiet.output;  // no progress lines
  EXPECT_NE(quiet.output.find("figure script to stderr"), std::string::npos) << quiet.output;  // stderr is the user's
  EXPECT_NE(quiet.output.find("table -> "), std::string::npos) << quiet.output;
  // without --quiet the script's lines are shown as it prints them
  const Outcome loud = run_granwave(sweep + fake_python("talkative.sh", 20, 0).string() + " --out " +
                                    (workdir() / "loud-sweep").string() + " --force");
  ASSERT_EQ(loud.code, 0) << loud.output;
  EXPECT_EQ(count(loud.output, "figure script line"), 20u) << loud.output;
  // a script that fails: its lines are shown with the error, once
  const Outcome failed = run_granwave(sweep + fake_python("failing.sh", 20, 1).string() + " --out " +
                                      (workdir() / "failed-sweep").string() + " --force --quiet");
  EXPECT_EQ(failed.code, 2) << failed.output;
  EXPECT_EQ(count(failed.output, "figure script line"), 20u) << failed.output;
  EXPECT_NE(failed.output.find("the figure script failed (exit 1"), std::string::npos) << failed.output;
}

TEST(Cli, AQuietPaperPrintsItsTableAndNoLineOfTheFigureScripts) {
  const fs::path dir = workdir() / "quiet-paper";
  const fs::path script = workdir() / "figures.py";  // prints what figures.py prints, draws nothing
  std::ofstream(script) << "for i in range(20):\n    print(f'figure script line {i}')\n";
  const Outcome o = run_granwave("paper --seeds 1 --threads 1 --quiet --force --out " + dir.string() + " --figures-script " +
                                 script.string());
  ASSERT_EQ(o.code, 0) << o.output;
  EXPECT_EQ(o.output.find("figure script line"), std::string::npos) << o.output;
  EXPECT_EQ(o.output.find("[granwave]"), std::string::npos) << o.output;
  EXPECT_NE(o.output.find("| da/delta |"), std::string::npos) << o.output;
  EXPECT_NE(o.output.find("table -> "), std::string::npos) << o.output;
}

// A random packing's summary counts its spheres from packing.h5 (not nx ny layers, which are
// lengths in diameters there), and a box tiled 2 x 2 holds four times the spheres of one box.
// The same counts come from a folder with the packing and the results, and from one with the
// results alone (a run from --packing: its contact network's flags).
TEST(Cli, SummaryOfARandomPackingCountsItsSpheresAndItsCopies) {
  // "mobile particles (+ frozen)" of the summary of dir, after its packing line `head`
  auto summary_counts = [](const fs::path& dir, const std::string& head) -> std::pair<long, long> {
    const Outcome o = run_granwave("summary " + dir.string());
    EXPECT_EQ(o.code, 0) << o.output;
    const std::size_t at = o.output.find(head);
    long mobile = -1, frozen = -1;
    if (at == std::string::npos ||
        std::sscanf(o.output.c_str() + at + head.size(), "%ld mobile particles (+ %ld in the frozen slabs)", &mobile, &frozen) != 2)
      ADD_FAILURE() << dir << ": no counts after '" << head << "'\n" << o.output;
    return {mobile, frozen};
  };
  std::map<int, std::pair<long, long>> counted;  // copies -> mobile, frozen
  for (const int copies : {1, 2}) {
    const fs::path config = workdir() / fmt::format("summary-random-{}.toml", copies);
    std::ofstream(config) << "name = \"sand\"\n[packing]\nkind = \"random\"\nnx = 4\nny = 4\nlayers = 6\nradius_spread = 0.2\n"
                          << "target_pressure = 1e4\nseed = 5\ncopies = " << copies << "\n[wave]\nduration = 2e-5\n";
    const fs::path dir = workdir() / fmt::format("summary-random-{}", copies);
    ASSERT_EQ(run_granwave("relax " + config.string() + " --out " + dir.string() + " --force --quiet --threads 1").code, 0);
    const std::string head = copies > 1 ? "packing: random, 4 x 4 diameters x 6 slabs, tiled 2 x 2 across x and y: "
                                        : "packing: random, 4 x 4 diameters x 6 slabs: ";
    counted[copies] = summary_counts(dir, head);
    const auto [mobile, frozen] = counted[copies];
    H5::H5File p = h5::open_checked((dir / "packing.h5").string(), "granwave-packing");
    EXPECT_EQ(mobile + frozen, static_cast<long>(h5::read_doubles(p, "radius", "packing.h5").data.size()));
    EXPECT_GT(frozen, 0) << "frozen slabs at both ends";
    // the wave run beside its packing, and a run from --packing elsewhere (results.h5 alone)
    ASSERT_EQ(run_granwave("run " + config.string() + " --packing " + (dir / "packing.h5").string() + " --out " + dir.string() +
                           " --force --quiet --threads 1").code, 0);
    EXPECT_EQ(summary_counts(dir, head), counted[copies]) << "packing.h5 and results.h5";
    const fs::path alone = workdir() / fmt::format("summary-random-{}-results", copies);
    ASSERT_EQ(run_granwave("run " + config.string() + " --packing " + (dir / "packing.h5").string() + " --out " + alone.string() +
                           " --force --quiet --threads 1").code, 0);
    ASSERT_FALSE(fs::exists(alone / "packing.h5"));
    EXPECT_EQ(summary_counts(alone, head), counted[copies]) << "results.h5 alone";
  }
  EXPECT_EQ(counted[2].first, 4 * counted[1].first);
  EXPECT_EQ(counted[2].second, 4 * counted[1].second);
}

TEST(Cli, SummaryGivesACasesHeadlineNumbersAndSaysHowToGetTheSpeeds) {
  const fs::path config = workdir() / "summary.toml";
  std::ofstream(config) << "name = \"summed\"\n[packing]\nlayers = 30\npolydispersity = 1.0\n[wave]\nduration = 3e-4\n"
                           "[analysis]\nreference_layer = 8\nfit_first_layer = 5\nfit_last_layer = 20\n";
  const fs::path dir = workdir() / "summary";
  ASSERT_EQ(run_granwave("run " + config.string() + " --out " + dir.string() + " --force --quiet --threads 1").code, 0);
  const Outcome before = run_granwave("summary " + dir.string());
  ASSERT_EQ(before.code, 0) << before.output;
  for (const std::string& s : std::vector<std::string>{"case summed", "4 x 4 x 30 layers: 480 mobile particles (+ 32 in the frozen layers)", "da/delta = 1,",
                              "coordination number ", "sigma_zz0 = ", "FIRE steps", "3000 steps of 1e-07 s",
                              "run `granwave analyse " + dir.string() + "` for the speeds"})
    EXPECT_NE(before.output.find(s), std::string::npos) << s << "\n" << before.output;
  ASSERT_EQ(run_granwave("analyse " + dir.string()).code, 0);
  const Outcome after = run_granwave("summary " + dir.string());
  ASSERT_EQ(after.code, 0) << after.output;
  for (const char* s : {"affine v_p = ", "with the stress term (Born) ", "relaxed (non-affine) ", "layers 5-20 from the source",
                        "main lobe", "first peak (diagnostic)", "front", "10 % of the main lobe", " +- ", "layers not reached: ",
                        "attenuation: ", "contact ends opened"})
    EXPECT_NE(after.output.find(s), std::string::npos) << s << "\n" << after.output;
  EXPECT_EQ(after.output.find("granwave analyse"), std::string::npos) << after.output;
  // the speeds are the analysis's: the line of `granwave analyse` shows the same main lobe
  H5::H5File a = h5::open_checked((dir / "analysis.h5").string(), "granwave-analysis");
  const double lobe = h5::read_double_attribute(a.openGroup("speed").openGroup("main_lobe"), "speed", "analysis.h5");
  EXPECT_NE(after.output.find(fmt::format("{:.2f} +- ", lobe)), std::string::npos) << lobe << "\n" << after.output;
  // a packing alone (granwave relax): what it holds, and how to run the wave
  const fs::path relaxed = workdir() / "summary-relaxed";
  ASSERT_EQ(run_granwave("relax " + config.string() + " --out " + relaxed.string() + " --force --quiet --threads 1").code, 0);
  const Outcome packing = run_granwave("summary " + relaxed.string());
  ASSERT_EQ(packing.code, 0) << packing.output;
  EXPECT_NE(packing.output.find("480 mobile particles"), std::string::npos) << packing.output;
  EXPECT_NE(packing.output.find("no results.h5: run the wave with `granwave run CASE --packing "), std::string::npos) << packing.output;
  // a folder that is not there, or holds no case: named, with the fix
  const Outcome missing = run_granwave("summary " + (workdir() / "nothere").string());
  EXPECT_EQ(missing.code, 2) << missing.output;
  EXPECT_NE(missing.output.find("nothere: no such folder"), std::string::npos) << missing.output;
  fs::create_directories(workdir() / "empty");
  const Outcome empty = run_granwave("summary " + (workdir() / "empty").string());
  EXPECT_EQ(empty.code, 2) << empty.output;
  EXPECT_NE(empty.output.find("no results.h5 or packing.h5 there; run `granwave run CASE --out "), std::string::npos) << empty.output;
}

TEST(Cli, StudyPressureRefusesABadPressureListAndALatticeCaseNamingTheFix) {
  const Outcome none = run_granwave("study");
  EXPECT_EQ(none.code, 2) << none.output;  // `study` needs its study: pressure
  EXPECT_NE(none.output.find("pressure"), std::string::npos) << none.output;
  const fs::path out = workdir() / "pressure-bad";
  const Outcome negative = run_granwave("study pressure --pressures 1e5,-1e4 --out " + out.string());
  EXPECT_EQ(negative.code, 2) << negative.output;
  EXPECT_NE(negative.output.find("--pressures"), std::string::npos) << negative.output;
  EXPECT_FALSE(fs::exists(out));
  const Outcome lattice = run_granwave("study pressure --case " + small_case().string() + " --out " + out.string());
  EXPECT_EQ(lattice.code, 2) << lattice.output;
  EXPECT_NE(lattice.output.find("packing.kind = \"random\""), std::string::npos) << lattice.output;
  EXPECT_FALSE(fs::exists(out));
}
