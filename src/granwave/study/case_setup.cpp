#include "granwave/study/case_setup.hpp"

#ifdef __GLIBC__
#include <malloc.h>
#endif

#include <fmt/format.h>
#include <numbers>

#include "granwave/core/sphere.hpp"
#include "granwave/core/stop.hpp"
#include "granwave/packing/polydispersity.hpp"
#include "granwave/packing/random_packing.hpp"

namespace granwave {

LatticeSpec lattice_spec(const Config& c) { return lattice_spec(c.packing); }

namespace {

Packing compressed_random_packing(const Config& c, Progress& progress, CompressionReport* compression) {
  Packing gas = random_gas(c);
  const int layers = gas.layers;
  const double spacing = gas.layer_spacing;
  System system = make_system(std::move(gas), c);
  ContactLaw frictionless;
  frictionless.normal = system.law.normal;
  system.law = frictionless;

  CompressionSettings settings;
  settings.target_pressure = c.packing.target_pressure;
  settings.target_volume_fraction = c.packing.target_volume_fraction;
  const double a0 = c.packing.radius;
  const ContactPair typical{typical_overlap(c), 0.5 * a0, 0.5 * sphere_mass(a0, c.packing.density)};
  settings.force_scale = frictionless.normal_force(typical);
  // K = (1/9V) sum_c k l^2 = Z phi k / (6 pi a0) for Z = 6, phi = 0.64 (contacts of length 2 a0)
  settings.bulk_modulus_scale = 6.0 * 0.64 * frictionless.normal_stiffness(typical) / (6.0 * std::numbers::pi * a0);
  settings.relaxation = relaxation_settings(c);
  progress.begin(fmt::format("compress {}", c.name), settings.max_evaluations, "boxes", Progress::Total::AtMost);
  const CompressionReport report = compress_isotropic(system, settings, [&](int evaluation, double, double) {
    throw_if_stop_requested(fmt::format("the compression of '{}' (box {}); nothing of it was kept", c.name, evaluation));
    progress.update(evaluation);
  });
  progress.end(fmt::format("phi = {:.5f}, p = {:.6g} Pa after {} boxes and {} FIRE steps ({} spheres)", report.volume_fraction,
                           report.pressure, report.evaluations, report.fire_steps, system.particles.size()));
  if (compression) *compression = report;
  Packing compressed;
  compressed.particles = std::move(system.particles);
  compressed.box = system.box;
  compressed.layers = layers;
  compressed.layer_spacing = spacing;
  compressed.density = c.packing.density;
  return cut_into_slabs(tile_across(std::move(compressed), c.packing.copies), c);
}

}  // namespace

Packing build_packing(const Config& c, Progress* progress, CompressionReport* compression) {
  if (c.packing.random()) {
    Progress quiet(true);
    return compressed_random_packing(c, progress ? *progress : quiet, compression);
  }
  Packing packing = build_fcc_square_layers(lattice_spec(c));
  assign_uniform_radii(packing, c.packing.radius, c.packing.half_width(), static_cast<std::uint64_t>(c.packing.seed));
  return packing;
}

System make_system(Packing packing, const Config& c) {
  System system;
  system.particles = std::move(packing.particles);
  system.box = packing.box;
  system.law = contact_law(c);
  if (!system.law.makes_torques()) {
    const std::size_t freed = 56 * system.particles.size();
    system.particles.drop_rotations();  // nothing exerts a torque
#ifdef __GLIBC__
    // Large packings: give the freed pages back now (and those of the packing file's read
    // buffers), before the neighbour list is allocated; otherwise they stay in the process's
    // peak memory. Small ones keep them: pages handed back are faulted in again later, at a
    // few microseconds each in a virtual machine.
    if (freed > (std::size_t{16} << 20)) malloc_trim(0);
#endif
  }
  system.neighbours = NeighbourList(c.neighbours.skin * c.packing.radius);
  return system;
}

RelaxationSettings relaxation_settings(const Config& c) {
  RelaxationSettings settings;
  settings.force_tolerance = c.relaxation.force_tolerance;
  settings.kinetic_tolerance = c.relaxation.kinetic_tolerance;
  settings.max_steps = c.relaxation.max_steps;
  settings.time_step = relaxation_time_step(c);
  return settings;
}

LayerGeometry layer_geometry(const Packing& packing) {
  LayerGeometry g;
  g.layers = packing.layers;
  g.volume = packing.box.length(0) * packing.box.length(1) * packing.layer_spacing;
  g.slab_thickness = packing.shared_slabs ? packing.layer_spacing : 0.0;
  return g;
}

}  // namespace granwave
