#include "granwave/study/relax_case.hpp"

#include <fmt/format.h>
#include <vector>

#include "granwave/core/error.hpp"
#include "granwave/core/stop.hpp"
#include "granwave/engine/force_pass.hpp"
#include "granwave/packing/random_packing.hpp"
#include "granwave/probe/contact_network.hpp"
#include "granwave/probe/packing_state.hpp"
#include "granwave/study/case_setup.hpp"

namespace granwave {

namespace {

// A relaxed random packing's spheres in row_order (packing/random_packing.hpp) with the neighbour
// counts of the relaxation's list (the run's skin), so that the force pass's groups of eight
// spheres have like counts.
void order_by_rows_and_neighbours(Packing& packing, const NeighbourList& list) {
  const Particles& in = packing.particles;
  if (list.rows() != in.size()) throw Error("internal: order_by_rows_and_neighbours: the list is not of this packing");
  const std::vector<std::size_t> order =
      row_order(in.position, in.layer, packing.box.lo.y, packing.layer_spacing, list.counts().data());
  Particles out;
  out.reserve(in.size());
  for (const std::size_t i : order) out.add(in.position[i], in.radius[i], packing.density, in.layer[i], in.frozen[i] != 0);
  if (!in.has_rotations()) out.drop_rotations();
  packing.particles = std::move(out);
}

}  // namespace

RelaxedCase relax_case(const Config& config, Progress& progress) {
  CompressionReport compression;
  RelaxedCase result = relax_packing(build_packing(config, &progress, &compression), config, progress);
  if (config.packing.random()) {
    result.info.has_compression = true;
    result.info.compression_pressure = compression.pressure;
    result.info.compression_volume_fraction = compression.volume_fraction;
    result.info.compression_boxes = compression.evaluations;
    result.info.compression_steps = compression.fire_steps;
  }
  return result;
}

RelaxedCase relax_packing(Packing packing, const Config& config, Progress& progress) {
  RelaxedCase result;
  // The particles move into the system (one copy in memory) and back into the packing at the end.
  result.packing = std::move(packing);
  System system = make_system(std::move(result.packing), config);

  const RelaxationSettings settings = relaxation_settings(config);

  const bool already_static = config.packing.polydispersity == 0.0 && !config.packing.random();
  progress.begin(fmt::format("relax {}", config.name), settings.max_steps, "steps", Progress::Total::AtMost);
  // A stop request ends the relaxation at its next check (every few steps): nothing of it is kept.
  result.report = relax_fire(system, settings, [&](std::int64_t step, double) {
    throw_if_stop_requested(fmt::format("the relaxation of '{}' (FIRE step {}); nothing of it was kept", config.name, step));
    progress.update(step);
  });
  progress.end(fmt::format("{} after {} FIRE steps, residual {:.3g} x mean contact force, kinetic {:.3g}{}",
                           result.report.converged ? "converged" : "NOT converged", result.report.steps,
                           result.report.residual_ratio, result.report.kinetic_ratio,
                           already_static ? " (monodisperse: at equilibrium by construction)" : ""));
  if (!result.report.converged) {
    throw Error(fmt::format("relaxation of '{}' did not reach its stop criterion in relaxation.max_steps = {} steps "
                            "(residual {:.3g} > force_tolerance {:.3g} or kinetic {:.3g} > kinetic_tolerance {:.3g}); "
                            "raise relaxation.max_steps or loosen the tolerances",
                            config.name, settings.max_steps, result.report.residual_ratio, settings.force_tolerance,
                            result.report.kinetic_ratio, settings.kinetic_tolerance));
  }
  ForceSample sample;
  sample.geometry = layer_geometry(result.packing);
  prepare_forces(system, settings.time_step, &sample, /*snapshot=*/false);
  result.stress = mean_layer_stress(sample);
  result.info.config_toml = to_toml(config);
  result.info.stiffness = lattice_normal_stiffness(config);  // k, or Hertz dF/ddelta at delta
  result.info.relaxed = true;
  result.info.relaxation_steps = result.report.steps;
  result.info.residual_ratio = result.report.residual_ratio;
  result.info.kinetic_ratio = result.report.kinetic_ratio;
  {
    // the static state from the contact network (its coordination is coordination_number's)
    const LayerGeometry g = layer_geometry(result.packing);
    const PackingState state = packing_state(extract_contact_network(system, g.volume * g.layers), result.packing.density,
                                             system.law.makes_torques());
    result.info.coordination_number = state.coordination;
    result.info.has_state = true;
    result.info.pressure = state.pressure;
    result.info.volume_fraction = state.volume_fraction;
    result.info.coordination_nonrattlers = state.coordination_nonrattlers;
    result.info.rattler_fraction = state.rattler_fraction;
    result.info.rattler_threshold = state.rattler_threshold;
    result.info.fabric = state.fabric;
  }
  // back into the packing, at rest (the packing file keeps positions, radii, layers, frozen)
  result.packing.particles = std::move(system.particles);
  for (auto& v : result.packing.particles.velocity) v = Vec3{};
  if (config.packing.random()) order_by_rows_and_neighbours(result.packing, system.neighbours);
  return result;
}

}  // namespace granwave
