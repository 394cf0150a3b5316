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

// The stress part of LayerSums: [layers][9], or with shared slabs the [layers][kShareSlots][9] shares.
std::size_t stress_values(const LayerGeometry& g) {
  return std::size_t{9} * static_cast<std::size_t>(g.layers) * (g.slab_thickness > 0.0 ? kShareSlots : 1);
}

}  // namespace

Recorder::Recorder(const LayerGeometry& geometry, std::size_t capacity, bool spins) : geometry_(geometry) {
  recording_.layers = geometry.layers;
  const std::size_t layers = static_cast<std::size_t>(geometry.layers);
  reserve_touched(recording_.time, capacity);
  reserve_touched(recording_.stress, capacity * layers * 9);
  reserve_touched(recording_.layer_velocity, capacity * layers * 3);
  reserve_touched(recording_.kinetic, capacity);
  reserve_touched(recording_.elastic, capacity);
  reserve_touched(recording_.contacts, capacity * layers);
  if (spins) reserve_touched(recording_.layer_spin, capacity * layers * 3);
  reserve_touched(folded_, 9 * layers);
  scratch_.values.reserve(stress_values(geometry) + motion_values(geometry.layers) + layers + 2 + layers + (spins ? 3 * layers : 0));
}

void Recorder::restore(const Recording& earlier) {
  auto& r = recording_;
  r.time.assign(earlier.time.begin(), earlier.time.end());
  r.stress.assign(earlier.stress.begin(), earlier.stress.end());
  r.layer_velocity.assign(earlier.layer_velocity.begin(), earlier.layer_velocity.end());
  r.kinetic.assign(earlier.kinetic.begin(), earlier.kinetic.end());
  r.elastic.assign(earlier.elastic.begin(), earlier.elastic.end());
  r.contacts.assign(earlier.contacts.begin(), earlier.contacts.end());
  r.layer_spin.assign(earlier.layer_spin.begin(), earlier.layer_spin.end());
}

void LayerSums::fill(const System& system, const ForceSample& forces, int layers) {
  const std::size_t L = static_cast<std::size_t>(layers);
  const Particles& p = system.particles;
  // (a law without torques leaves every spin as it was: nothing to record)
  // (has_rotations: true for a rank that holds no particle, so that every rank sums as many values)
  const bool spins = system.law.makes_torques() && p.has_rotations();
  const bool shared = forces.geometry.slab_thickness > 0.0;
  const std::size_t S = stress_values(forces.geometry);
  values.assign(S + motion_values(layers) + (L + 2) + L + (spins ? 3 * L : 0), 0.0);
  double* stress = values.data();
  double* motion = stress + S;  // [L][3] velocity sums, [L] counts, [L + 2] kinetic
  double* elastic = motion + motion_values(layers);
  double* contacts = elastic + (L + 2);
  if (shared) std::copy(forces.layer_stress_shares.begin(), forces.layer_stress_shares.end(), stress);
  else std::copy(forces.layer_stress.begin(), forces.layer_stress.begin() + 9 * L, stress);
  std::copy(forces.layer_elastic.begin(), forces.layer_elastic.end(), elastic);
  std::copy(forces.layer_contacts.begin(), forces.layer_contacts.begin() + L, contacts);
  if (spins) {
    // the spins of the owned mobile particles of each layer, summed in particle order (laws with
    // torques read velocities, so their kicks are never fused: the spins are those of this state)
    if (system.stepping.opening_kick_done || system.stepping.closing_kick_pending)
      throw Error("internal: a sample of spins whose state is half a step off (step with next_step_follows)");
    double* spin = contacts + L;
    for (std::size_t i = 0; i < system.owned(); ++i) {
      const int l = p.layer[i];
      if (p.frozen[i] || l < 0 || l >= layers) continue;
      const Vec3& w = p.angular_velocity[i];
      spin[3 * l] += w.x, spin[3 * l + 1] += w.y, spin[3 * l + 2] += w.z;
    }
  }
  if (forces.has_motion) {
    // summed by the pass that closed the step (its velocities may be half a step on by now)
    std::copy(forces.layer_motion.begin(), forces.layer_motion.end(), motion);
    return;
  }
  if (system.stepping.opening_kick_done || system.stepping.closing_kick_pending) {
    throw Error("internal: a sample of a state whose velocities are half a step off (step with next_step_follows)");
  }
  motion_sums(system, layers, std::span<double>(motion, motion_values(layers)));
}

void Recorder::append(const LayerSums& sums, double time) {
  const std::size_t L = static_cast<std::size_t>(geometry_.layers);
  const std::size_t S = stress_values(geometry_);
  const double* stress = sums.values.data();
  const double* motion = stress + S;
  const double* elastic = motion + motion_values(geometry_.layers);
  const double* contacts = elastic + (L + 2);
  const MotionLayout at(geometry_.layers);
  auto& r = recording_;
  r.time.push_back(time);
  if (geometry_.slab_thickness > 0.0) {
    folded_.resize(9 * L);
    fold_slab_shares(std::span<const double>(stress, S), geometry_.layers, 1.0 / geometry_.volume, folded_);
    r.stress.insert(r.stress.end(), folded_.begin(), folded_.end());
  } else {
    r.stress.insert(r.stress.end(), stress, stress + 9 * L);
  }
  for (std::size_t l = 0; l < L; ++l) {
    const double count = motion[at.count(l)];
    for (int a = 0; a < 3; ++a) r.layer_velocity.push_back(count > 0 ? motion[at.velocity(l, a)] / count : 0.0);
  }
  double k = 0.0, e = 0.0;
  for (std::size_t l = 0; l < L + 2; ++l) k += motion[at.kinetic(l)], e += elastic[l];
  r.kinetic.push_back(k);
  r.elastic.push_back(e);
  r.contacts.insert(r.contacts.end(), contacts, contacts + L);
  if (sums.values.size() == static_cast<std::size_t>(contacts + L - stress) + 3 * L) {
    const double* spin = contacts + L;
    for (std::size_t l = 0; l < L; ++l) {
      const double count = motion[at.count(l)];
      for (int a = 0; a < 3; ++a) r.layer_spin.push_back(count > 0 ? spin[3 * l + static_cast<std::size_t>(a)] / count : 0.0);
    }
  }
}

void Recorder::sample(const System& system, const ForceSample& forces, double time) {
  scratch_.fill(system, forces, geometry_.layers);
  append(scratch_, time);
}

}  // namespace granwave
