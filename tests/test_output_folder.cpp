// No result is lost: the output folder of every command is locked, staged and committed whole
// (study/output_folder.hpp). Each test runs the real binary on a sandbox folder and checks exit
// codes, messages, and which files changed, byte for byte.
#include <gtest/gtest.h>

#include <algorithm>
#include <signal.h>
#include <sys/wait.h>
#include <unistd.h>

#include <H5Cpp.h>

#include <chrono>
#include <cmath>
#include <filesystem>
#include <fmt/format.h>
#include <fstream>
#include <iterator>
#include <map>
#include <sstream>
#include <string>
#include <thread>
#include <vector>

#include "granwave/io/hdf5_util.hpp"
#include "granwave/study/output_folder.hpp"
#include "test_files.hpp"
#include "test_process.hpp"

namespace fs = std::filesystem;
using namespace granwave;
using test::spawn;
using test::wait_for;

namespace {

using test::read_file;
using test::snapshot;
using test::write_file;

fs::path sandbox(const std::string& name) {
  const fs::path dir = fs::temp_directory_path() / fmt::format("granwave-output-folder-{}-{}", ::getpid(), name);
  fs::remove_all(dir);
  fs::create_directories(dir);
  return dir;
}

std::vector<std::string> temporaries(const fs::path& dir) {
  std::vector<std::string> found;
  for (const auto& [name, bytes] : snapshot(dir))
    if (name.find(".tmp-") != std::string::npos) found.push_back(name);
  return found;
}

struct Outcome {
  int code = -1;
  std::string log;
};

// granwave ARGS, run in `dir`, stdout and stderr to one log.
Outcome run_cli(const std::vector<std::string>& args, const fs::path& dir) {
  const fs::path log = dir.parent_path() / (dir.filename().string() + ".log");
  std::vector<std::string> argv = {"/bin/sh", "-c", "cd \"$0\" && exec \"$@\"", dir.string(), GRANWAVE_BINARY};
  argv.insert(argv.end(), args.begin(), args.end());
  Outcome o;
  o.code = wait_for(spawn(argv, log));
  o.log = read_file(log);
  return o;
}

pid_t start(const std::vector<std::string>& args, const fs::path& dir, const fs::path& log) {
  std::vector<std::string> argv = {"/bin/sh", "-c", "cd \"$0\" && exec \"$@\"", dir.string(), GRANWAVE_BINARY};
  argv.insert(argv.end(), args.begin(), args.end());
  return spawn(argv, log);
}

bool wait_until(const std::function<bool()>& done, int seconds = 120) {
  const auto deadline = std::chrono::steady_clock::now() + std::chrono::seconds(seconds);
  while (std::chrono::steady_clock::now() < deadline) {
    if (done()) return true;
    std::this_thread::sleep_for(std::chrono::milliseconds(2));
  }
  return false;
}

std::string name_attribute(const fs::path& h5) {
  H5::H5File f = h5::open_checked(h5.string(), "granwave-results");
  return h5::read_string_attribute(f, "name", h5.string());
}

// A PID that is certainly not alive: a child that has exited and been reaped.
pid_t dead_pid() {
  const pid_t pid = ::fork();
  if (pid == 0) ::_exit(0);
  ::waitpid(pid, nullptr, 0);
  return pid;
}

const char* kSmall = "name = \"small\"\n[packing]\nlayers = 30\n";
const char* kLong = "name = \"long\"\n[packing]\nlayers = 400\n";  // a few seconds
const char* kPoly = "name = \"poly\"\n[packing]\nlayers = 200\npolydispersity = 2.0\n";  // relaxes for seconds

}  // namespace

