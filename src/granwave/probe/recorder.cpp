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

void Recorder::sample(const System& system, double time) {
  const std::size_t layers = static_cast<std::size_t>(geometry_.layers);
  auto& r = recording_;
  r.time.push_back(time);
  r.stress.resize(r.stress.size() + 9 * layers);
  layer_stress(system.particles, system.contacts, geometry_, std::span<double>(r.stress.end() - 9 * layers, r.stress.end()));
  r.layer_velocity.resize(r.layer_velocity.size() + 3 * layers);
  layer_velocity(system.particles, geometry_,
                 std::span<double>(r.layer_velocity.end() - 3 * layers, r.layer_velocity.end()));
  const Energies e = energies(system.particles, system.contacts, system.law);
  r.kinetic.push_back(e.kinetic);
  r.elastic.push_back(e.elastic);
}

}  // namespace granwave
