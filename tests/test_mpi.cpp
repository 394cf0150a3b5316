// granwave under mpirun: `granwave run` on 1, 2 and 3 ranks writes the same results.h5 as one
// process, bit for bit; a checkpoint written by N ranks resumes on M ranks, still bit for bit;
// `granwave paper --seeds S` spread over ranks writes the same table; what is not decomposed is
// refused with its fix. Ranks beyond the cores: --oversubscribe.
#include <gtest/gtest.h>
#include <fcntl.h>
#include <signal.h>
#include <sys/wait.h>
#include <unistd.h>

#include <chrono>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <map>
#include <sstream>
#include <thread>

#include "granwave/io/hdf5_util.hpp"
#include "test_process.hpp"

namespace fs = std::filesystem;
using namespace granwave;

namespace {

fs::path workdir() {
  const fs::path dir = fs::temp_directory_path() / ("granwave-mpi-" + std::to_string(::getpid()));
  fs::create_directories(dir);
  return dir;
}

fs::path write_case(const std::string& name, const std::string& body) {
  const fs::path file = workdir() / (name + ".toml");
  std::ofstream(file) << "name = \"" << name << "\"\n" << body;
  return file;
}

// 4 x 4 x 40, da = delta: relaxed (contacts open), 3,000 steps.
fs::path small_case() {
  return write_case("small", "[packing]\nlayers = 40\npolydispersity = 1.0\nseed = 5\n[wave]\nduration = 3e-4\n");
}
fs::path damped_case() {
  return write_case("damped", "[packing]\nlayers = 40\n[contact]\ndamping = 0.05\n[wave]\nduration = 3e-4\n");
}

using test::spawn;
using test::wait_for;

std::string read_text(const fs::path& f) {
  std::ifstream in(f);
  std::stringstream s;
  s << in.rdbuf();
  return s.str();
}

// granwave with these arguments, on `ranks` MPI ranks (0: one process, no mpirun).
std::vector<std::string> command(int ranks, std::vector<std::string> args) {
  std::vector<std::string> c;
  if (ranks > 0) c = {GRANWAVE_MPIRUN, "--oversubscribe", "-np", std::to_string(ranks)};
  c.push_back(GRANWAVE_BINARY);
  c.insert(c.end(), args.begin(), args.end());
  return c;
}

int run(int ranks, const std::vector<std::string>& args, const fs::path& log) {
  return wait_for(spawn(command(ranks, args), log));
}

// Every dataset of a results file, by path.
std::map<std::string, std::vector<double>> datasets(const fs::path& file) {
  H5::H5File f = h5::open_checked(file.string(), "granwave-results");
  std::map<std::string, std::vector<double>> out;
  const std::string n = file.string();
  for (const char* path : {"time", "stress", "sigma_zz", "sigma_zz_scaled", "layer_velocity", "layer_z"})
    out[path] = h5::read_doubles(f, path, n).data;
  for (const auto& [group, names] : std::vector<std::pair<std::string, std::vector<std::string>>>{
           {"energy", {"kinetic", "elastic"}}, {"equilibrium", {"stress", "layer_stress"}}, {"contacts", {"branch", "weight"}}}) {
    H5::Group g = f.openGroup(group);
    for (const auto& name : names) out[group + "/" + name] = h5::read_doubles(g, name, n).data;
  }
  return out;
}

void expect_identical(const fs::path& a, const fs::path& b) {
  const auto x = datasets(a), y = datasets(b);
  for (const auto& [name, values] : x) {
    ASSERT_EQ(values.size(), y.at(name).size()) << name;
    std::size_t differing = 0;
    for (std::size_t k = 0; k < values.size(); ++k) differing += values[k] != y.at(name)[k];
    EXPECT_EQ(differing, 0u) << name << ": values that differ between " << a << " and " << b;
  }
}

const fs::path& one_process(const fs::path& case_file) {
  static std::map<fs::path, fs::path> done;
  auto it = done.find(case_file);
  if (it != done.end()) return it->second;
  const fs::path out = workdir() / (case_file.stem().string() + "-one-process");
  fs::remove_all(out);
  EXPECT_EQ(run(0, {"run", case_file.string(), "--out", out.string(), "--quiet"}, workdir() / "one.log"), 0)
      << read_text(workdir() / "one.log");
  return done[case_file] = out / "results.h5";
}

class Ranks : public ::testing::TestWithParam<int> {};

}  // namespace

TEST_P(Ranks, RunWritesTheResultsOfOneProcessBitForBit) {
  const int ranks = GetParam();
  for (const fs::path& c : {small_case(), damped_case()}) {
    const fs::path out = workdir() / (c.stem().string() + "-" + std::to_string(ranks) + "-ranks");
    fs::remove_all(out);
    const fs::path log = workdir() / "ranks.log";
    ASSERT_EQ(run(ranks, {"run", c.string(), "--out", out.string(), "--quiet"}, log), 0) << read_text(log);
    if (ranks > 1) EXPECT_NE(read_text(log).find(std::to_string(ranks) + " MPI ranks"), std::string::npos) << read_text(log);
    expect_identical(one_process(c), out / "results.h5");
  }
}

