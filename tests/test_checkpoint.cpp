// Checkpoint and resume: a run killed part-way (SIGKILL) or stopped (SIGTERM) and resumed gives
// the same results, bit for bit, as a run that was never interrupted.
#include <gtest/gtest.h>
#include <signal.h>
#include <fcntl.h>
#include <sys/wait.h>
#include <unistd.h>

#include <chrono>
#include <cstring>
#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <thread>

#include "granwave/core/error.hpp"
#include "granwave/io/hdf5_util.hpp"
#include "granwave/study/checkpoint.hpp"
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

namespace {

// A checkpoint of n particles with rotations and k springs with rolling histories, all values
// distinct and of full precision (no two arrays alike).
Checkpoint synthetic_checkpoint(std::size_t n, std::size_t k) {
  Checkpoint c;
  c.config_toml = "name = \"synthetic\"\n";
  c.packing_file = "packing.h5";
  c.step = 1234;
  double x = 0.1;
  auto next = [&] { return x = std::fmod(x * 3.7 + 0.3183098861837907, 1.0) - 0.5; };
  for (auto* v : {&c.position, &c.velocity, &c.angular_velocity, &c.force, &c.torque}) {
    v->resize(n);
    for (auto& e : *v) e = Vec3{next(), next(), next()};
  }
  for (std::size_t i = 0; i < k; ++i) {
    c.first.push_back(static_cast<std::uint32_t>(i / 3));
    c.second.push_back(static_cast<std::uint32_t>(i / 3 + 1 + i % 3));
    c.history.push_back(Vec3{next(), next(), next()});
    c.rolling_history.push_back(Vec3{next(), next(), next()});
  }
  c.recording.layers = 2;
  c.recording.time = {0.0, 1e-6};
  c.recording.stress.assign(2 * 2 * 9, 0.25);
  c.recording.layer_velocity.assign(2 * 2 * 3, -0.5);
  c.recording.layer_spin.assign(2 * 2 * 3, 0.125);
  c.recording.kinetic = {1.0, 2.0};
  c.recording.elastic = {3.0, 4.0};
  c.recording.contacts.assign(2 * 2, 12.0);
  return c;
}

bool same_bits(const std::vector<Vec3>& a, const std::vector<Vec3>& b) {
  return a.size() == b.size() && (a.empty() || std::memcmp(a.data(), b.data(), a.size() * sizeof(Vec3)) == 0);
}

}  // namespace

TEST(Checkpoint, ACheckpointFileGivesBackEveryArrayBitForBit) {
  // more springs than one chunk of the file holds (43,690 rows of 3 doubles): written in pieces
  const Checkpoint c = synthetic_checkpoint(20000, 100000);
  const fs::path p = workdir() / "synthetic.h5";
  save_checkpoint(p, c);
  const Checkpoint r = load_checkpoint(p);
  EXPECT_EQ(r.config_toml, c.config_toml);
  EXPECT_EQ(r.packing_file, c.packing_file);
  EXPECT_EQ(r.step, c.step);
  EXPECT_TRUE(same_bits(r.position, c.position));
  EXPECT_TRUE(same_bits(r.velocity, c.velocity));
  EXPECT_TRUE(same_bits(r.angular_velocity, c.angular_velocity));
  EXPECT_TRUE(same_bits(r.force, c.force));
  EXPECT_TRUE(same_bits(r.torque, c.torque));
  EXPECT_EQ(r.first, c.first);
  EXPECT_EQ(r.second, c.second);
  EXPECT_TRUE(same_bits(r.history, c.history));
  EXPECT_TRUE(same_bits(r.rolling_history, c.rolling_history));
  EXPECT_EQ(r.recording.stress, c.recording.stress);
  EXPECT_EQ(r.recording.layer_spin, c.recording.layer_spin);
  EXPECT_EQ(r.recording.contacts, c.recording.contacts);
}

TEST(Checkpoint, ACheckpointWhoseArraysDisagreeInLengthIsRefusedAsCorrupted) {
  // the velocities of one particle fewer than the positions, or the spring histories of one
  // spring fewer than the pairs, rewritten into a good checkpoint with its checksum made anew (as
  // a careless edit would): refused, naming the dataset
  for (const std::string what : {"velocity", "tangential/history"}) {
    const fs::path p = workdir() / "uneven.h5";
    save_checkpoint(p, synthetic_checkpoint(50, 30));
    {
      H5::H5File f(p.string(), H5F_ACC_RDWR);
      const auto slash = what.find('/');
      H5::Group g = slash == std::string::npos ? f.openGroup("/") : f.openGroup(what.substr(0, slash));
      const std::string name = slash == std::string::npos ? what : what.substr(slash + 1);
      std::vector<double> values = h5::read_doubles(g, name, p.string()).data;
      values.resize(values.size() - 3);
      g.unlink(name);
      h5::write(g, name, values, {values.size() / 3, 3});
      f.removeAttr("checksum");
      h5::write_checksum(f);
    }
    try {
      load_checkpoint(p);
      ADD_FAILURE() << what << " of the wrong length was read";
    } catch (const Error& e) {
      const std::string m = e.what();
      EXPECT_NE(m.find("'" + what + "' has the wrong size"), std::string::npos) << m;
      EXPECT_NE(m.find("corrupted"), std::string::npos) << m;
    }
  }
}
