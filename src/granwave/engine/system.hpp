#pragma once
// The state that evolves together during a run: the spheres, the box, the contact law, the
// neighbour list with the per-entry tangential history, and the layer blocks over which the
// force pass runs in parallel. A plain aggregate: the functions that act on it (force pass,
// integrator, relaxation, probes) live in their own files.
#include <cstdint>
#include <vector>

#include "granwave/contact/contact_law.hpp"
#include "granwave/contact/contact_list.hpp"
#include "granwave/core/box.hpp"
#include "granwave/core/particles.hpp"
#include "granwave/engine/lane_positions.hpp"
#include "granwave/engine/neighbour_list.hpp"

namespace granwave {

// What the force pass keeps between passes to avoid recomputing it (rebuilt when the particle
// count changes): no physics, only layout.
struct EngineCaches {
  // Work blocks: [block_start[b], block_start[b+1]) hold particles of one layer (at most a
  // fixed number each). Set up by the force pass; particles must be ordered by layer.
  std::vector<std::uint32_t> block_start;
  // Blocks of up to the same size regardless of layers, for passes that sum nothing per layer.
  std::vector<std::uint32_t> wide_block_start;
  // Whole layer blocks grouped into work blocks of up to the same size, for passes that sum
  // per layer block: work block g holds layer blocks [layer_block_groups[g], [g + 1]).
  std::vector<std::uint32_t> layer_block_groups;
  // The positions as x, y, z arrays, for the vector force pass (lane_positions.hpp).
  LanePositions lanes;
};

// Where the integrator stands between two steps.
struct StepState {
  // Set by a step that did the next step's opening kick already (close_step with
  // next_step_follows): velocity holds v(n + 1/2), force is stale, and the next open_step
  // only drifts. False between steps otherwise, and whenever anything else reads the state.
  bool opening_kick_done = false;
  double kicked_max_speed2 = 0.0;  // with opening_kick_done: the largest |v|^2 after that kick
  // Set by a step of a law that reads velocities (its kicks cannot be fused into the force
  // pass) that left its closing kick to the next open_step (close_step with next_step_follows,
  // no sample): velocity holds v(n + 1/2) before that kick, force is current, and the next
  // open_step kicks twice (the same numbers, one pass over the particles fewer). False between
  // steps otherwise, and whenever anything else reads the state.
  bool closing_kick_pending = false;
};

struct System {
  // the physical state
  Particles particles;
  Box box;
  ContactLaw law;
  NeighbourList neighbours{0.0};
  std::vector<Vec3> tangential_history;  // per neighbour-list entry (tangential law only)
  std::vector<Vec3> rolling_history;     // per neighbour-list entry (rolling law only)
  // the engine's
  EngineCaches cache;
  StepState stepping;
  // Snapshot of the pairs, made by prepare_forces and collect_contacts (not while stepping).
  ContactList contacts;
  // Distributed runs (parallel/slab_domain.hpp): the last `ghosts` particles are copies of
  // particles owned by neighbouring ranks; they exert forces but get no list, no forces and no
  // integration. global_id (one per particle) orders every particle's neighbours as in one
  // process. Zero and empty in a single-process run.
  std::size_t ghosts = 0;
  std::vector<std::uint32_t> global_id;
  // Distributed runs, for a contact snapshot (collect_contacts_by_global_id): the springs that
  // the owners of this rank's ghosts hold for their pairs with this rank's particles, sorted by
  // (owner, neighbour) global ids. Filled by SlabDomain::share_ghost_velocities.
  struct GhostSpring {
    std::uint32_t owner = 0, neighbour = 0;
    Vec3 tangential, rolling;
  };
  std::vector<GhostSpring> ghost_springs;
  std::size_t owned() const { return particles.size() - ghosts; }

  // Rebuilds the neighbour list for the owned particles (carrying tangential histories).
  void rebuild_neighbours() {
    std::vector<Vec3>* histories[2];
    std::size_t carried = 0;
    if (law.has_tangential()) histories[carried++] = &tangential_history;
    if (law.has_rolling()) histories[carried++] = &rolling_history;
    neighbours.want_packed(law.is_normal_spring_only());  // only the normal-spring kernel reads it
    neighbours.build_carrying(particles, box, std::span<std::vector<Vec3>* const>(histories, carried), owned(),
                              global_id.empty() ? nullptr : global_id.data());
    if (cache.lanes.fits(particles.size())) cache.lanes.refresh(particles.position);  // the build wraps positions
    else cache.lanes.current = false;
  }
};

struct ForceSample;

// Builds the neighbour list, computes the forces of the present configuration (with `sample`:
// also its layer stress and elastic energy) and, unless told not to, takes the contact
// snapshot (system.contacts; about 100 bytes a pair, so large runs skip it).
void prepare_forces(System& system, double dt, ForceSample* sample = nullptr, bool snapshot = true);

}  // namespace granwave
