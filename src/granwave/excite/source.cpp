#include "granwave/excite/source.hpp"

#include <cmath>

namespace granwave {

namespace {
double& component(Vec3& v, int axis) { return axis == 0 ? v.x : axis == 1 ? v.y : v.z; }
}  // namespace

double kick_layer(Particles& p, int layer, int axis, double v0) {
  double injected = 0.0;
  for (std::size_t i = 0; i < p.size(); ++i) {
    if (!p.frozen[i] && p.layer[i] == layer) {
      component(p.velocity[i], axis) = v0;
      injected += 0.5 * p.mass[i] * v0 * v0;
    }
  }
  return injected;
}

double spin_layer(Particles& p, int layer, int axis, double v0) {
  double injected = 0.0;
  for (std::size_t i = 0; i < p.size(); ++i) {
    if (!p.frozen[i] && p.layer[i] == layer) {
      const double w = v0 / p.radius[i];
      component(p.angular_velocity[i], axis) = w;
      injected += 0.5 * p.inertia(i) * w * w;
    }
  }
  return injected;
}

double layer_spin_energy(const Particles& p, int layer, double speed) {
  double energy = 0.0;
  for (std::size_t i = 0; i < p.size(); ++i)
    if (!p.frozen[i] && p.layer[i] == layer) energy += 0.5 * p.inertia(i) * speed * speed / (p.radius[i] * p.radius[i]);
  return energy;
}

double layer_kinetic_energy(const Particles& p, int layer, double speed) {
  double energy = 0.0;
  for (std::size_t i = 0; i < p.size(); ++i)
    if (!p.frozen[i] && p.layer[i] == layer) energy += 0.5 * p.mass[i] * speed * speed;
  return energy;
}

SourceDrive::SourceDrive(const Pulse& pulse, int layer, int axis, double dt, bool spin)
    : pulse_(pulse), layer_(layer), axis_(axis), dt_(dt), spin_(spin) {
  // the first step that starts at or after the pulse's end: (step - 1) dt >= duration
  if (pulse_.driven()) release_step_ = static_cast<std::int64_t>(std::ceil(pulse_.duration() / dt_ - 1e-9)) + 1;
}

void SourceDrive::before_step(System& system, std::int64_t step) const {
  Particles& p = system.particles;
  const bool release = step >= release_step_;
  const double v = release ? 0.0 : pulse_.velocity((static_cast<double>(step) - 0.5) * dt_);
  for (std::size_t i = 0; i < system.owned(); ++i) {
    if (p.frozen[i] || p.layer[i] != layer_) continue;
    if (spin_) {
      p.inv_inertia[i] = release ? 1.0 / p.inertia(i) : 0.0;
      p.angular_velocity[i] = Vec3{};
      component(p.angular_velocity[i], axis_) = v / p.radius[i];
      continue;
    }
    p.inv_mass[i] = release ? 1.0 / p.mass[i] : 0.0;
    p.velocity[i] = Vec3{};
    component(p.velocity[i], axis_) = v;
  }
}

}  // namespace granwave
