// Packing and results files: round trips, and refusal of files that are not ours.
#include <gtest/gtest.h>

#include <H5Cpp.h>

#include <filesystem>
#include <fstream>

#include "granwave/core/error.hpp"
#include "granwave/io/atomic_file.hpp"
#include "granwave/io/hdf5_util.hpp"
#include "granwave/packing/packing_file.hpp"
#include "granwave/study/relax_case.hpp"
#include "test_support.hpp"

using namespace granwave;
namespace fs = std::filesystem;

namespace {

fs::path scratch(const std::string& name) {
  const fs::path dir = fs::temp_directory_path() / ("granwave-test-io-" + std::to_string(::getpid()));
  fs::create_directories(dir);
  return dir / name;
}

std::string error_loading(const fs::path& p) {
  try {
    load_packing(p);
  } catch (const Error& e) {
    return e.what();
  }
  return "";
}

}  // namespace

TEST(PackingFile, RoundTripKeepsEveryBit) {
  Progress quiet(true);
  const RelaxedCase relaxed = relax_case(test::small_case(10, 1.0), quiet);
  const fs::path file = scratch("packing.h5");
  save_packing(file, relaxed.packing, relaxed.info);
  PackingInfo info;
  const Packing back = load_packing(file, &info);
  ASSERT_EQ(back.particles.size(), relaxed.packing.particles.size());
  for (std::size_t p = 0; p < back.particles.size(); ++p) {
    EXPECT_EQ(back.particles.position[p].x, relaxed.packing.particles.position[p].x);
    EXPECT_EQ(back.particles.position[p].z, relaxed.packing.particles.position[p].z);
    EXPECT_EQ(back.particles.mass[p], relaxed.packing.particles.mass[p]);
  }
  EXPECT_EQ(back.particles.radius, relaxed.packing.particles.radius);
  EXPECT_EQ(back.particles.layer, relaxed.packing.particles.layer);
  EXPECT_EQ(back.particles.frozen, relaxed.packing.particles.frozen);
  EXPECT_EQ(back.layers, relaxed.packing.layers);
  EXPECT_EQ(info.config_toml, relaxed.info.config_toml);
  EXPECT_TRUE(info.relaxed);
  EXPECT_EQ(info.coordination_number, relaxed.info.coordination_number);
  // no temporary file left behind
  for (const auto& entry : fs::directory_iterator(file.parent_path()))
    EXPECT_EQ(entry.path().string().find(".tmp-"), std::string::npos) << entry.path();
}

TEST(PackingFile, FilesThatAreNotOursAreRefusedClearly) {
  const fs::path text = scratch("notes.h5");
  std::ofstream(text) << "this is not HDF5\n";
  EXPECT_NE(error_loading(text).find("not an HDF5 file"), std::string::npos) << error_loading(text);

  const fs::path foreign = scratch("foreign.h5");
  { H5::H5File f(foreign.string(), H5F_ACC_TRUNC); }
  EXPECT_NE(error_loading(foreign).find("another program"), std::string::npos) << error_loading(foreign);

  const fs::path future = scratch("future.h5");
  {
    H5::H5File f(future.string(), H5F_ACC_TRUNC);
    h5::attribute(f, "format", std::string("granwave-packing"));
    h5::attribute(f, "format_version", std::int64_t{99});
  }
  EXPECT_NE(error_loading(future).find("format version 99"), std::string::npos) << error_loading(future);

  // a good file cut in half
  Progress quiet(true);
  const RelaxedCase relaxed = relax_case(test::small_case(10), quiet);
  const fs::path good = scratch("good.h5"), cut = scratch("cut.h5");
  save_packing(good, relaxed.packing, relaxed.info);
  fs::copy_file(good, cut, fs::copy_options::overwrite_existing);
  fs::resize_file(cut, fs::file_size(good) / 2);
  const std::string m = error_loading(cut);
  EXPECT_NE(m.find(cut.string()), std::string::npos) << m;
  EXPECT_FALSE(m.empty());

  EXPECT_NE(error_loading(scratch("absent.h5")).find("no such file"), std::string::npos);
}

TEST(AtomicOutput, UncommittedOutputLeavesTheOldFile) {
  const fs::path target = scratch("table.md");
  write_text_atomically(target, "old\n");
  {
    AtomicOutput out(target);
    std::ofstream(out.temporary()) << "half-writ";
    // destroyed without commit, as when an error interrupts the writer
  }
  std::ifstream in(target);
  std::string line;
  std::getline(in, line);
  EXPECT_EQ(line, "old");
  EXPECT_FALSE(fs::exists(AtomicOutput(target).temporary()));
}
