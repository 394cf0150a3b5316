// granwave under mpirun: `granwave run` on 1, 2 and 3 ranks writes the same results.h5 as one
// process, bit for bit (lattices and random packings, with and without friction and rolling
// resistance), and VTK frames whose pieces hold the particles and contacts of the
// frames of one process, bit for bit; a checkpoint written by N ranks resumes on M ranks, still bit for bit;
// `granwave paper --seeds S` spread over ranks writes the same table; what is not decomposed is
// refused with its fix. Ranks beyond the cores: --oversubscribe.
#include <gtest/gtest.h>
#include <fcntl.h>
#include <signal.h>
#include <sys/wait.h>
#include <unistd.h>

#include <chrono>
#include <cstring>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <map>
#include <sstream>
#include <thread>

#include "granwave/io/hdf5_util.hpp"
#include "test_process.hpp"
#include "vtk_reader.hpp"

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
// The source driven by a Ricker wavelet (excite/source.hpp), damped: the driven velocities reach
// the ghosts of the next slab.
fs::path pulse_case() {
  return write_case("pulse", "[packing]\nlayers = 40\npolydispersity = 1.0\nseed = 5\n[contact]\ndamping = 0.05\n"
                             "[wave]\nduration = 3e-4\npulse = \"ricker\"\nfrequency = 1.5e4\n");
}

// A random packing (packing/random_packing.hpp), compressed to 10 kPa by every rank, cut into 12
// slabs whose centres spread over each slab.
fs::path random_case() {
  return write_case("random", "[packing]\nkind = \"random\"\nnx = 5\nny = 5\nlayers = 12\nradius_spread = 0.2\n"
                              "target_pressure = 1e4\nseed = 2\n[wave]\nduration = 2e-4\n");
}

