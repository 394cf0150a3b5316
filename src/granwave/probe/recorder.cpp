#include "granwave/probe/recorder.hpp"

#include <span>

namespace granwave {

Recorder::Recorder(const LayerGeometry& geometry, std::size_t capacity) : geometry_(geometry) {
  recording_.layers = geometry.layers;
  recording_.time.reserve(capacity);
  recording_.stress.reserve(capacity * geometry.layers * 9);
  recording_.layer_velocity.reserve(capacity * geometry.layers * 3);
  recording_.kinetic.reserve(capacity);
  recording_.elastic.reserve(capacity);
}

void Recorder::restore(const Recording& earlier) {
  auto& r = recording_;
  r.time.assign(earlier.time.begin(), earlier.time.end());
  r.stress.assign(earlier.stress.begin(), earlier.stress.end());
  r.layer_velocity.assign(earlier.layer_velocity.begin(), earlier.layer_velocity.end());
  r.kinetic.assign(earlier.kinetic.begin(), earlier.kinetic.end());
  r.elastic.assign(earlier.elastic.begin(), earlier.elastic.end());
}

void Recorder::sample(const System& system, const ForceSample& forces, double time) {
  const std::size_t layers = static_cast<std::size_t>(geometry_.layers);
  auto& r = recording_;
  r.time.push_back(time);
  r.stress.insert(r.stress.end(), forces.layer_stress.begin(), forces.layer_stress.begin() + 9 * layers);
  r.layer_velocity.resize(r.layer_velocity.size() + 3 * layers);
  layer_velocity(system.particles, geometry_,
                 std::span<double>(r.layer_velocity.end() - 3 * layers, r.layer_velocity.end()));
  r.kinetic.push_back(kinetic_energy(system.particles));
  r.elastic.push_back(forces.elastic_energy);
}

}  // namespace granwave
