// The io room's estimates and file layout against hand counts: spheres per case (frozen
// layers included), the shortest duration the analysis can fit, and HDF5 chunks of at most
// 1 MiB.
#include <gtest/gtest.h>
#include <unistd.h>

#include <cmath>
#include <filesystem>
#include <numbers>
#include <string>
#include <vector>

#include "granwave/analysis/speed_fit.hpp"
#include "granwave/io/config.hpp"
#include "granwave/io/hdf5_util.hpp"

using namespace granwave;

TEST(IoConfig, TheSphereCountHoldsBothFrozenLayersAndNoneForFreeEnds) {
  Config c;
  c.packing.nx = 5;
  c.packing.ny = 6;
  c.packing.layers = 7;
  c.packing.boundary_z = "frozen_layers";
  EXPECT_EQ(particle_count(c), 5 * 6 * (7 + 2));
  c.packing.boundary_z = "free";
  EXPECT_EQ(particle_count(c), 5 * 6 * 7);
}

TEST(IoConfig, TheShortestAnalysableDurationReachesTheLastFittedLayer) {
  // Source at layer 0 of 100: entries 0 .. 99 from it, the fit uses [10, 90): the front must
  // reach entry 89, 89 layer spacings away, at the lattice speed.
  Config c;
  c.packing.layers = 100;
  c.wave.excited_layer = 0;
  const analysis::SpeedFitSettings fit;
  ASSERT_EQ(fit.first, 10);
  ASSERT_EQ(fit.last, -10);
  const double d = (2.0 * c.packing.radius - c.packing.overlap()) / std::numbers::sqrt2;
  EXPECT_NEAR(minimum_analysed_duration(c), 89.0 * d / theory_speed_monodisperse(c), 1e-15);
}

TEST(IoFiles, DatasetsAreWrittenInChunksOfAtMostOneMebibyte) {
  const std::filesystem::path path = std::filesystem::temp_directory_path() / ("granwave-test-chunks-" + std::to_string(::getpid()) + ".h5");
  {
    H5::H5File file(path.string(), H5F_ACC_TRUNC);
    const std::vector<double> big(300'000, 1.0), small(1000, 2.0);  // 2.4 MB and 8 kB
    h5::write(file, "big", big, {300'000});
    h5::write(file, "small", small, {100, 10});
  }
  {
    H5::H5File file(path.string(), H5F_ACC_RDONLY);
    hsize_t chunk[2] = {0, 0};
    ASSERT_EQ(file.openDataSet("big").getCreatePlist().getChunk(1, chunk), 1);
    EXPECT_LE(chunk[0] * sizeof(double), std::size_t{1} << 20);
    EXPECT_EQ(chunk[0], 75'000u) << "halved (rounded up) until it fits: 150000, then 75000";
    ASSERT_EQ(file.openDataSet("small").getCreatePlist().getChunk(2, chunk), 2);
    EXPECT_EQ(chunk[0], 100u) << "a small dataset is one chunk";
    EXPECT_EQ(chunk[1], 10u);
  }
  std::filesystem::remove(path);
}
