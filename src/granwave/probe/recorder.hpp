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
  std::vector<double> kinetic;         // [samples] (J)
  std::vector<double> elastic;         // [samples] (J)

  std::size_t samples() const { return time.size(); }
  double sigma_zz(std::size_t sample, int layer) const { return stress[(sample * layers + layer) * 9 + 8]; }
};

class Recorder {
 public:
  Recorder(const LayerGeometry& geometry, std::size_t capacity);
  // Appends one sample: the layer stress and elastic energy that the force pass of this state
  // summed into `forces`, and the velocities and kinetic energy of `system` (no allocation
  // while within capacity).
  void sample(const System& system, const ForceSample& forces, double time);
  // Continues from samples recorded earlier (a checkpoint), within the same capacity.
  void restore(const Recording& earlier);
  const Recording& recording() const { return recording_; }
  Recording& recording() { return recording_; }

 private:
  LayerGeometry geometry_;
  Recording recording_;
};

}  // namespace granwave