TEST(OutputFolder, ASecondCommandOnALockedFolderIsRefusedWithThePidAndTheFirstKeepsItsResults) {
  const fs::path s = sandbox("concurrent");
  write_file(s / "long.toml", kLong);
  write_file(s / "small.toml", kSmall);
  const pid_t first = start({"run", "long.toml", "--out", "same", "--quiet", "--threads", "1"}, s, s / "first.log");
  ASSERT_TRUE(wait_until([&] { return fs::exists(s / "same" / kLockFile); })) << read_file(s / "first.log");
  for (const auto& args : std::vector<std::vector<std::string>>{{"run", "small.toml", "--out", "same", "--quiet"},
                                                                {"run", "small.toml", "--out", "same", "--quiet", "--force"},
                                                                {"relax", "small.toml", "--out", "same", "--quiet"},
                                                                {"analyse", "same"}}) {
    const Outcome second = run_cli(args, s);
    if (args[0] == "analyse" && second.log.find("no results.h5") != std::string::npos) continue;  // not there yet
    EXPECT_EQ(second.code, 2) << second.log;
    EXPECT_NE(second.log.find(fmt::format("another granwave command is writing this folder (PID {}", first)), std::string::npos)
        << second.log;
    EXPECT_NE(second.log.find("use another --out"), std::string::npos) << second.log;
  }
  EXPECT_EQ(wait_for(first), 0) << read_file(s / "first.log");
  EXPECT_EQ(name_attribute(s / "same" / "results.h5"), "long");  // A's results, whole
  EXPECT_FALSE(fs::exists(s / "same" / kLockFile));              // released
  EXPECT_FALSE(fs::exists(s / "same" / kPartialFolder));
}

TEST(OutputFolder, TheLockOfAKilledCommandIsReleasedByTheKernel) {
  const fs::path s = sandbox("killed-lock");
  write_file(s / "long.toml", kLong);
  const pid_t first = start({"run", "long.toml", "--out", "out", "--quiet", "--threads", "1"}, s, s / "first.log");
  ASSERT_TRUE(wait_until([&] { return fs::exists(s / "out" / kLockFile); }));
  ::kill(first, SIGKILL);
  EXPECT_EQ(wait_for(first), 128 + SIGKILL);
  write_file(s / "small.toml", kSmall);
  const Outcome again = run_cli({"run", "small.toml", "--out", "out", "--quiet", "--force"}, s);
  EXPECT_EQ(again.code, 0) << again.log;
}

TEST(OutputFolder, TheInputCaseFileInTheOutputFolderIsNeverReplaced) {
  const fs::path s = sandbox("case-in-folder");
  const std::string commented = std::string("# my study, with comments\n") + kSmall;
  write_file(s / "study" / "case.toml", commented);
  const Outcome o = run_cli({"run", "study/case.toml", "--out", "study", "--quiet"}, s);
  ASSERT_EQ(o.code, 0) << o.log;
  EXPECT_EQ(read_file(s / "study" / "case.toml"), commented);
  const std::string resolved = read_file(s / "study" / kResolvedCaseFile);
  EXPECT_EQ(resolved.rfind(kResolvedCaseHeader, 0), 0u) << resolved;
  EXPECT_NE(resolved.find("[wave]"), std::string::npos) << resolved;
  // and with --force too
  const Outcome forced = run_cli({"run", "study/case.toml", "--out", "study", "--quiet", "--force"}, s);
  ASSERT_EQ(forced.code, 0) << forced.log;
  EXPECT_EQ(read_file(s / "study" / "case.toml"), commented);
}

TEST(OutputFolder, ARunFromAPackingLeavesTheFoldersOtherFilesAlone) {
  const fs::path s = sandbox("other-files");
  write_file(s / "small.toml", kSmall);
  ASSERT_EQ(run_cli({"relax", "small.toml", "--out", "p", "--quiet"}, s).code, 0);
  write_file(s / "out" / "checkpoint.h5", "the user's own checkpoint.h5");
  write_file(s / "out" / "notes.txt", "notes");
  const Outcome o = run_cli({"run", "small.toml", "--packing", "p/packing.h5", "--out", "out", "--quiet"}, s);
  ASSERT_EQ(o.code, 0) << o.log;
  EXPECT_EQ(read_file(s / "out" / "checkpoint.h5"), "the user's own checkpoint.h5");
  EXPECT_EQ(read_file(s / "out" / "notes.txt"), "notes");
  const Outcome forced = run_cli({"run", "small.toml", "--packing", "p/packing.h5", "--out", "out", "--quiet", "--force"}, s);
  ASSERT_EQ(forced.code, 0) << forced.log;
  EXPECT_EQ(read_file(s / "out" / "checkpoint.h5"), "the user's own checkpoint.h5");
  EXPECT_EQ(read_file(s / "out" / "notes.txt"), "notes");
}

