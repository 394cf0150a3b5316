#include "granwave/study/wave_experiment.hpp"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <fmt/format.h>
#include <optional>
#include <vector>

#include "granwave/core/error.hpp"
#include "granwave/core/stop.hpp"
#include "granwave/engine/integrator.hpp"
#include "granwave/excite/source.hpp"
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

// The mean z of each mobile layer's particles [m].
std::vector<double> mean_layer_heights(const Particles& p, int layers) {
  std::vector<double> z(layers, 0.0);
  std::vector<int> count(layers, 0);
  for (std::size_t i = 0; i < p.size(); ++i) {
    const int l = p.layer[i];
    if (p.frozen[i] || l < 0 || l >= layers) continue;
    z[l] += p.position[i].z;
    ++count[l];
  }
  for (int l = 0; l < layers; ++l) z[l] /= std::max(count[l], 1);
  return z;
}

// The state at rest, from the force pass that sampled it: stresses, energy, coordination, the
// contact network (when asked for) and the heights of the layers.
void record_equilibrium(const System& system, const ForceSample& sample, const LayerGeometry& geometry,
                        bool contact_network, WaveResult& result) {
  result.equilibrium_stress = sample.layer_stress;
  result.mean_equilibrium_stress = mean_layer_stress(sample);
  result.sigma_zz0 = result.mean_equilibrium_stress[8];
  result.elastic_energy0 = sample.elastic_energy;
  result.coordination_number = coordination_number(system);
  if (contact_network) result.network = extract_contact_network(system, geometry.volume * geometry.layers);
  result.layer_z = mean_layer_heights(system.particles, geometry.layers);
}

// --resume: the state and the samples of the checkpoint, which must be of this case and run.
// Returns the first step still to do.
std::int64_t resume_from_checkpoint(const std::filesystem::path& path, const Config& config,
                                    const std::string& config_toml, std::int64_t steps, int layers, System& system,
                                    Recorder& recorder, Progress& progress) {
  const double dt = config.wave.time_step;
  Checkpoint checkpoint = load_checkpoint(path);
  if (checkpoint.config_toml != config_toml) {
    throw Error(fmt::format("--resume: {} was written for another configuration; resume with the case it was made "
                            "from, or start afresh without --resume", path.string()));
  }
  if (checkpoint.step > steps || checkpoint.recording.layers != layers) {
    throw Error(fmt::format("--resume: {} does not fit this run (step {} of {})", path.string(),
                            checkpoint.step, steps));
  }
  const std::int64_t step = checkpoint.step;
  recorder.restore(checkpoint.recording);
  restore_checkpoint(std::move(checkpoint), system, path.string());  // (its arrays moved, not copied)
  progress.note(fmt::format("resuming {} at step {} of {} (t = {:.6g} s)", config.name, step, steps, step * dt));
  return step + 1;
}

// A blow-up: the total energy grows past what is there (at rest plus injected) by 1000x the
// injected energy plus 1e-6 of a scale that does not vanish without a kick (the energy at rest,
// plus the injected, plus one lattice contact's pre-compression energy k delta^2 / 2): the
// rounding noise of the total is ~1e-16 of that per term, and an unstable step grows the energy
// exponentially, past this within a few dozen steps. Returns that bound [J].
double runaway_energy(const Config& config, const WaveResult& result) {
  const double delta = config.packing.overlap();
  const double energy_scale =
      std::abs(result.elastic_energy0) + result.injected_energy + 0.5 * config.contact.stiffness * delta * delta;
  return result.elastic_energy0 + 1e3 * result.injected_energy + 1e-6 * energy_scale;
}

// The time stepping after the kick (or with the pulse's drive in its first steps): in one process, or, with several MPI ranks, each rank its
// slab (the whole system is let go), with the samples, checkpoints, VTK frames and stop
// requests that fall between the steps.
class WaveStepping {
 public:
  WaveStepping(System& system, ForceSample& sample, Recorder& recorder, const LayerGeometry& geometry,
               const Config& config, const WaveOptions& options, const std::string& config_toml)
      : system_(system), sample_(sample), recorder_(recorder), geometry_(geometry), config_(config),
        options_(options), config_toml_(config_toml), dt_(config.wave.time_step), every_(sample_every(config)),
        drive_(wave_pulse(config), config.wave.excited_layer, source_axis(config), config.wave.time_step, source_spins(config)),
        // Checkpoints fall on sampling steps, right after the blow-up check: a checkpoint is a good state.
        checkpoint_every_(options.checkpoint_every > 0 ? ((options.checkpoint_every + every_ - 1) / every_) * every_ : 0),
        // VTK frames: per-particle stress with each particle's share of its layer, Lx Ly d / (nx ny),
        // a random packing's box tiled copies x copies times across
        vtk_(options.vtk, dt_, geometry.volume / (static_cast<double>(config.packing.nx) * config.packing.ny *
                                                  config.packing.copies * config.packing.copies),
             options.comm),
        comm_(options.comm ? *options.comm : single_process_) {
    if (comm_.distributed()) {
      domain_.emplace(comm_, system_);
      system_ = System{};
    }
    if (!options.resume) write_vtk(0);  // the state just after the kick
  }

