#pragma once
// Domain decomposition along z: each MPI rank owns the particles of one slab z_lo <= z < z_hi
// (slabs cut between layers, midway between the highest centre of one and the lowest of the
// next; the layers shared out evenly), plus ghost copies of
// the particles of the neighbouring slabs that lie within reach (2 x largest radius + skin) of
// its faces. Every step, after the drift, the ghosts' positions (and velocities, for a damped
// law) are refreshed from their owners; when some particle has moved more than half the skin
// (the same test as in one process, decided together), particles that crossed a face migrate to
// the neighbouring rank, the ghosts are chosen anew and the neighbour lists rebuilt.
//
// Friction and rolling resistance: the spring histories of a particle's pairs travel with it
// when it migrates (keyed by the global ids of the pair), and at each rebuild every pair that
// was listed before gets its springs back, as NeighbourList carries them in one process. Ghosts
// carry the spins (refreshed each step with the velocities) and migrants their rotational state.
//
// Same numbers as one process, bit for bit: every owned particle sums the same neighbours in the
// same order (its list is sorted by global id, System::global_id), and the integration is per
// particle. The per-layer sums of the recorder add exact zeros across ranks while each layer
// lies on one rank (always, unless a particle migrates out of its layer's slab).
//
// The set-up is not distributed: every rank builds (or reads) and relaxes the whole packing,
// then keeps its slab (the compression of a random packing included).
#include <cstdint>
#include <vector>

#include "granwave/engine/force_pass.hpp"
#include "granwave/engine/system.hpp"
#include "granwave/parallel/communicator.hpp"
#include "granwave/probe/recorder.hpp"

namespace granwave {

class SlabDomain {
 public:
  // Takes this rank's slab of `full` (the same whole system on every rank, with the forces of
  // its present positions). Throws Error when the slabs would be thinner than the reach.
  SlabDomain(const Communicator& comm, const System& full);

  const System& system() const { return local_; }
  // For output that takes a contact snapshot of the slab (VTK frames, io/vtk_writer.hpp): it
  // may replace system.contacts, nothing else.
  System& system_for_output() { return local_; }
  // Between steps, for the drive of a pulse (excite/source.hpp): it may change the velocities and
  // inverse masses of owned particles, nothing else.
  System& system_between_steps() { return local_; }

  // Copies the owners' velocities and spins to the ghosts, and the springs their owners hold
  // for pairs with this rank's particles (every rank calls it). The steps send ghosts
  // positions (and, for a damped law, the velocities after the drift) only: a contact snapshot
  // between steps that reads velocities (the dashpot) needs this first. Changes nothing that
  // the next step reads.
  void share_ghost_velocities();

  // One velocity-Verlet step of the whole packing (every rank calls it). `stop`: this rank's
  // stop request; returns true when any rank asked to stop (all ranks then stop together).
  // next_step_follows: as for velocity_verlet_step (ignored when some rank asked to stop).
  bool step(double dt, ForceSample* sample, bool stop, bool next_step_follows = false);

  // The layer sums of the last sampled step, over all ranks (every rank gets them).
  void layer_sums(const ForceSample& forces, int layers, LayerSums& out) const;

  // The state of all particles, in global order, on the root (empty elsewhere): positions,
  // velocities and forces, with rotations the spins and torques, and the non-zero spring
  // histories of the pairs (first[k], second[k]) (global ids), sorted by pair, as a checkpoint
  // of one process holds them (study/checkpoint.hpp).
  struct State {
    std::vector<Vec3> position, velocity, force, angular_velocity, torque;
    std::vector<std::uint32_t> first, second;
    std::vector<Vec3> history, rolling_history;
  };
  State gather() const;

  // Particles that changed rank so far (migrations), and rebuilds.
  std::size_t migrations() const { return migrations_; }
  // Spring histories (friction, rolling) that arrived here with their particles so far.
  std::size_t spring_migrations() const { return spring_migrations_; }

 private:
  void rebuild();           // migrate, choose ghosts, rebuild the lists
  void migrate();
  void rebuild_lists();  // the neighbour lists (with the whole packing's uniform-radius flag) and their springs
  void choose_ghosts();
  void refresh_ghosts();
  void share_ghost_springs();  // (with the velocities) into system.ghost_springs, for a contact snapshot
  int owner_of(double z) const;

  const Communicator& comm_;
  System local_;
  std::size_t total_ = 0;
  double z_lo_ = 0.0, z_hi_ = 0.0, reach_ = 0.0;
  bool send_velocities_ = false;
  bool uniform_radius_ = false;  // every sphere of the whole packing has one radius
  bool rotations_ = false;   // the particles carry a rotational state (migrants take it along)
  bool send_spins_ = false;  // the law reads the spins: ghosts get them with each refresh
  std::vector<double> histories_;  // spring histories between the migration and the rebuild
  std::vector<std::uint32_t> send_down_, send_up_;  // owned particles that are ghosts below / above
  std::size_t from_down_ = 0, from_up_ = 0;         // ghosts received from below / above
  std::vector<double> out_down_, out_up_, in_down_, in_up_;  // message buffers, reused
  std::size_t migrations_ = 0, spring_migrations_ = 0;
};

}  // namespace granwave