// Friction and rolling resistance on the monodisperse lattice (at rest as built: the relaxation
// of a polydisperse one with friction costs minutes under the sanitizers), an S wave (the source
// slab moves along x): tangential and rolling springs, spins in the ghosts.
fs::path frictional_case() {
  return write_case("frictional", "[packing]\nlayers = 24\n[contact]\n"
                                  "tangential_stiffness = 5e4\nfriction = 0.3\nrolling_stiffness = 2e4\n"
                                  "rolling_friction = 0.1\n[wave]\nmode = \"s\"\nduration = 2e-4\n");
}
// A frictional random packing: Hertz + Mindlin with friction 0.5, compressed to 20 kPa by every
// rank, a P wave.
fs::path random_mindlin_case() {
  return write_case("random-mindlin", "[packing]\nkind = \"random\"\nnx = 5\nny = 5\nlayers = 12\nradius_spread = 0.2\n"
                                      "target_pressure = 2e4\nseed = 3\n[contact]\nmodel = \"hertz\"\n"
                                      "youngs_modulus = 4.2e9\npoisson_ratio = 0.25\ntangential = \"mindlin\"\n"
                                      "friction = 0.5\n[wave]\nduration = 2e-4\n");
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
  for (const char* path : {"time", "stress", "sigma_zz", "layer_velocity", "layer_z"})
    out[path] = h5::read_doubles(f, path, n).data;
  if (f.nameExists("layer_spin")) out["layer_spin"] = h5::read_doubles(f, "layer_spin", n).data;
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

namespace {

// A particle of a frame: its arrays' values, in one string of bytes for an exact comparison.
std::map<std::int64_t, std::string> particles_by_id(const std::vector<test::VtkFile>& pieces, std::size_t& points) {
  std::map<std::int64_t, std::string> out;
  points = 0;
  for (const auto& f : pieces) {
    const auto id = f.at("PointData/id").integers();
    points += id.size();
    for (std::size_t q = 0; q < id.size(); ++q) {
      std::string bytes;
      for (const auto& [key, a] : f.arrays) {
        if (a.section != "PointData" && a.section != "Points") continue;
        const std::size_t width = a.size_of_type() * a.components;
        bytes += key + ":";
        bytes.append(reinterpret_cast<const char*>(a.bytes.data()) + q * width, width);
      }
      out[id[q]] = bytes;
    }
  }
  return out;
}

// The contact lines of a frame by (id of i, id of j): the cell arrays' values and the end points.
std::map<std::pair<std::int64_t, std::int64_t>, std::string> contacts_by_pair(const std::vector<test::VtkFile>& pieces,
                                                                              std::size_t& lines) {
  std::map<std::pair<std::int64_t, std::int64_t>, std::string> out;
  lines = 0;
  for (const auto& f : pieces) {
    const auto particle = f.at("PointData/particle").integers();
    const auto conn = f.at("Cells/connectivity").integers();
    const auto xyz = f.at("Points/Points").doubles();
    for (std::size_t c = 0; 2 * c + 1 < conn.size(); ++c, ++lines) {
      const auto a = conn[2 * c], b = conn[2 * c + 1];
      std::string bytes(reinterpret_cast<const char*>(&xyz[3 * a]), 24);
      bytes.append(reinterpret_cast<const char*>(&xyz[3 * b]), 24);
      for (const auto& [key, arr] : f.arrays) {
        if (arr.section != "CellData") continue;
        const std::size_t width = arr.size_of_type() * arr.components;
        bytes += key + ":";
        bytes.append(reinterpret_cast<const char*>(arr.bytes.data()) + c * width, width);
      }
      out[{particle[a], particle[b]}] = bytes;
    }
  }
  return out;
}

// The files a frame is made of: the .vtu itself, or the pieces a .pvtu lists.
std::vector<test::VtkFile> frame_files(const fs::path& file) {
  const test::VtkFile f = test::read_vtk(file.string());
  if (f.sources.empty()) return {f};
  std::vector<test::VtkFile> pieces;
  for (const auto& s : f.sources) pieces.push_back(test::read_vtk((file.parent_path() / s).string()));
  return pieces;
}

}  // namespace


TEST_P(Ranks, RunWritesTheResultsOfOneProcessBitForBit) {
  const int ranks = GetParam();
  for (const fs::path& c : {small_case(), damped_case(), pulse_case(), random_case(), frictional_case(), random_mindlin_case()}) {
    const fs::path out = workdir() / (c.stem().string() + "-" + std::to_string(ranks) + "-ranks");
    fs::remove_all(out);
    const fs::path log = workdir() / "ranks.log";
    ASSERT_EQ(run(ranks, {"run", c.string(), "--out", out.string(), "--quiet"}, log), 0) << read_text(log);
    if (ranks > 1) EXPECT_NE(read_text(log).find(std::to_string(ranks) + " MPI ranks"), std::string::npos) << read_text(log);
    expect_identical(one_process(c), out / "results.h5");
  }
}

INSTANTIATE_TEST_SUITE_P(Mpi, Ranks, ::testing::Values(1, 2, 3));

// Stops a `ranks`-rank run of case c with SIGTERM (mpirun passes it on) after its second
// checkpoint, or, resume: continues it from its checkpoint, with `extra` arguments; returns
// the exit code.
namespace {
int interrupted(const fs::path& c, const fs::path& out, int ranks, bool resume, const std::vector<std::string>& extra) {
  std::vector<std::string> args = {"run", c.string(), "--out", out.string(), "--quiet", "--checkpoint-every", "5e-5"};
  args.insert(args.end(), extra.begin(), extra.end());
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
}
}  // namespace

// Stops a 2-rank run after its second checkpoint, resumes it on 3 ranks, then stops that again
// and finishes on one process without mpirun. Its VTK frames, written on 2, 3 and 1 ranks, all
// land in the folder, each with every particle once.
TEST(Mpi, CheckpointOfTwoRanksResumesOnThreeAndThenOnOneWithItsVtkFrames) {
  const fs::path c = write_case("long", "[packing]\nlayers = 200\npolydispersity = 1.0\n[wave]\nduration = 1.5e-3\n");
  const fs::path out = workdir() / "resumed";
  fs::remove_all(out);
  const std::vector<std::string> vtk = {"--vtk-every", "2.5e-4"};
  EXPECT_NE(interrupted(c, out, 2, false, vtk), 0);
  ASSERT_TRUE(fs::exists(out / ".granwave-partial" / "run" / "checkpoint.h5")) << read_text(workdir() / "interrupted.log");
  ASSERT_FALSE(fs::exists(out / "results.h5")) << "the run ended before it could be interrupted";
  EXPECT_NE(interrupted(c, out, 3, true, vtk), 0);
  ASSERT_TRUE(fs::exists(out / ".granwave-partial" / "run" / "checkpoint.h5")) << read_text(workdir() / "interrupted.log");
  const fs::path log = workdir() / "finish.log";
  ASSERT_EQ(run(0, {"run", c.string(), "--out", out.string(), "--quiet", "--resume", "--vtk-every", "2.5e-4"}, log), 0)
      << read_text(log);
  expect_identical(one_process(c), out / "results.h5");
  std::string left;  // what the staging folder still holds, if anything
  std::error_code ec;
  for (auto it = fs::recursive_directory_iterator(out / ".granwave-partial", ec); !ec && it != fs::recursive_directory_iterator();
       it.increment(ec))
    left += " " + fs::relative(it->path(), out, ec).string();
  EXPECT_FALSE(fs::exists(out / ".granwave-partial")) << "every frame and piece was moved into place; left:" << left;
  const std::string pvd = read_text(out / "vtk" / "particles.pvd");
  std::size_t frames = 0;
  for (std::size_t at = pvd.find("file=\""); at != std::string::npos; at = pvd.find("file=\"", at + 1), ++frames) {
    const std::string name = pvd.substr(at + 6, pvd.find('"', at + 6) - (at + 6));
    std::size_t points = 0;
    const auto particles = particles_by_id(frame_files(out / "vtk" / name), points);
    EXPECT_EQ(points, particles.size()) << name << ": a particle twice";
    EXPECT_EQ(particles.size(), 4u * 4u * 202u) << name;
  }
  EXPECT_EQ(frames, 7u) << pvd;  // 0, 2.5e-4, ..., 1.5e-3
}

// The same with friction and rolling resistance: the springs and spins of a checkpoint written
// by 2 ranks (gathered from them) go on, on 3 ranks and then on one process, bit for bit.
TEST(Mpi, FrictionalCheckpointOfTwoRanksResumesOnThreeAndThenOnOneWithItsSprings) {
  const fs::path c = write_case("long-frictional", "[packing]\nlayers = 60\n[contact]\n"
                                                   "tangential_stiffness = 5e4\nfriction = 0.3\nrolling_stiffness = 2e4\n"
                                                   "rolling_friction = 0.1\n[wave]\nmode = \"s\"\nduration = 6e-4\n");
  const fs::path out = workdir() / "resumed-frictional";
  fs::remove_all(out);
  EXPECT_NE(interrupted(c, out, 2, false, {}), 0);
  ASSERT_TRUE(fs::exists(out / ".granwave-partial" / "run" / "checkpoint.h5")) << read_text(workdir() / "interrupted.log");
  ASSERT_FALSE(fs::exists(out / "results.h5")) << "the run ended before it could be interrupted";
  EXPECT_NE(interrupted(c, out, 3, true, {}), 0);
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
  const fs::path periodic = write_case("periodic", "[packing]\nlayers = 40\nboundary_z = \"periodic\"\n[wave]\nduration = 1e-5\n");
  EXPECT_EQ(run(2, {"run", periodic.string(), "--out", (workdir() / "periodic").string(), "--quiet"}, log), 2);
  EXPECT_NE(read_text(log).find("run it on one rank"), std::string::npos) << read_text(log);
  const fs::path thin = write_case("thin", "[packing]\nlayers = 3\n[wave]\nduration = 1e-5\n");
  EXPECT_EQ(run(3, {"run", thin.string(), "--out", (workdir() / "thin").string(), "--quiet"}, log), 2);
  EXPECT_NE(read_text(log).find("use at most"), std::string::npos) << read_text(log);
}

// Each rank writes the piece of the particles it owns and of the contacts whose lower id it owns;
// together the pieces hold every particle once and every contact once, with the numbers of the
// frame one process writes, bit for bit (a damped law: the dashpot reads the ghosts' velocities).
TEST(Mpi, VtkPiecesOfTwoAndThreeRanksHoldEveryParticleAndContactOnceAsOneProcessWritesThem) {
  const std::vector<std::string> vtk = {"--vtk-times", "0,1e-4", "--vtk-contacts", "1e-4"};
  for (const fs::path& c : {small_case(), damped_case(), pulse_case(), random_case(), frictional_case()}) {
    std::map<int, fs::path> outs;
    for (int ranks : {0, 2, 3}) {
      const fs::path out = workdir() / (c.stem().string() + "-vtk-" + std::to_string(ranks));
      fs::remove_all(out);
      std::vector<std::string> args = {"run", c.string(), "--out", out.string(), "--quiet"};
      args.insert(args.end(), vtk.begin(), vtk.end());
      const fs::path log = workdir() / "vtk.log";
      ASSERT_EQ(run(ranks, args, log), 0) << read_text(log);
      outs[ranks] = out / "vtk";
    }
    const fs::path one = outs[0];
    ASSERT_TRUE(fs::exists(one / "particles_0001.vtu"));
    EXPECT_FALSE(fs::exists(one / "particles_0001.pvtu")) << "one process writes plain .vtu files";
    for (int ranks : {2, 3}) {
      const fs::path dir = outs[ranks];
      SCOPED_TRACE(c.stem().string() + ", " + std::to_string(ranks) + " ranks");
      EXPECT_FALSE(fs::exists(dir / "particles_0000.vtu"));
      EXPECT_FALSE(fs::exists(fs::path(dir).parent_path() / ".granwave-partial")) << "the pieces were all moved into place";
      for (const char* frame : {"particles_0000", "particles_0001"}) {
        const auto pieces = frame_files(dir / (std::string(frame) + ".pvtu"));
        ASSERT_EQ(pieces.size(), static_cast<std::size_t>(ranks)) << frame;
        std::size_t points = 0, reference_points = 0;
        const auto got = particles_by_id(pieces, points);
        const auto want = particles_by_id(frame_files(one / (std::string(frame) + ".vtu")), reference_points);
        EXPECT_EQ(points, reference_points) << frame << ": every particle once (no ghosts, no duplicates)";
        ASSERT_EQ(got.size(), want.size()) << frame;
        EXPECT_EQ(got.begin()->first, 0);
        EXPECT_EQ(got.rbegin()->first, static_cast<std::int64_t>(want.size()) - 1);
        std::size_t differing = 0;
        for (const auto& [id, bytes] : want) differing += !got.count(id) || got.at(id) != bytes;
        EXPECT_EQ(differing, 0u) << frame << ": particles whose position, velocity, stress, ... differ from one process's";
      }
      std::size_t lines = 0, reference_lines = 0;
      const auto got = contacts_by_pair(frame_files(dir / "contacts.pvtu"), lines);
      const auto want = contacts_by_pair(frame_files(one / "contacts.vtu"), reference_lines);
      EXPECT_EQ(lines, reference_lines) << "every contact once";
      ASSERT_EQ(got.size(), want.size());
      std::size_t differing = 0;
      for (const auto& [pair, bytes] : want) differing += !got.count(pair) || got.at(pair) != bytes;
      EXPECT_EQ(differing, 0u) << "contacts whose ends, force, overlap, ... differ from one process's";
      const std::string pvd = read_text(dir / "particles.pvd");
      EXPECT_NE(pvd.find("file=\"particles_0001.pvtu\""), std::string::npos) << pvd;
    }
  }
}

// A rank whose piece cannot be written (here rank 1's: a folder stands where its file goes) stops
// every rank, instead of leaving the others waiting for it, and the message names the piece.
TEST(Mpi, ARankThatCannotWriteItsVtkPieceStopsEveryRankWithThePiecesName) {
  const fs::path out = workdir() / "vtk-blocked";
  fs::remove_all(out);
  fs::create_directories(out / ".granwave-partial" / "run" / "vtk" / "particles_0000_r1.vtu" / "in-the-way");
  const fs::path log = workdir() / "vtk-blocked.log";
  EXPECT_EQ(run(2, {"run", small_case().string(), "--out", out.string(), "--quiet", "--vtk-times", "0"}, log), 2)
      << read_text(log);
  const std::string text = read_text(log);
  EXPECT_NE(text.find("particles_0000_r1.vtu"), std::string::npos) << text;
  EXPECT_NE(text.find("rank 1"), std::string::npos) << text;
  EXPECT_FALSE(fs::exists(out / "results.h5"));
  EXPECT_FALSE(fs::exists(out / "vtk" / "particles_0000.pvtu"));
}
