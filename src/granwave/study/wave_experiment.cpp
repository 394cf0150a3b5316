#include "granwave/study/wave_experiment.hpp"

#include <chrono>
#include <cmath>
#include <fmt/format.h>
#include <optional>

#include "granwave/core/error.hpp"
#include "granwave/core/stop.hpp"
#include "granwave/engine/integrator.hpp"
#include "granwave/study/case_setup.hpp"
#include "granwave/parallel/slab_domain.hpp"
#include "granwave/study/checkpoint.hpp"

namespace granwave {

namespace {

// Reports where a blow-up shows: the first particle with a non-finite or the fastest velocity.
std::string locate_blow_up(const Particles& p) {
  std::size_t worst = 0;
  double worst_v2 = -1.0;
  for (std::size_t i = 0; i < p.size(); ++i) {
    const double v2 = norm2(p.velocity[i]);
    if (!std::isfinite(v2) || !std::isfinite(norm2(p.position[i]))) {
      worst = i;
      break;
    }
    if (v2 > worst_v2) worst_v2 = v2, worst = i;
  }
  return fmt::format("particle {} (layer {})", worst, p.layer[worst]);
}

}  // namespace

WaveResult run_wave(Packing packing, const Config& config, Progress& progress, const WaveOptions& options) {
  WaveResult result;
  const LayerGeometry geometry = layer_geometry(packing);
  System system = make_system(std::move(packing), config);
  const double dt = config.wave.time_step;
  result.time_step = dt;
  result.layer_spacing = packing.layer_spacing;

  ForceSample sample;
  sample.geometry = geometry;
  prepare_forces(system, dt, &sample, /*snapshot=*/false);

  // Equilibrium state.
  result.equilibrium_stress = sample.layer_stress;
  result.mean_equilibrium_stress = mean_layer_stress(sample);
  result.sigma_zz0 = result.mean_equilibrium_stress[8];
  result.elastic_energy0 = sample.elastic_energy;
  result.coordination_number = coordination_number(system);
  if (options.contact_network) result.network = extract_contact_network(system, geometry.volume * geometry.layers);
  result.layer_z.assign(geometry.layers, 0.0);
  {
    std::vector<int> count(geometry.layers, 0);
    for (std::size_t i = 0; i < system.particles.size(); ++i) {
      const int l = system.particles.layer[i];
      if (system.particles.frozen[i] || l < 0 || l >= geometry.layers) continue;
      result.layer_z[l] += system.particles.position[i].z;
      ++count[l];
    }
    for (int l = 0; l < geometry.layers; ++l) result.layer_z[l] /= std::max(count[l], 1);
  }

  // Excitation.
  auto& p = system.particles;
  for (std::size_t i = 0; i < p.size(); ++i) {
    if (!p.frozen[i] && p.layer[i] == config.wave.excited_layer) {
      p.velocity[i].z = config.wave.velocity;
      result.injected_energy += 0.5 * p.mass[i] * config.wave.velocity * config.wave.velocity;
    }
  }

  // The counts validate() checked (one home, io/config): throws Error if they do not fit.
  const std::int64_t steps = wave_steps(config);
  const std::int64_t every = sample_every(config);
  result.sample_interval = every * dt;
  result.steps = steps;
  Recorder recorder(geometry, static_cast<std::size_t>(wave_samples(config)));
  recorder.sample(system, sample, 0.0);  // the kick changes velocities only

  std::int64_t first_step = 1;
  const std::string config_toml = to_toml(config);
  if (options.resume) {
    const Checkpoint checkpoint = load_checkpoint(options.checkpoint);
    if (checkpoint.config_toml != config_toml) {
      throw Error(fmt::format("--resume: {} was written for another configuration; resume with the case it was made "
                              "from, or start afresh without --resume", options.checkpoint.string()));
    }
    if (checkpoint.step > steps || checkpoint.recording.layers != geometry.layers) {
      throw Error(fmt::format("--resume: {} does not fit this run (step {} of {})", options.checkpoint.string(),
                              checkpoint.step, steps));
    }
    restore_checkpoint(checkpoint, system, options.checkpoint.string());
    recorder.restore(checkpoint.recording);
    first_step = checkpoint.step + 1;
    progress.note(fmt::format("resuming {} at step {} of {} (t = {:.6g} s)", config.name, checkpoint.step, steps,
                              checkpoint.step * dt));
  }
  // Checkpoints fall on sampling steps, right after the blow-up check: a checkpoint is a good state.
  const std::int64_t checkpoint_every =
      options.checkpoint_every > 0 ? ((options.checkpoint_every + every - 1) / every) * every : 0;
  // Output inside the loop (checkpoints, VTK frames) is timed apart from the stepping.
  double output_seconds = 0.0;
  auto timed = [&output_seconds](auto&& write) {
    const auto t0 = std::chrono::steady_clock::now();
    write();
    output_seconds += std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  };
  // VTK frames: per-particle stress with each particle's share of its layer, Lx Ly d / (nx ny)
  VtkRecorder vtk(options.vtk, dt, geometry.volume / (static_cast<double>(config.packing.nx) * config.packing.ny));
  if (!options.resume) vtk.at_step(system, 0);  // the state just after the kick

  // With several MPI ranks, each steps its slab from here on and the whole system is let go.
  const Communicator single_process;
  const Communicator& comm = options.comm ? *options.comm : single_process;
  const std::size_t total_particles = system.particles.size();
  std::optional<SlabDomain> domain;
  if (comm.distributed()) {
    if (vtk.enabled()) {
      throw Error("--vtk-times/--vtk-every/--vtk-contacts: VTK frames are written by single-process runs only; "
                  "run without mpirun, or without the VTK options");
    }
    domain.emplace(comm, system);
    system = System{};
  }
  result.ranks = comm.size();
  LayerSums sums;

  auto write_checkpoint = [&](std::int64_t step) {
    timed([&] {
      if (!domain) {
        save_checkpoint(options.checkpoint, system, recorder.recording(), step, config_toml, options.packing_file);
        return;
      }
      // the same file as one process writes: the whole state in global order, from the root
      SlabDomain::State state = domain->gather();
      on_root(comm, [&] {
        Checkpoint c;
        c.config_toml = config_toml;
        c.packing_file = options.packing_file;
        c.step = step;
        c.position = std::move(state.position);
        c.velocity = std::move(state.velocity);
        c.force = std::move(state.force);
        c.recording = recorder.recording();
        save_checkpoint(options.checkpoint, c);
      });
    });
  };

  // A blow-up: the total energy grows past what is there (at rest plus injected) by 1000x the
  // injected energy plus 1e-6 of a scale that does not vanish without a kick (the energy at rest,
  // plus the injected, plus one lattice contact's pre-compression energy k delta^2 / 2): the
  // rounding noise of the total is ~1e-16 of that per term, and an unstable step grows the energy
  // exponentially, past this within a few dozen steps.
  const double delta = config.packing.overlap();
  const double energy_scale =
      std::abs(result.elastic_energy0) + result.injected_energy + 0.5 * config.contact.stiffness * delta * delta;
  const double runaway = result.elastic_energy0 + 1e3 * result.injected_energy + 1e-6 * energy_scale;
  progress.begin(fmt::format("wave {}", config.name), steps, "steps");
  const auto start = std::chrono::steady_clock::now();
  const double communication_before = comm.communication_seconds();
  for (std::int64_t step = first_step; step <= steps; ++step) {
    const bool sampling = step % every == 0;
    const bool stop_here = options.stop && options.stop->load(std::memory_order_relaxed);
    bool stop = stop_here;
    const bool checkpointing = !options.checkpoint.empty() && checkpoint_every > 0;
    // Nothing reads the state after this step (no frame, checkpoint, stop or end): the force
    // pass may do the next step's opening kick too (the same numbers, one pass fewer). A sample
    // takes the closed step's velocities from that pass, which sums them before the second kick.
    const bool next_step_follows = step < steps && !stop_here && !vtk.due(step) &&
                                   !(checkpointing && step % checkpoint_every == 0);
    if (domain) {
      // any rank's request stops all
      stop = domain->step(dt, sampling ? &sample : nullptr, stop_here, next_step_follows);
    } else {
      velocity_verlet_step(system, dt, sampling ? &sample : nullptr, next_step_follows);
    }
    if (sampling) {
      if (domain) {
        domain->layer_sums(sample, geometry.layers, sums);
        recorder.append(sums, step * dt);
      } else {
        recorder.sample(system, sample, step * dt);
      }
      const auto& r = recorder.recording();
      const double total = r.kinetic.back() + r.elastic.back();
      if (!std::isfinite(total) || total > runaway) {
        throw InstabilityError(fmt::format(
            "the wave run of '{}' blew up at t = {:.6g} s (step {}): total energy {:.4g} J against {:.4g} J at rest plus "
            "{:.4g} J injected; worst at {}. {}",
            config.name, step * dt, step, total, result.elastic_energy0, result.injected_energy,
            locate_blow_up(domain ? domain->system().particles : p), instability_advice(config)));
      }
    }
    if (vtk.enabled()) timed([&] { vtk.at_step(system, step); });
    if (step % 256 == 0) progress.update(step);
    if (checkpointing && step % checkpoint_every == 0 && step < steps) write_checkpoint(step);
    if (stop) {
      if (!options.checkpoint.empty()) write_checkpoint(step);
      throw Interrupted(fmt::format("stopped by {} at step {} of {} (t = {:.6g} s){}", stop_signal_name(), step, steps, step * dt,
                                    options.checkpoint.empty() ? ""
                                                               : fmt::format("; checkpoint {} written: continue "
                                                                             "with the same command and --resume",
                                                                             options.checkpoint.string())));
    }
  }
  result.output_seconds = output_seconds;
  result.stepping_seconds =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count() - output_seconds;
  result.communication_seconds = comm.communication_seconds() - communication_before;
  result.neighbour_builds = domain ? domain->system().neighbours.builds() : system.neighbours.builds();
  result.recording = std::move(recorder.recording());
  progress.end(fmt::format("{} steps, {} samples, {:.3g} ns per particle-step", steps, result.recording.samples(),
                           1e9 * result.stepping_seconds / (static_cast<double>(steps) * total_particles)));
  return result;
}

}  // namespace granwave
