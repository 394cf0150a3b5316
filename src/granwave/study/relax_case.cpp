#include "granwave/study/relax_case.hpp"

#include <algorithm>
#include <cmath>
#include <fmt/format.h>
#include <numeric>
#include <vector>

#include "granwave/core/error.hpp"
#include "granwave/core/stop.hpp"
#include "granwave/engine/force_pass.hpp"
#include "granwave/probe/contact_network.hpp"
#include "granwave/probe/packing_state.hpp"
#include "granwave/study/case_setup.hpp"

namespace granwave {

namespace {

// A random packing's spheres in the order of cut_into_slabs (by slab, in rows one slab wide
// along y), and within a row by the number of neighbours the force pass lists for them, most
// first, then by x: the pass takes eight spheres at a time, each lane through as many neighbours
// as the eight's largest count, so eight of like counts waste fewer lanes (about a quarter of
// them in a row by x alone). A row stays a strip a few neighbours wide, held in cache.
void order_by_rows_and_neighbours(Packing& packing, const NeighbourList& list) {
  const Particles& in = packing.particles;
  const std::size_t n = in.size();
  if (list.rows() != n) throw Error("internal: order_by_rows_and_neighbours: the list is not of this packing");
  const double t = packing.layer_spacing, y0 = packing.box.lo.y;
  std::vector<std::int64_t> row(n);
  for (std::size_t i = 0; i < n; ++i) row[i] = static_cast<std::int64_t>(std::floor((in.position[i].y - y0) / t));
  std::vector<std::size_t> order(n);
  std::iota(order.begin(), order.end(), std::size_t{0});
  std::stable_sort(order.begin(), order.end(), [&](std::size_t a, std::size_t b) {
    if (in.layer[a] != in.layer[b]) return in.layer[a] < in.layer[b];
    if (row[a] != row[b]) return row[a] < row[b];
    if (list.count(a) != list.count(b)) return list.count(a) > list.count(b);
    return in.position[a].x < in.position[b].x;
  });
  Particles out;
  out.reserve(n);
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
