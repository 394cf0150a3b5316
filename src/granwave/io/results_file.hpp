#pragma once
// The results file of a wave run (HDF5, format "granwave-results"); layout in docs/hdf5-layout.md.
#include <filesystem>

#include "granwave/io/config.hpp"
#include "granwave/io/wave_result.hpp"

namespace granwave {

void write_results(const std::filesystem::path& path, const Config& config, const WaveResult& result,
                   const std::string& packing_file);

}  // namespace granwave
