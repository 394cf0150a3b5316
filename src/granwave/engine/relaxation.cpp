#include "granwave/engine/relaxation.hpp"

#include <algorithm>
#include <cmath>

#include "granwave/engine/integrator.hpp"
#include "granwave/engine/pair_walk.hpp"

namespace granwave {

namespace {

struct Measure {
  double residual_ratio, kinetic_ratio, mean_force;
};

Measure measure(System& system) {
  const auto& p = system.particles;
  const double mean_force = mean_contact_force(system);
  double kinetic = 0.0;
  std::size_t mobile = 0;
  for (std::size_t i = 0; i < p.size(); ++i) {
    if (p.frozen[i]) continue;
    kinetic += 0.5 * p.mass[i] * norm2(p.velocity[i]);
    ++mobile;
  }
  // the elastic energy of a contact carrying the mean force (R*: of two spheres of the first radius)
  const double scale_energy = p.size() ? system.law.normal_energy_at_force(mean_force, 0.5 * p.radius[0]) : 0.0;
  Measure m{};
  m.mean_force = mean_force;
  m.residual_ratio = mean_force > 0 ? max_residual_force(p) / mean_force : 0.0;
  m.kinetic_ratio = (mobile && scale_energy > 0) ? kinetic / mobile / scale_energy : 0.0;
  return m;
}

}  // namespace

double max_residual_force(const Particles& particles) {
  double m2 = 0.0;
  for (std::size_t p = 0; p < particles.size(); ++p) {
    if (particles.frozen[p]) continue;
    m2 = std::max(m2, norm2(particles.force[p]));
  }
  return std::sqrt(m2);
}

RelaxationReport relax_fire(System& system, const RelaxationSettings& settings,
                            const std::function<void(std::int64_t, double)>& progress) {
  constexpr int kMinStepsBeforeGrowth = 5;
  constexpr double kGrow = 1.1, kShrink = 0.5, kAlphaStart = 0.1, kAlphaShrink = 0.99;
  const double dt_max = 10.0 * settings.time_step;

  auto& p = system.particles;
  const std::size_t n = p.size();
  double dt = settings.time_step;
  double alpha = kAlphaStart;
  int positive_steps = 0;

  // Start from rest; the tangential law plays no role at equilibrium of frictionless packings,
  // and rotations are left untouched (no torques without tangential forces).
  for (auto& v : p.velocity) v = Vec3{};
  prepare_forces(system, dt, nullptr, /*snapshot=*/false);

  RelaxationReport report;
  for (std::int64_t step = 0; step < settings.max_steps; ++step) {
    if (step % settings.check_interval == 0) {
      bool satisfied = true;
      if (settings.at_check && settings.at_check(system, &satisfied)) prepare_forces(system, dt, nullptr, /*snapshot=*/false);
      const Measure m = measure(system);
      report.residual_ratio = m.residual_ratio;
      report.kinetic_ratio = m.kinetic_ratio;
      report.mean_contact_force = m.mean_force;
      report.steps = step;
      if (progress) progress(step, m.residual_ratio);
      if (settings.unjammed_force > 0.0 && m.mean_force < settings.unjammed_force) {
        report.converged = report.unjammed = true;
        break;
      }
      if (satisfied && m.residual_ratio <= settings.force_tolerance && m.kinetic_ratio <= settings.kinetic_tolerance) {
        report.converged = true;
        break;
      }
    }
    // FIRE mixing, with global norms over the mobile degrees of freedom.
    double power = 0.0, v2 = 0.0, f2 = 0.0;
    for (std::size_t i = 0; i < n; ++i) {
      if (p.frozen[i]) continue;
      power += dot(p.force[i], p.velocity[i]);
      v2 += norm2(p.velocity[i]);
      f2 += norm2(p.force[i]);
    }
    if (v2 == 0.0) {
      // at rest (start, or just after a stop): nothing to steer
    } else if (power > 0.0) {
      const double scale = f2 > 0.0 ? alpha * std::sqrt(v2 / f2) : 0.0;
      for (std::size_t i = 0; i < n; ++i) {
        if (p.frozen[i]) continue;
        p.velocity[i] = (1.0 - alpha) * p.velocity[i] + scale * p.force[i];
      }
      if (++positive_steps > kMinStepsBeforeGrowth) {
        dt = std::min(dt * kGrow, dt_max);
        alpha *= kAlphaShrink;
      }
    } else {
      for (std::size_t i = 0; i < n; ++i)
        if (!p.frozen[i]) p.velocity[i] = Vec3{};
      dt *= kShrink;
      alpha = kAlphaStart;
      positive_steps = 0;
    }
    velocity_verlet_step(system, dt);
    report.steps = step + 1;
  }
  if (!report.converged) {
    const Measure m = measure(system);
    report.residual_ratio = m.residual_ratio;
    report.kinetic_ratio = m.kinetic_ratio;
    report.mean_contact_force = m.mean_force;
    // (a condition of at_check is only known at a check)
    report.converged = !settings.at_check && m.residual_ratio <= settings.force_tolerance && m.kinetic_ratio <= settings.kinetic_tolerance;
  }
  for (auto& v : p.velocity) v = Vec3{};
  for (auto& w : p.angular_velocity) w = Vec3{};
  return report;
}

}  // namespace granwave
