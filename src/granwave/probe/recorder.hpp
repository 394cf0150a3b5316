#pragma once
// The recorder samples the probes at fixed steps into buffers allocated once, before the run.
#include <cstddef>
#include <vector>

#include "granwave/engine/force_pass.hpp"
#include "granwave/engine/system.hpp"
#include "granwave/probe/layer_probes.hpp"

namespace granwave {

struct Recording {
  int layers = 0;
  std::vector<double> time;            // [samples]
  std::vector<double> stress;          // [samples][layers][9] (Pa, compression positive)
  std::vector<double> layer_velocity;  // [samples][layers][3] (m/s)
  std::vector<double> layer_spin;      // [samples][layers][3] mean angular velocity (rad/s); empty without rotations
  std::vector<double> kinetic;         // [samples] (J)
  std::vector<double> elastic;         // [samples] (J)
  std::vector<double> contacts;        // [samples][layers] touching neighbours of each layer's mobile particles, summed

  std::size_t samples() const { return time.size(); }
  double sigma_zz(std::size_t sample, int layer) const { return stress[(sample * layers + layer) * 9 + 8]; }
};

// The per-layer sums behind one sample, over the particles a process owns, in one flat array
// (so that a distributed run adds them up across ranks in one call):
//   [layers][9] stress (with shared slabs, core/layers.hpp: the unfolded [layers][kShareSlots][9]
//   ForceSample::layer_stress_shares, folded once the ranks' sums are in), [layers][3] velocity sum, [layers] particle count (mobile particles of
//   the recorded layers), [layers + 2] kinetic and [layers + 2] elastic energy (layers -1 .. layers),
//   [layers] contact ends (ForceSample::layer_contacts), and where the particles rotate (a law
//   with torques), [layers][3] angular velocity sums.
// Each layer lives on one rank, so the sum across ranks adds exact zeros: the totals, taken in
// layer order, do not depend on how the layers are shared out.
struct LayerSums {
  std::vector<double> values;
  void fill(const System& system, const ForceSample& forces, int layers);
};

class Recorder {
 public:
  // `spins`: room for the layer spins too (a run whose particles rotate records them).
  Recorder(const LayerGeometry& geometry, std::size_t capacity, bool spins = false);
  // Appends one sample: the layer stress and elastic energy that the force pass of this state
  // summed into `forces`, and the layer velocities and kinetic energy that it summed too if it
  // closed the step, else those of `system` (no allocation while within capacity).
  void sample(const System& system, const ForceSample& forces, double time);
  // Appends one sample from (all ranks') layer sums.
  void append(const LayerSums& sums, double time);
  // Continues from samples recorded earlier (a checkpoint), within the same capacity.
  void restore(const Recording& earlier);
  const Recording& recording() const { return recording_; }
  Recording& recording() { return recording_; }

 private:
  LayerGeometry geometry_;
  Recording recording_;
  LayerSums scratch_;
  std::vector<double> folded_;  // [layers][9]: the slab stresses of a sample with shared slabs
};

}  // namespace granwave
