#include "granwave/probe/recorder.hpp"

#include "granwave/core/error.hpp"

#include <algorithm>
#include <span>

namespace granwave {

namespace {

// Room for n values, with its pages already touched: a page fault in the stepping loop costs
// several microseconds (more in a virtual machine), about as much as the sample itself.
void reserve_touched(std::vector<double>& v, std::size_t n) {
  v.reserve(n);
  v.resize(n);
  v.clear();  // the capacity, and the touched pages, stay
}

}  // namespace

Recorder::Recorder(const LayerGeometry& geometry, std::size_t capacity) : geometry_(geometry) {
  recording_.layers = geometry.layers;
  const std::size_t layers = static_cast<std::size_t>(geometry.layers);
  reserve_touched(recording_.time, capacity);
  reserve_touched(recording_.stress, capacity * layers * 9);
  reserve_touched(recording_.layer_velocity, capacity * layers * 3);
  reserve_touched(recording_.kinetic, capacity);
  reserve_touched(recording_.elastic, capacity);
  scratch_.values.reserve(9 * layers + 3 * layers + layers + 2 * (layers + 2));
}

void Recorder::restore(const Recording& earlier) {
  auto& r = recording_;
  r.time.assign(earlier.time.begin(), earlier.time.end());
  r.stress.assign(earlier.stress.begin(), earlier.stress.end());
  r.layer_velocity.assign(earlier.layer_velocity.begin(), earlier.layer_velocity.end());
  r.kinetic.assign(earlier.kinetic.begin(), earlier.kinetic.end());
  r.elastic.assign(earlier.elastic.begin(), earlier.elastic.end());
}

void LayerSums::fill(const System& system, const ForceSample& forces, int layers) {
  const std::size_t L = static_cast<std::size_t>(layers);
  values.assign(9 * L + 3 * L + L + 2 * (L + 2), 0.0);
  double* stress = values.data();
  double* velocity = stress + 9 * L;
  double* count = velocity + 3 * L;
  double* kinetic = count + L;
  double* elastic = kinetic + (L + 2);
  std::copy(forces.layer_stress.begin(), forces.layer_stress.begin() + 9 * L, stress);
  std::copy(forces.layer_elastic.begin(), forces.layer_elastic.end(), elastic);
  const Particles& p = system.particles;
  const bool rotations = p.has_rotations();
  for (std::size_t i = 0; i < system.owned(); ++i) {
    if (p.frozen[i]) continue;
    const int l = p.layer[i];
    const double translation = 0.5 * p.mass[i] * norm2(p.velocity[i]);
    kinetic[std::clamp(l + 1, 0, layers + 1)] +=
        rotations ? translation + 0.5 * p.inertia(i) * norm2(p.angular_velocity[i]) : translation;
    if (l < 0 || l >= layers) continue;
    for (int a = 0; a < 3; ++a) velocity[3 * l + a] += p.velocity[i][a];
    count[l] += 1.0;
  }
}

void Recorder::append(const LayerSums& sums, double time) {
  const std::size_t L = static_cast<std::size_t>(geometry_.layers);
  const double* stress = sums.values.data();
  const double* velocity = stress + 9 * L;
  const double* count = velocity + 3 * L;
  const double* kinetic = count + L;
  const double* elastic = kinetic + (L + 2);
  auto& r = recording_;
  r.time.push_back(time);
  r.stress.insert(r.stress.end(), stress, stress + 9 * L);
  for (std::size_t l = 0; l < L; ++l)
    for (int a = 0; a < 3; ++a) r.layer_velocity.push_back(count[l] > 0 ? velocity[3 * l + a] / count[l] : 0.0);
  double k = 0.0, e = 0.0;
  for (std::size_t l = 0; l < L + 2; ++l) k += kinetic[l], e += elastic[l];
  r.kinetic.push_back(k);
  r.elastic.push_back(e);
}

void Recorder::sample(const System& system, const ForceSample& forces, double time) {
  if (system.opening_kick_done) {
    throw Error("internal: a sample of a state whose velocities are half a step ahead (step with next_step_follows)");
  }
  scratch_.fill(system, forces, geometry_.layers);
  append(scratch_, time);
}

}  // namespace granwave
