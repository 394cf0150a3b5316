#pragma once
// The analysis file of a wave run (HDF5, format "granwave-analysis"), written atomically
// (io/atomic_file.hpp); layout in docs/hdf5-layout.md.
#include <filesystem>

#include "granwave/io/analysis_result.hpp"

namespace granwave {

// Throws Error if the file cannot be written (the target is then left as it was).
void write_analysis(const std::filesystem::path& path, const AnalysisResult& result);

}  // namespace granwave
