#pragma once
// The packing file (HDF5, format "granwave-packing"): a relaxed packing from which wave runs
// start, so that one relaxation serves many wave runs.
//   attributes: format, format_version, granwave_version, config (TOML), layers, layer_spacing,
//               density, stiffness, relaxed, relaxation_steps, residual_ratio, kinetic_ratio,
//               coordination_number
//   datasets:   position [N][3] (m), radius [N] (m), layer [N] (int32; -1 and layers are the
//               frozen boundary layers), frozen [N] (uint8), box/lo [3], box/hi [3],
//               box/periodic [3] (uint8)
#include <array>
#include <filesystem>
#include <string>

#include "granwave/packing/packing.hpp"

namespace granwave {

struct PackingInfo {
  std::string config_toml;
  double stiffness = 0.0;
  bool relaxed = false;
  std::int64_t relaxation_steps = 0;
  double residual_ratio = 0.0;
  double kinetic_ratio = 0.0;
  double coordination_number = 0.0;
  // The static state (probe/packing_state.hpp), where it was measured (`has_state`; packing files
  // of earlier builds lack it): pressure [Pa], volume fraction, coordination without rattlers,
  // rattler fraction and the contacts a non-rattler needs, and the fabric tensor (row-major).
  bool has_state = false;
  double pressure = 0.0;
  double volume_fraction = 0.0;
  double coordination_nonrattlers = 0.0;
  double rattler_fraction = 0.0;
  std::int64_t rattler_threshold = 0;
  std::array<double, 9> fabric{};
  // A random packing's compression (engine/compression.hpp), where it was made by one
  // (`has_compression`): the pressure and volume fraction of the periodic box it reached, the
  // boxes relaxed on the way and their FIRE steps.
  bool has_compression = false;
  double compression_pressure = 0.0;
  double compression_volume_fraction = 0.0;
  std::int64_t compression_boxes = 0;
  std::int64_t compression_steps = 0;
};

void save_packing(const std::filesystem::path& path, const Packing& packing, const PackingInfo& info);
// Throws Error if the file is missing, not HDF5, another program's, of another version,
// incomplete, or its content does not fit the case in its `config` attribute (validate_packing).
Packing load_packing(const std::filesystem::path& path, PackingInfo* info = nullptr);

struct Config;
// Throws Error (naming `name`, the particles and the fix) when `packing` cannot be a packing that
// granwave made for the case `config_toml`: see packing_file.cpp for the checks and their limits.
// Returns that case, parsed.
Config validate_packing(const Packing& packing, const std::string& config_toml, const std::string& name);
// The same checks against a resolved case; a refusal reads "NAME: what is wrong; ADVICE".
void validate_packing(const Packing& packing, const Config& config, const std::string& name, const std::string& advice);

}  // namespace granwave