  int ranks() const { return comm_.size(); }

  // Steps first_step .. steps and fills the timings and counts of `result`. Throws
  // InstabilityError when the energy runs away, Interrupted on a stop request (after a checkpoint).
  void run(std::int64_t first_step, std::int64_t steps, WaveResult& result, Progress& progress) {
    const double runaway = runaway_energy(config_, result);
    progress.begin(fmt::format("wave {}", config_.name), steps, "steps");
    const auto start = std::chrono::steady_clock::now();
    const double communication_before = comm_.communication_seconds();
    for (std::int64_t step = first_step; step <= steps; ++step) {
      if (drive_.acts_before(step)) drive_.before_step(domain_ ? domain_->system_between_steps() : system_, step);
      const bool sampling = step % every_ == 0;
      const bool stop_here = options_.stop && options_.stop->load(std::memory_order_relaxed);
      const bool checkpointing = !options_.checkpoint.empty() && checkpoint_every_ > 0;
      // Nothing reads the state after this step (no frame, checkpoint, stop or end): the force
      // pass may do the next step's opening kick too (the same numbers, one pass fewer). A sample
      // takes the closed step's velocities from that pass, which sums them before the second kick.
      const bool next_step_follows = step < steps && !stop_here && !vtk_.due(step) &&
                                     !(checkpointing && step % checkpoint_every_ == 0) && drive_.step_may_fuse(step);
      const bool stop = advance(sampling, stop_here, next_step_follows);
      if (sampling) {
        record_sample(step);
        check_energy(step, runaway, result);
      }
      if (vtk_.due(step)) timed([&] { write_vtk(step); });
      if (step % 256 == 0) progress.update(step);
      if (checkpointing && step % checkpoint_every_ == 0 && step < steps) write_checkpoint(step);
      if (stop) stop_at(step, steps);
    }
    result.output_seconds = output_seconds_;
    result.stepping_seconds =
        std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count() - output_seconds_;
    result.communication_seconds = comm_.communication_seconds() - communication_before;
    result.neighbour_builds = domain_ ? domain_->system().neighbours.builds() : system_.neighbours.builds();
  }

 private:
  // One velocity-Verlet step. Returns true when the run must stop after it (any rank's request
  // stops all).
  bool advance(bool sampling, bool stop_here, bool next_step_follows) {
    if (domain_) return domain_->step(dt_, sampling ? &sample_ : nullptr, stop_here, next_step_follows);
    velocity_verlet_step(system_, dt_, sampling ? &sample_ : nullptr, next_step_follows);
    return stop_here;
  }

  void record_sample(std::int64_t step) {
    if (domain_) {
      domain_->layer_sums(sample_, geometry_.layers, sums_);
      recorder_.append(sums_, step * dt_);
    } else {
      recorder_.sample(system_, sample_, step * dt_);
    }
  }

  // Throws InstabilityError when the last sample's total energy is not finite or past `runaway`.
  void check_energy(std::int64_t step, double runaway, const WaveResult& result) const {
    const auto& r = recorder_.recording();
    const double total = r.kinetic.back() + r.elastic.back();
    if (!std::isfinite(total) || total > runaway) {
      throw InstabilityError(fmt::format(
          "the wave run of '{}' blew up at t = {:.6g} s (step {}): total energy {:.4g} J against {:.4g} J at rest plus "
          "{:.4g} J injected; worst at {}. {}",
          config_.name, step * dt_, step, total, result.elastic_energy0, result.injected_energy,
          locate_blow_up(domain_ ? domain_->system().particles : system_.particles), instability_advice(config_)));
    }
  }

  // The VTK frames due at `step` (every rank calls it; under mpirun each rank writes the piece
  // of its slab).
  void write_vtk(std::int64_t step) {
    if (!vtk_.due(step)) return;
    if (!domain_) {
      vtk_.at_step(system_, step);
      return;
    }
    domain_->share_ghost_velocities();  // the dashpot of the pairs across a slab face
    vtk_.at_step(domain_->system_for_output(), step);
  }

