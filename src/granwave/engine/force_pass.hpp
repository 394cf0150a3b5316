#pragma once
// The force pass: every particle sums the forces of its neighbours (full list, canonical
// order) and, when asked, applies the closing half kick of velocity Verlet at once (fused).
// At sampling steps it also sums, per layer, the Love-Weber stress (compression positive) and
// the elastic energy, from the same pair evaluations: recording costs no extra pass over pairs;
// and, where the pass also closes the step (fused kick), the layer velocities and kinetic
// energy of the closed step: recording then costs no extra pass over the particles either.
#include <span>
#include <vector>

#include "granwave/core/layers.hpp"
#include "granwave/engine/system.hpp"

namespace granwave {

struct ForceSample {
  LayerGeometry geometry;            // which layers, and the volume of one
  std::vector<double> layer_stress;  // [layers][9] row-major [Pa], written by the pass
  // Where the spheres share their stress among slabs (geometry.slab_thickness > 0): the
  // Love-Weber sums [layers][kShareSlots][9] that the spheres of each layer give the slabs
  // layer - kShareReach .. layer + kShareReach [N m]; layer_stress is their fold
  // (fold_slab_shares). Each layer's sums come from the rank that owns the layer.
  std::vector<double> layer_stress_shares;
  std::vector<double> layer_elastic;  // [layers + 2]: per layer -1 .. layers (boundary layers at the ends) [J]
  double elastic_energy = 0.0;       // normal + tangential springs [J]: the sum of layer_elastic in order
  // [layers]: the touching neighbours of each recorded layer's mobile particles, summed (a
  // contact inside the layer counts twice, one with another layer once): its contacts' ends
  std::vector<double> layer_contacts;
  // The motion at the end of the pass, if the pass summed it (has_motion; see motion_sums):
  // [layers][3] velocity sums and [layers] counts of the recorded layers' mobile particles,
  // [layers + 2] kinetic energy per layer -1 .. layers [J].
  bool has_motion = false;
  std::vector<double> layer_motion;
  std::vector<double> block_values;  // scratch: per block kBlockValues sums
};

// Values per layer block in ForceSample::block_values: 9 stress sums, elastic energy, then
// the motion: 3 velocity sums, count, kinetic energy; then the contact ends; then the stress
// sums the block's spheres give the other slabs they overlap (shared slabs only).
inline constexpr int kBlockValues = 16 + 9 * (kShareSlots - 1);

// The slab stresses [layers][9] [Pa] from the shares of ForceSample::layer_stress_shares: for
// each slab, the sums the layers give it in the order of the giving layers, times inv_volume.
void fold_slab_shares(std::span<const double> shares, int layers, double inv_volume, std::span<double> stress);

// The size of ForceSample::layer_motion (and of that part of the recorder's layer sums).
inline std::size_t motion_values(int layers) { return 3 * static_cast<std::size_t>(layers) + layers + layers + 2; }

// Where each motion sum lives in layer_motion (the recorder reads them through this too):
// [layers][3] velocity sums, [layers] counts, [layers + 2] kinetic energies of layers -1 .. layers.
struct MotionLayout {
  std::size_t layers;
  explicit MotionLayout(int l) : layers(static_cast<std::size_t>(l)) {}
  std::size_t velocity(std::size_t layer, int axis) const { return 3 * layer + static_cast<std::size_t>(axis); }
  std::size_t count(std::size_t layer) const { return 3 * layers + layer; }
  // slot: layer + 1, 0 .. layers + 1 (the boundary layers at the ends)
  std::size_t kinetic(std::size_t slot) const { return 3 * layers + layers + slot; }
};

// The motion sums of layer_motion from the particles' present velocities, summed as the force
// pass sums them (per layer block in particle order, then block by block): the same numbers.
void motion_sums(const System& system, int layers, std::span<double> out);

// dt: the step over which the tangential history advances. half_kick: if > 0, v += half_kick
// F/m (and omega) right after each particle's force is known. sample: if given, also fill it.
void compute_forces(System& system, double dt, double half_kick = 0.0, ForceSample* sample = nullptr);

// For the laws of the normal-spring kernel (a linear or Hertz spring alone: forces that read
// no velocities): the force pass with this step's closing half kick and the next step's opening
// half kick (v += half_kick F/m, twice: the same arithmetic as the two kicks apart), without
// storing F (force is left stale). Returns false and does nothing for other laws.
bool compute_forces_kicking_twice(System& system, double half_kick, ForceSample* sample = nullptr);

// Fills system.contacts from the present positions and neighbour list (serial; for probes).
void collect_contacts(System& system);

// The contact snapshot of a rank's slab (system: owned particles, then ghosts, with global ids)
// as one process would take it: every pair with an owned particle, each oriented from the lower
// global id to the higher and in the order of one process's snapshot (i, then j, by global id),
// with the same numbers bit for bit (a pair that one process sees from its other end is
// computed from that end). Replaces system.contacts. With ghosts, their velocities must be
// current (SlabDomain::share_ghost_velocities). Without ghosts: collect_contacts.
void collect_contacts_by_global_id(System& system);

}  // namespace granwave