TEST(OutputFolder, VtkFramesAlreadyThereAreNotOverwrittenWithoutForceAndForeignOnesNotEvenWithIt) {
  const fs::path s = sandbox("vtk");
  write_file(s / "small.toml", kSmall);
  write_file(s / "out" / "vtk" / "particles_0000.vtu", "someone else's frame");
  write_file(s / "out" / "vtk" / "particles.pvd", "someone else's series");
  const auto before = snapshot(s / "out");
  const Outcome plain = run_cli({"run", "small.toml", "--out", "out", "--quiet", "--vtk-times", "0"}, s);
  EXPECT_EQ(plain.code, 2) << plain.log;
  EXPECT_NE(plain.log.find("already holds vtk/particles_0000.vtu"), std::string::npos) << plain.log;
  EXPECT_EQ(snapshot(s / "out"), before);
  const Outcome forced = run_cli({"run", "small.toml", "--out", "out", "--quiet", "--vtk-times", "0", "--force"}, s);
  EXPECT_EQ(forced.code, 2) << forced.log;
  EXPECT_NE(forced.log.find("is not a file granwave wrote"), std::string::npos) << forced.log;
  EXPECT_NE(forced.log.find("--force replaces only granwave's own files"), std::string::npos) << forced.log;
  EXPECT_EQ(snapshot(s / "out"), before);
  // granwave's own frames are replaced by --force
  fs::remove_all(s / "out");
  ASSERT_EQ(run_cli({"run", "small.toml", "--out", "out", "--quiet", "--vtk-times", "0"}, s).code, 0);
  EXPECT_TRUE(fs::exists(s / "out" / "vtk" / "particles_0000.vtu"));
  EXPECT_EQ(run_cli({"run", "small.toml", "--out", "out", "--quiet", "--vtk-times", "0", "--force"}, s).code, 0);
}

TEST(OutputFolder, ForceReplacesOnlyGranwavesOwnFilesAndRemovesTheStaleAnalysis) {
  const fs::path s = sandbox("force");
  write_file(s / "small.toml", kSmall);
  // a file of the right name that granwave did not write: refused, untouched
  write_file(s / "foreign" / "results.h5", "not granwave's");
  const Outcome foreign = run_cli({"run", "small.toml", "--out", "foreign", "--quiet", "--force"}, s);
  EXPECT_EQ(foreign.code, 2) << foreign.log;
  EXPECT_NE(foreign.log.find("foreign/results.h5 is not a file granwave wrote"), std::string::npos) << foreign.log;
  EXPECT_EQ(read_file(s / "foreign" / "results.h5"), "not granwave's");
  // a granwave file of another format under that name: not ours either
  ASSERT_EQ(run_cli({"relax", "small.toml", "--out", "p", "--quiet"}, s).code, 0);
  fs::create_directories(s / "other");
  fs::copy_file(s / "p" / "packing.h5", s / "other" / "results.h5");
  EXPECT_EQ(run_cli({"run", "small.toml", "--out", "other", "--quiet", "--force"}, s).code, 2);
  // our own: replaced, and the analysis of the replaced results goes with them
  ASSERT_EQ(run_cli({"run", "small.toml", "--out", "out", "--quiet"}, s).code, 0);
  ASSERT_EQ(run_cli({"analyse", "out"}, s).code, 0);
  write_file(s / "out" / "notes.txt", "notes");
  const Outcome forced = run_cli({"run", "small.toml", "--out", "out", "--quiet", "--force"}, s);
  ASSERT_EQ(forced.code, 0) << forced.log;
  EXPECT_FALSE(fs::exists(s / "out" / "analysis.h5")) << "a stale analysis was left beside new results";
  EXPECT_EQ(read_file(s / "out" / "notes.txt"), "notes");
  EXPECT_TRUE(temporaries(s).empty());
}

TEST(OutputFolder, TheAnalysisRecordsTheChecksumOfTheResultsItAnalysed) {
  const fs::path s = sandbox("analysis-checksum");
  write_file(s / "small.toml", kSmall);
  ASSERT_EQ(run_cli({"run", "small.toml", "--out", "out", "--quiet"}, s).code, 0);
  ASSERT_EQ(run_cli({"analyse", "out"}, s).code, 0);
  H5::H5File r = h5::open_checked((s / "out" / "results.h5").string(), "granwave-results");
  H5::H5File a = h5::open_checked((s / "out" / "analysis.h5").string(), "granwave-analysis");
  const std::string checksum = h5::read_string_attribute(r, "checksum", "results");
  EXPECT_FALSE(checksum.empty());
  EXPECT_EQ(h5::read_string_attribute(a, "results_checksum", "analysis"), checksum);
}