  // Output inside the loop (checkpoints, VTK frames) is timed apart from the stepping.
  template <class Write>
  void timed(Write&& write) {
    const auto t0 = std::chrono::steady_clock::now();
    write();
    output_seconds_ += std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  }

  void write_checkpoint(std::int64_t step) {
    timed([&] {
      if (!domain_) {
        save_checkpoint(options_.checkpoint, system_, recorder_.recording(), step, config_toml_, options_.packing_file);
        return;
      }
      // the same file as one process writes: the whole state in global order, from the root
      SlabDomain::State state = domain_->gather();
      on_root(comm_, [&] {
        Checkpoint c;
        c.config_toml = config_toml_;
        c.packing_file = options_.packing_file;
        c.step = step;
        c.position = std::move(state.position);
        c.velocity = std::move(state.velocity);
        c.force = std::move(state.force);
        c.angular_velocity = std::move(state.angular_velocity);
        c.torque = std::move(state.torque);
        c.first = std::move(state.first);
        c.second = std::move(state.second);
        c.history = std::move(state.history);
        c.rolling_history = std::move(state.rolling_history);
        c.recording = recorder_.recording();
        save_checkpoint(options_.checkpoint, c);
      });
    });
  }

  // A stop request: a checkpoint when the run has a checkpoint file, then Interrupted.
  [[noreturn]] void stop_at(std::int64_t step, std::int64_t steps) {
    if (!options_.checkpoint.empty()) write_checkpoint(step);
    throw Interrupted(fmt::format("stopped by {} at step {} of {} (t = {:.6g} s){}", stop_signal_name(), step, steps, step * dt_,
                                  options_.checkpoint.empty() ? ""
                                                              : fmt::format("; checkpoint {} written: continue "
                                                                            "with the same command and --resume",
                                                                            options_.checkpoint.string())));
  }

  System& system_;
  ForceSample& sample_;
  Recorder& recorder_;
  const LayerGeometry& geometry_;
  const Config& config_;
  const WaveOptions& options_;
  const std::string& config_toml_;
  const double dt_;
  const std::int64_t every_;
  const SourceDrive drive_;  // a driven pulse (excite/source.hpp); nothing for a kick
  const std::int64_t checkpoint_every_;
  double output_seconds_ = 0.0;
  VtkRecorder vtk_;
  const Communicator single_process_;
  const Communicator& comm_;
  std::optional<SlabDomain> domain_;
  LayerSums sums_;
};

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
  record_equilibrium(system, sample, geometry, options.contact_network, result);
  // The source: a kick now, or a driven pulse during the first steps (WaveStepping). A pulse's
  // injected_energy is its scale, the excited layer's kinetic energy at the peak velocity.
  const Pulse pulse = wave_pulse(config);
  const int excited = config.wave.excited_layer, axis = source_axis(config);
  const double v0 = config.wave.velocity;
  if (source_spins(config))
    result.injected_energy = pulse.driven() ? layer_spin_energy(system.particles, excited, v0) : spin_layer(system.particles, excited, axis, v0);
  else
    result.injected_energy = pulse.driven() ? layer_kinetic_energy(system.particles, excited, v0) : kick_layer(system.particles, excited, axis, v0);

  // The counts validate() checked (one home, io/config): throws Error if they do not fit.
  const std::int64_t steps = wave_steps(config);
  const std::int64_t every = sample_every(config);
  result.sample_interval = every * dt;
  result.steps = steps;
  Recorder recorder(geometry, static_cast<std::size_t>(wave_samples(config)), system.law.makes_torques());
  recorder.sample(system, sample, 0.0);  // the kick changes velocities only (a pulse starts at rest)

  const std::string config_toml = to_toml(config);
  const std::int64_t first_step =
      options.resume ? resume_from_checkpoint(options.checkpoint, config, config_toml, steps, geometry.layers, system,
                                              recorder, progress)
                     : 1;
  const std::size_t total_particles = system.particles.size();
  WaveStepping stepping(system, sample, recorder, geometry, config, options, config_toml);
  result.ranks = stepping.ranks();
  stepping.run(first_step, steps, result, progress);

  result.recording = std::move(recorder.recording());
  progress.end(fmt::format("{} steps, {} samples, {:.3g} ns per particle-step", steps, result.recording.samples(),
                           1e9 * result.stepping_seconds / (static_cast<double>(steps) * total_particles)));
  return result;
}

}  // namespace granwave