INSTANTIATE_TEST_SUITE_P(Mpi, Ranks, ::testing::Values(1, 2, 3));

// Stops a 2-rank run with SIGTERM (mpirun passes it on) after its second checkpoint, resumes it
// on 3 ranks, then stops that again and finishes on one process without mpirun.
TEST(Mpi, CheckpointOfTwoRanksResumesOnThreeAndThenOnOne) {
  const fs::path c = write_case("long", "[packing]\nlayers = 200\npolydispersity = 1.0\n[wave]\nduration = 1.5e-3\n");
  const fs::path out = workdir() / "resumed";
  fs::remove_all(out);
  auto interrupted = [&](int ranks, bool resume) {
    std::vector<std::string> args = {"run", c.string(), "--out", out.string(), "--quiet", "--checkpoint-every", "5e-5"};
    if (resume) args.push_back("--resume");
    const fs::path checkpoint = out / ".granwave-partial" / "run" / "checkpoint.h5";
    std::error_code ec;
    const auto before = fs::exists(checkpoint, ec) ? fs::last_write_time(checkpoint, ec) : fs::file_time_type{};
    const pid_t pid = spawn(command(ranks, args), workdir() / "interrupted.log");
    int fresh = 0;
    fs::file_time_type last = before;
    const auto deadline = std::chrono::steady_clock::now() + std::chrono::seconds(120);
    while (fresh < 2 && std::chrono::steady_clock::now() < deadline && !fs::exists(out / "results.h5", ec)) {
      if (fs::exists(checkpoint, ec)) {
        const auto t = fs::last_write_time(checkpoint, ec);
        if (!ec && t != last) ++fresh, last = t;
      }
      std::this_thread::sleep_for(std::chrono::milliseconds(2));
    }
    ::kill(pid, SIGTERM);
    return wait_for(pid);
  };
  EXPECT_NE(interrupted(2, false), 0);
  ASSERT_TRUE(fs::exists(out / ".granwave-partial" / "run" / "checkpoint.h5")) << read_text(workdir() / "interrupted.log");
  ASSERT_FALSE(fs::exists(out / "results.h5")) << "the run ended before it could be interrupted";
  EXPECT_NE(interrupted(3, true), 0);
  ASSERT_TRUE(fs::exists(out / ".granwave-partial" / "run" / "checkpoint.h5")) << read_text(workdir() / "interrupted.log");
  const fs::path log = workdir() / "finish.log";
  ASSERT_EQ(run(0, {"run", c.string(), "--out", out.string(), "--quiet", "--resume"}, log), 0) << read_text(log);
  expect_identical(one_process(c), out / "results.h5");
}

TEST(Mpi, PaperOnTwoRanksWritesTheTableOfOneProcess) {
  const fs::path one = workdir() / "paper-one", two = workdir() / "paper-two";
  fs::remove_all(one), fs::remove_all(two);
  const fs::path log = workdir() / "paper.log";
  ASSERT_EQ(run(0, {"paper", "--seeds", "2", "--no-figures", "--quiet", "--out", one.string()}, log), 0) << read_text(log);
  ASSERT_EQ(run(2, {"paper", "--seeds", "2", "--no-figures", "--quiet", "--out", two.string()}, log), 0) << read_text(log);
  const std::string table = read_text(one / "table.md");
  EXPECT_NE(table.find("| 2.0 | 2 |"), std::string::npos) << table;  // two realisations of da = 2 delta
  EXPECT_EQ(read_text(two / "table.md"), table);
  for (const char* c : {"monodisperse/seed-1", "poly-delta/seed-2", "poly-2delta/seed-2"}) {
    EXPECT_TRUE(fs::exists(two / c / "analysis.h5")) << c;
  }
}

TEST(Mpi, WhatIsNotDecomposedIsRefusedWithItsFix) {
  const fs::path log = workdir() / "refused.log";
  const fs::path friction = write_case("friction", "[packing]\nlayers = 40\n[contact]\ntangential_stiffness = 5e4\nfriction = 0.3\n");
  EXPECT_EQ(run(2, {"run", friction.string(), "--out", (workdir() / "friction").string(), "--quiet"}, log), 2);
  EXPECT_NE(read_text(log).find("run it on one rank"), std::string::npos) << read_text(log);
  const fs::path thin = write_case("thin", "[packing]\nlayers = 3\n[wave]\nduration = 1e-5\n");
  EXPECT_EQ(run(3, {"run", thin.string(), "--out", (workdir() / "thin").string(), "--quiet"}, log), 2);
  EXPECT_NE(read_text(log).find("use at most"), std::string::npos) << read_text(log);
  EXPECT_EQ(run(2, {"run", small_case().string(), "--out", (workdir() / "vtk").string(), "--quiet", "--vtk-times", "0"}, log), 2);
  EXPECT_NE(read_text(log).find("single-process runs only"), std::string::npos) << read_text(log);
}
