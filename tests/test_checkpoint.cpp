// Checkpoint and resume: a run killed part-way (SIGKILL) or stopped (SIGTERM) and resumed gives
// the same results, bit for bit, as a run that was never interrupted.
#include <gtest/gtest.h>
#include <signal.h>
#include <fcntl.h>
#include <sys/wait.h>
#include <unistd.h>

#include <chrono>
#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <thread>

#include "granwave/io/hdf5_util.hpp"
#include "test_process.hpp"

namespace fs = std::filesystem;
using namespace granwave;

namespace {

fs::path workdir() {
  const fs::path dir = fs::temp_directory_path() / ("granwave-checkpoint-" + std::to_string(::getpid()));
  fs::create_directories(dir);
  return dir;
}

fs::path case_file() {
  const fs::path file = workdir() / "case.toml";
  std::ofstream(file) << "name = \"resume\"\n[packing]\nlayers = 200\npolydispersity = 1.0\n[wave]\nduration = 1.5e-3\n";
  return file;
}

// Where an interrupted run keeps its checkpoint (study/output_folder.hpp: the staging folder).
fs::path checkpoint_of(const fs::path& out) { return out / ".granwave-partial" / "run" / "checkpoint.h5"; }

// Every file under `dir` whose name marks a temporary (`NAME.tmp-PID`).
std::vector<fs::path> temporaries(const fs::path& dir) {
  std::vector<fs::path> found;
  std::error_code ec;
  for (auto it = fs::recursive_directory_iterator(dir, ec); !ec && it != fs::recursive_directory_iterator(); it.increment(ec))
    if (it->path().filename().string().find(".tmp-") != std::string::npos) found.push_back(it->path());
  return found;
}

using test::spawn;
using test::wait_for;

int run(const std::vector<std::string>& args) { return wait_for(spawn(args)); }

std::vector<std::string> run_args(const fs::path& out, std::vector<std::string> extra = {}) {
  std::vector<std::string> a = {GRANWAVE_BINARY, "run", case_file().string(), "--out", out.string(), "--quiet",
                                "--checkpoint-every", "5e-5"};
  a.insert(a.end(), extra.begin(), extra.end());
  return a;
}

// Starts a run, waits for its second checkpoint, then sends `signal`; returns the exit code.
int interrupt(const fs::path& out, int signal) {
  fs::remove_all(out);
  const pid_t pid = spawn(run_args(out));
  const fs::path checkpoint = checkpoint_of(out);
  const auto deadline = std::chrono::steady_clock::now() + std::chrono::seconds(120);
  fs::file_time_type first{};
  bool seen = false;
  while (std::chrono::steady_clock::now() < deadline) {
    std::error_code ec;
    if (fs::exists(checkpoint, ec)) {
      const auto t = fs::last_write_time(checkpoint, ec);
      if (!seen) {
        seen = true;
        first = t;
      } else if (t != first) {
        break;  // a second checkpoint has replaced the first
      }
    }
    if (fs::exists(out / "results.h5", ec)) break;
    std::this_thread::sleep_for(std::chrono::milliseconds(2));
  }
  ::kill(pid, signal);
  return wait_for(pid);
}

struct Datasets {
  std::vector<double> time, stress, velocity, kinetic, elastic;
};

Datasets read(const fs::path& results) {
  H5::H5File f = h5::open_checked(results.string(), "granwave-results");
  const std::string n = results.string();
  H5::Group e = f.openGroup("energy");
  return {h5::read_doubles(f, "time", n).data, h5::read_doubles(f, "stress", n).data,
          h5::read_doubles(f, "layer_velocity", n).data, h5::read_doubles(e, "kinetic", n).data,
          h5::read_doubles(e, "elastic", n).data};
}

void expect_identical(const Datasets& a, const Datasets& b) {
  EXPECT_EQ(a.time, b.time);
  EXPECT_EQ(a.stress, b.stress);
  EXPECT_EQ(a.velocity, b.velocity);
  EXPECT_EQ(a.kinetic, b.kinetic);
  EXPECT_EQ(a.elastic, b.elastic);
}

const Datasets& uninterrupted() {
  static const Datasets d = [] {
    const fs::path out = workdir() / "uninterrupted";
    fs::remove_all(out);
    EXPECT_EQ(run(run_args(out)), 0);
    EXPECT_FALSE(fs::exists(checkpoint_of(out)));  // removed once the results are complete
    return read(out / "results.h5");
  }();
  return d;
}

}  // namespace

