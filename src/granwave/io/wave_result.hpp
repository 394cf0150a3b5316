#pragma once
// What a wave run gives (study/wave_experiment.hpp fills it) and the results file records
// (io/results_file.hpp): plain data, defined here so that the writer needs nothing of study/.
#include <cstddef>
#include <cstdint>
#include <vector>

#include "granwave/probe/contact_network.hpp"
#include "granwave/probe/layer_probes.hpp"
#include "granwave/probe/recorder.hpp"

namespace granwave {

struct WaveResult {
  Recording recording;
  std::vector<double> layer_z;             // mean z of each layer at equilibrium [m]
  std::vector<double> equilibrium_stress;  // [layers][9] at rest [Pa]
  Tensor3 mean_equilibrium_stress{};       // of all mobile layers [Pa]
  double sigma_zz0 = 0.0;                  // zz of the above [Pa]
  double elastic_energy0 = 0.0;            // static elastic energy [J]
  double injected_energy = 0.0;            // kinetic energy given by the kick; a driven pulse: the excited layer's at its peak velocity [J]
  double coordination_number = 0.0;
  double layer_spacing = 0.0;
  double time_step = 0.0;
  double sample_interval = 0.0;            // actual: a whole number of steps
  std::int64_t steps = 0;
  std::size_t neighbour_builds = 0;
  double stepping_seconds = 0.0;           // wall time of the stepping loop, output excluded
  double output_seconds = 0.0;             // wall time of checkpoints and VTK frames in the loop
  double communication_seconds = 0.0;      // of the stepping: time inside MPI calls (this rank)
  int ranks = 1;                           // MPI ranks that stepped the packing
  ContactNetwork network;                  // of the relaxed packing
};

}  // namespace granwave