TEST(OutputFolder, TemporariesOfDeadProcessesAreRemovedAndThoseOfLiveOnesKept) {
  const fs::path s = sandbox("temporaries");
  write_file(s / "small.toml", kSmall);
  const std::string dead = fmt::format("results.h5.tmp-{}", dead_pid());
  const std::string live = fmt::format("results.h5.tmp-{}", ::getpid());  // this test is alive
  write_file(s / "out" / dead, "half a file of a killed run");
  write_file(s / "out" / live, "a file being written");
  write_file(s / "out" / kPartialFolder / "run" / ("checkpoint.h5.tmp-" + std::to_string(dead_pid())), "half");
  const Outcome o = run_cli({"run", "small.toml", "--out", "out", "--quiet"}, s);
  ASSERT_EQ(o.code, 0) << o.log;
  EXPECT_FALSE(fs::exists(s / "out" / dead));
  EXPECT_TRUE(fs::exists(s / "out" / live));
  EXPECT_FALSE(fs::exists(s / "out" / kPartialFolder));
}

// A writer killed mid-file whose parent has not reaped it yet (an MPI rank killed by its
// launcher, under an init that does not reap) is a zombie: dead, though kill(pid, 0) succeeds.
// Its temporary is removed like a dead one's.
TEST(OutputFolder, TheTemporaryOfAKilledWriterNotYetReapedIsRemoved) {
  const fs::path s = sandbox("zombie");
  write_file(s / "small.toml", kSmall);
  const pid_t zombie = ::fork();
  if (zombie == 0) ::_exit(0);
  const auto zombie_state = [&] {
    std::ifstream in(fmt::format("/proc/{}/stat", zombie));
    std::string stat((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
    const std::size_t close = stat.rfind(')');
    return close != std::string::npos && close + 2 < stat.size() && stat[close + 2] == 'Z';
  };
  for (int i = 0; i < 2000 && !zombie_state(); ++i) std::this_thread::sleep_for(std::chrono::milliseconds(1));
  ASSERT_TRUE(zombie_state()) << "the child did not become a zombie";
  ASSERT_EQ(::kill(zombie, 0), 0) << "a zombie still answers kill(pid, 0)";
  const std::string name = fmt::format("particles_0003_r2.vtu.tmp-{}", zombie);
  write_file(s / "out" / kPartialFolder / "run" / "vtk" / name, "half a piece");
  const Outcome o = run_cli({"run", "small.toml", "--out", "out", "--quiet"}, s);
  ::waitpid(zombie, nullptr, 0);
  ASSERT_EQ(o.code, 0) << o.log;
  EXPECT_FALSE(fs::exists(s / "out" / kPartialFolder)) << "the zombie's temporary is kept";
}

// A writer still alive when a command starts, dead before it ends (a killed rank still dying):
// its temporary is kept at the start and removed when the command commits its outputs.
TEST(OutputFolder, TheTemporaryOfAWriterThatDiesDuringTheCommandIsRemovedAtItsEnd) {
  const fs::path s = sandbox("dies-during");
  write_file(s / "long.toml", kLong);
  const pid_t writer = ::fork();
  if (writer == 0) {
    ::pause();  // alive until killed
    ::_exit(0);
  }
  const fs::path temporary = s / "out" / kPartialFolder / "run" / fmt::format("results.h5.tmp-{}", writer);
  write_file(temporary, "half a file");
  const pid_t pid = start({"run", "long.toml", "--out", "out", "--quiet", "--threads", "1"}, s, s / "run.log");
  // past the start: its first checkpoint is written, and the live writer's temporary was kept
  const bool started = wait_until([&] { return fs::exists(s / "out" / kPartialFolder / "run" / "checkpoint.h5"); });
  const bool kept = fs::exists(temporary);
  ::kill(writer, SIGKILL);
  ::waitpid(writer, nullptr, 0);
  ASSERT_TRUE(started) << read_file(s / "run.log");
  EXPECT_TRUE(kept) << "a live writer's temporary is not removed";
  ASSERT_EQ(wait_for(pid), 0) << read_file(s / "run.log");
  EXPECT_FALSE(fs::exists(s / "out" / kPartialFolder)) << "the dead writer's temporary is kept";
}

TEST(OutputFolder, AnInterruptedRunIsNotDiscardedWithoutForce) {
  const fs::path s = sandbox("interrupted");
  write_file(s / "long.toml", kLong);
  const fs::path checkpoint = s / "out" / kPartialFolder / "run" / "checkpoint.h5";
  const pid_t pid = start({"run", "long.toml", "--out", "out", "--quiet", "--threads", "1", "--checkpoint-every", "2e-4"}, s,
                          s / "run.log");
  ASSERT_TRUE(wait_until([&] { return fs::exists(checkpoint); })) << read_file(s / "run.log");
  ::kill(pid, SIGINT);
  ASSERT_EQ(wait_for(pid), 130) << read_file(s / "run.log");
  EXPECT_NE(read_file(s / "run.log").find("continue with the same command and --resume"), std::string::npos);
  const auto before = snapshot(s / "out");
  const Outcome again = run_cli({"run", "long.toml", "--out", "out", "--quiet"}, s);
  EXPECT_EQ(again.code, 2) << again.log;
  EXPECT_NE(again.log.find("holds an interrupted run"), std::string::npos) << again.log;
  EXPECT_NE(again.log.find("--resume"), std::string::npos) << again.log;
  EXPECT_EQ(snapshot(s / "out"), before);
  write_file(s / "small.toml", kSmall);  // another case: --force discards the interrupted run
  const Outcome forced = run_cli({"run", "small.toml", "--out", "out", "--quiet", "--force"}, s);
  EXPECT_EQ(forced.code, 0) << forced.log;
  EXPECT_FALSE(fs::exists(s / "out" / kPartialFolder));
}

// SIGINT and SIGTERM at every phase: exit 130 and a line that says what stopped; the folder keeps
// exactly what it had (or, for a wave run, gains only the interrupted run's checkpoint).
TEST(OutputFolder, ASignalDuringTheRelaxationLeavesTheFolderAsItWas) {
  const fs::path s = sandbox("signal-relax");
  write_file(s / "poly.toml", kPoly);
  for (const char* command : {"relax", "run"}) {
    for (int signal : {SIGINT, SIGTERM}) {
      const pid_t pid = start({command, "poly.toml", "--out", "out", "--threads", "1"}, s, s / "relax.log");
      ASSERT_TRUE(wait_until([&] { return read_file(s / "relax.log").find("relax poly: started") != std::string::npos; }));
      std::this_thread::sleep_for(std::chrono::milliseconds(200));
      ::kill(pid, signal);
      const int code = wait_for(pid);
      const std::string log = read_file(s / "relax.log");
      ASSERT_EQ(code, 130) << command << "\n" << log;
      EXPECT_NE(log.find("during the relaxation of 'poly'"), std::string::npos) << log;
      EXPECT_FALSE(fs::exists(s / "out")) << command << ": the folder it created is removed again";
    }
  }
}

TEST(OutputFolder, ASignalDuringTheAnalysisLeavesNoAnalysisAndNoTemporary) {
  const fs::path s = sandbox("signal-analyse");
  write_file(s / "case.toml", "name = \"a\"\n[packing]\nlayers = 300\n");
  ASSERT_EQ(run_cli({"run", "case.toml", "--out", "out", "--quiet"}, s).code, 0);
  const auto before = snapshot(s / "out");
  int stopped = 0;
  for (int delay_ms : {30, 120, 250, 400}) {  // wherever the signal falls
    const pid_t pid = start({"analyse", "out"}, s, s / "analyse.log");
    std::this_thread::sleep_for(std::chrono::milliseconds(delay_ms));
    ::kill(pid, SIGINT);
    const int code = wait_for(pid);
    const std::string log = read_file(s / "analyse.log");
    ASSERT_TRUE(code == 0 || code == 130) << code << "\n" << log;
    EXPECT_TRUE(temporaries(s / "out").empty()) << log;
    if (code == 130) {
      ++stopped;
      EXPECT_EQ(snapshot(s / "out"), before) << log;
    } else {
      fs::remove(s / "out" / "analysis.h5");
    }
  }
  EXPECT_GT(stopped, 0) << "no signal fell inside an analysis";
}

TEST(OutputFolder, AnInterruptedPaperResumesToTheTableOfAnUninterruptedOne) {
  const fs::path s = sandbox("paper");
  ASSERT_EQ(run_cli({"paper", "--seeds", "2", "--out", "whole", "--no-figures", "--quiet", "--threads", "1"}, s).code, 0);
  const pid_t pid = start({"paper", "--seeds", "2", "--out", "cut", "--no-figures", "--quiet", "--threads", "1"}, s, s / "cut.log");
  ASSERT_TRUE(wait_until([&] { return fs::exists(s / "cut" / "poly-half-delta" / "seed-1" / "analysis.h5"); }, 300));
  ::kill(pid, SIGINT);
  ASSERT_EQ(wait_for(pid), 130) << read_file(s / "cut.log");
  const std::string log = read_file(s / "cut.log");
  EXPECT_NE(log.find("granwave paper --out cut --resume"), std::string::npos) << log;
  EXPECT_FALSE(fs::exists(s / "cut" / "table.md"));
  const auto kept = read_file(s / "cut" / "monodisperse" / "seed-1" / "results.h5");
  // a plain re-run refuses, and names --resume
  const Outcome plain = run_cli({"paper", "--seeds", "2", "--out", "cut", "--no-figures", "--quiet"}, s);
  EXPECT_EQ(plain.code, 2) << plain.log;
  EXPECT_NE(plain.log.find("--resume"), std::string::npos) << plain.log;
  const Outcome resumed = run_cli({"paper", "--seeds", "2", "--out", "cut", "--no-figures", "--quiet", "--resume", "--threads", "1"}, s);
  ASSERT_EQ(resumed.code, 0) << resumed.log;
  EXPECT_EQ(read_file(s / "cut" / "monodisperse" / "seed-1" / "results.h5"), kept);  // kept, not run again
  EXPECT_EQ(read_file(s / "cut" / "table.md"), read_file(s / "whole" / "table.md"));
  auto without_seconds = [](const std::string& csv) {  // the last column times the invocation
    std::string out;
    std::istringstream in(csv);
    for (std::string line; std::getline(in, line);) out += line.substr(0, line.rfind(',')) + "\n";
    return out;
  };
  EXPECT_EQ(without_seconds(read_file(s / "cut" / "table.csv")), without_seconds(read_file(s / "whole" / "table.csv")));
  EXPECT_TRUE(temporaries(s).empty());

  // The table of this 2-seed study: its columns, one realisation of the monodisperse packing and
  // two of each polydisperse one, and standard errors that are the standard deviations / sqrt(2).
  std::istringstream csv(read_file(s / "whole" / "table.csv"));
  std::string header;
  std::getline(csv, header);
  std::vector<std::string> names;
  for (std::istringstream h(header); std::getline(h, names.emplace_back(), ',');) {}
  names.pop_back();
  for (const char* column : {"case", "da_over_delta", "realisations", "coordination_mean", "coordination_std", "v_theory_mean",
                             "v_theory_std", "v_main_lobe_mean", "v_main_lobe_std", "v_main_lobe_sem", "v_front_mean",
                             "v_front_std", "v_threshold_mean", "v_threshold_std", "fit_first_layer", "fit_last_layer",
                             "seconds"})
    EXPECT_NE(std::find(names.begin(), names.end(), column), names.end()) << "table.csv has no column " << column;
  auto at = [&](const std::vector<std::string>& row, const std::string& column) {
    return row.at(static_cast<std::size_t>(std::find(names.begin(), names.end(), column) - names.begin()));
  };
  int rows = 0;
  for (std::string line; std::getline(csv, line); ++rows) {
    std::vector<std::string> row;
    for (std::istringstream l(line); std::getline(l, row.emplace_back(), ',');) {}
    row.pop_back();
    ASSERT_EQ(row.size(), names.size()) << line;
    const int realisations = std::stoi(at(row, "realisations"));
    EXPECT_EQ(realisations, std::stod(at(row, "da_over_delta")) > 0.0 ? 2 : 1) << line;
    EXPECT_EQ(at(row, "fit_first_layer"), "50");
    EXPECT_EQ(at(row, "fit_last_layer"), "150");
    for (const std::string v : {"v_main_lobe", "v_front", "v_threshold"}) {
      const double mean = std::stod(at(row, v + "_mean")), std = std::stod(at(row, v + "_std")),
                   sem = std::stod(at(row, v + "_sem"));
      EXPECT_GT(mean, 150.0) << v << ": " << line;
      EXPECT_LT(mean, 230.0) << v << ": " << line;
      EXPECT_NEAR(sem, std / std::sqrt(static_cast<double>(realisations)), 2e-6) << v << ": " << line;
      if (realisations > 1) EXPECT_GT(std, 0.0) << v << ": " << line;  // two seeds, two packings
    }
  }
  EXPECT_EQ(rows, 4);
}