TEST(Checkpoint, KilledRunResumedIsBitIdenticalToAnUninterruptedRun) {
  const Datasets& reference = uninterrupted();
  const fs::path out = workdir() / "killed";
  EXPECT_EQ(interrupt(out, SIGKILL), 128 + SIGKILL);
  ASSERT_TRUE(fs::exists(checkpoint_of(out))) << "the run ended before a checkpoint was written";
  ASSERT_FALSE(fs::exists(out / "results.h5")) << "the run finished before it was killed: make the case longer";
  for (const auto& entry : fs::directory_iterator(out))  // the kill left no half-written file in place
    EXPECT_EQ(entry.path().filename().string().find(".tmp-"), std::string::npos) << entry.path();
  ASSERT_EQ(run(run_args(out, {"--resume"})), 0);
  expect_identical(read(out / "results.h5"), reference);
  // the resumed run removed what the killed one left (temporaries, the staging folder)
  EXPECT_TRUE(temporaries(out).empty()) << temporaries(out).front();
  EXPECT_FALSE(fs::exists(out / ".granwave-partial"));
}

TEST(Checkpoint, SigtermWritesACheckpointAndExitsThenResumesIdentically) {
  const Datasets& reference = uninterrupted();
  const fs::path out = workdir() / "terminated";
  EXPECT_EQ(interrupt(out, SIGTERM), 130);
  ASSERT_TRUE(fs::exists(checkpoint_of(out)));
  ASSERT_EQ(run(run_args(out, {"--resume"})), 0);
  expect_identical(read(out / "results.h5"), reference);
}

TEST(Checkpoint, ResumeWithoutACheckpointIsRefused) {
  const fs::path out = workdir() / "nothing";
  fs::remove_all(out);
  EXPECT_EQ(run(run_args(out, {"--resume"})), 2);
}

#include "granwave/core/error.hpp"
#include "granwave/core/progress.hpp"
#include "granwave/io/config.hpp"
#include "granwave/study/case_setup.hpp"
#include "granwave/study/wave_experiment.hpp"

TEST(Checkpoint, BlowUpStopsAtOnceSayingWhenWhereAndWhyAndKeepsTheLastGoodCheckpoint) {
  // A time step far above the stability limit (validation refuses it in a case file; here the
  // study is called directly, as a library user could).
  Config config;
  config.name = "unstable";
  config.packing.layers = 20;
  config.wave.duration = 2e-3;
  config.wave.time_step = 1e-5;
  config.wave.sample_interval = 1e-5;
  config.wave.velocity = 1e-3;
  const fs::path dir = workdir() / "blow-up";
  fs::create_directories(dir);
  WaveOptions options;
  options.checkpoint = dir / "checkpoint.h5";
  options.checkpoint_every = 1;
  Progress quiet(true);
  try {
    run_wave(build_packing(config), config, quiet, options);
    FAIL() << "the unstable run did not stop";
  } catch (const InstabilityError& e) {
    const std::string m = e.what();
    EXPECT_NE(m.find("blew up at t = "), std::string::npos) << m;         // when
    EXPECT_NE(m.find("particle "), std::string::npos) << m;               // where
    EXPECT_NE(m.find("layer "), std::string::npos) << m;
    EXPECT_NE(m.find("wave.time_step"), std::string::npos) << m;          // likely cause and fix
  }
  // The checkpoint left is one that passed the energy check: finite everywhere.
  ASSERT_TRUE(fs::exists(options.checkpoint));
  H5::H5File f = h5::open_checked(options.checkpoint.string(), "granwave-checkpoint");
  for (double v : h5::read_doubles(f, "velocity", options.checkpoint.string()).data) ASSERT_TRUE(std::isfinite(v));
  H5::Group r = f.openGroup("recording");
  const auto kinetic = h5::read_doubles(r, "kinetic", options.checkpoint.string()).data;
  ASSERT_FALSE(kinetic.empty());
  for (double v : kinetic) ASSERT_TRUE(std::isfinite(v));
}
