#pragma once
// The output folder of a command: created if missing, checked writable, and never overwritten
// silently (results already there are refused unless forced).
#include <filesystem>
#include <string>
#include <vector>

#include "granwave/io/config.hpp"
#include "granwave/packing/packing_file.hpp"

namespace granwave {

// Throws Error if the folder cannot be created or written, or holds one of `outputs` and
// force is false.
void prepare_output_folder(const std::filesystem::path& folder, const std::vector<std::string>& outputs, bool force);

// A wave run may start from a packing relaxed with the same lattice and contact stiffness only.
void check_packing_matches(const PackingInfo& info, const Config& config, const std::string& packing_file);

}  // namespace granwave
