#pragma once
// The wave experiment: from a relaxed packing, kick the excited layer (v_z = v0) and record the
// stress of every layer, the layer velocities and the energies, with no damping unless the case
// asks for it.
#include <atomic>
#include <filesystem>
#include <string>
#include <vector>

#include "granwave/core/progress.hpp"
#include "granwave/io/config.hpp"
#include "granwave/io/vtk_writer.hpp"
#include "granwave/io/wave_result.hpp"
#include "granwave/parallel/communicator.hpp"
#include "granwave/packing/packing.hpp"

namespace granwave {

struct WaveOptions {
  bool contact_network = true;  // keep the relaxed contact network for the results file (~200 B a particle)
  std::filesystem::path checkpoint;     // checkpoint file ("" : none)
  std::int64_t checkpoint_every = 0;    // steps between checkpoints (0: none)
  bool resume = false;                  // continue from `checkpoint`
  std::string packing_file;             // recorded in checkpoints: where the packing at rest is
  const std::atomic<bool>* stop = nullptr;  // set (by a signal handler): checkpoint, then Interrupted
  VtkOptions vtk;                       // VTK frames for ParaView (io/vtk_writer.hpp); none by default
  // MPI ranks (parallel/communicator.hpp): with more than one, the stepping is decomposed into
  // slabs along z (parallel/slab_domain.hpp); every rank calls run_wave with the same arguments,
  // gets the same result, and only the root writes checkpoints.
  const Communicator* comm = nullptr;
};

// Throws InstabilityError if the run blows up (NaN or runaway energy), Error on bad input.
// The packing is taken by value: pass it with std::move when it is no longer needed, so that its
// particles are not held twice.
WaveResult run_wave(Packing packing, const Config& config, Progress& progress, const WaveOptions& options = {});

}  // namespace granwave
