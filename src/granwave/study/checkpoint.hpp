#pragma once
// Checkpoints of a wave run (HDF5, format "granwave-checkpoint"), written atomically: everything
// needed to continue the run bit for bit, i.e. the dynamic state (positions, velocities, angular
// velocities, forces and torques of the last step, tangential spring histories), the recorder's
// buffers so far, the step reached, and the resolved configuration. The static parts (packing at
// rest, equilibrium stress, contact network) are recomputed from the packing file, whose path the
// checkpoint names; the wave run draws no random numbers, so there is no generator state.
#include <cstdint>
#include <filesystem>
#include <string>
#include <vector>

#include "granwave/engine/system.hpp"
#include "granwave/probe/recorder.hpp"

namespace granwave {

struct Checkpoint {
  std::string config_toml;
  std::string packing_file;
  std::int64_t step = 0;                 // steps done
  std::vector<Vec3> position, velocity, angular_velocity, force, torque;
  // tangential spring histories: pairs (first[k], second[k]) of the neighbour list with history[k]
  std::vector<std::uint32_t> first, second;
  std::vector<Vec3> history;
  std::vector<Vec3> rolling_history;  // the same pairs' rolling spring histories (rolling law only)
  Recording recording;
};

// Puts a checkpoint's dynamic state back into `system` (same particles), rebuilding the
// neighbour list and the tangential histories. Throws Error if it does not fit. The particle
// arrays are moved out of the checkpoint, not copied (its step and recording are left as they are).
void restore_checkpoint(Checkpoint&& checkpoint, System& system, const std::string& origin);

void save_checkpoint(const std::filesystem::path& path, const Checkpoint& checkpoint);
// Writes the state of `system` after `step` steps straight from its arrays (no copy of the
// particle state is held: large runs stay within their memory).
void save_checkpoint(const std::filesystem::path& path, const System& system, const Recording& recording,
                     std::int64_t step, const std::string& config_toml, const std::string& packing_file);
// Throws Error for a missing, foreign, truncated or incompatible file.
Checkpoint load_checkpoint(const std::filesystem::path& path);

}  // namespace granwave
