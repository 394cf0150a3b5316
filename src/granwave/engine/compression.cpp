#include "granwave/engine/compression.hpp"

#include <algorithm>
#include <cmath>
#include <fmt/format.h>
#include <numbers>

#include "granwave/core/error.hpp"
#include "granwave/core/sphere.hpp"
#include "granwave/engine/pair_walk.hpp"

namespace granwave {

double volume_fraction(const System& system) {
  double volume = 0.0;
  for (const double r : system.particles.radius) volume += 4.0 / 3.0 * std::numbers::pi * r * r * r;
  return volume / system.box.volume();
}

namespace {

struct PressureAndBulk {
  double pressure = 0.0;  // (1/3V) sum_c f_n l_c [Pa]
  double bulk = 0.0;      // the affine bulk modulus (1/9V) sum_c k_n l_c^2 [Pa]
};

PressureAndBulk pressure_and_bulk(const System& system) {
  const auto& p = system.particles;
  double virial = 0.0, stiffness = 0.0;
  for_each_listed_pair(system, [&](const ListedPair& pair) {
    if (pair.overlap <= 0.0) return;
    const ContactPair contact{pair.overlap, reduced(p.radius[pair.a], p.radius[pair.b]), reduced(p.mass[pair.a], p.mass[pair.b])};
    virial += system.law.normal_force(contact) * pair.distance;
    stiffness += system.law.normal_stiffness(contact) * pair.distance * pair.distance;
  });
  const double volume = system.box.volume();
  return {virial / (3.0 * volume), stiffness / (9.0 * volume)};
}

}  // namespace

double virial_pressure(const System& system) { return pressure_and_bulk(system).pressure; }

void scale_box(System& system, double factor) {
  Box& box = system.box;
  for (auto& x : system.particles.position) x = box.lo + factor * (x - box.lo);
  box.hi = box.lo + factor * (box.hi - box.lo);
}

namespace {

// The largest overlap among the listed pairs [m], and that pair's effective radius R*.
double largest_overlap(const System& system, double* effective_radius) {
  double largest = 0.0;
  *effective_radius = system.particles.size() ? system.particles.radius[0] : 0.0;
  for_each_listed_pair(system, [&](const ListedPair& pair) {
    if (pair.overlap > largest) {
      largest = pair.overlap;
      *effective_radius = reduced(system.particles.radius[pair.a], system.particles.radius[pair.b]);
    }
  });
  return largest;
}

class Compressor {
 public:
  Compressor(System& system, const CompressionSettings& settings, const std::function<void(int, double, double)>& progress)
      : system_(system), settings_(settings), progress_(progress) {
    double m_min = HUGE_VAL;
    for (const double m : system.particles.mass) m_min = std::min(m_min, m);
    lightest_ = m_min;
  }

  // Scales the box to `phi`, relaxes it (to the final tolerances with `final`), returns p [Pa].
  double evaluate(double phi, bool final) {
    if (report_.evaluations >= settings_.max_evaluations)
      throw Error(fmt::format("the compression relaxed {} boxes without reaching its target (last: phi = {:.6g}, p = {:.6g} Pa): "
                              "the packing does not jam; narrow the size distribution (packing.radius_spread, sieve_curve)",
                              settings_.max_evaluations, volume_fraction(system_), report_.pressure));
    scale_box(system_, std::cbrt(volume_fraction(system_) / phi));
    RelaxationSettings relax = settings_.relaxation;
    if (!final) {
      relax.force_tolerance = std::max(relax.force_tolerance, 1e-6);
      relax.kinetic_tolerance = std::max(relax.kinetic_tolerance, 1e-12);
    }
    relax.unjammed_force = 1e-4 * settings_.force_scale;
    relax.time_step = time_step();
    const RelaxationReport r = relax_fire(system_, relax);
    if (!r.converged)
      throw Error(fmt::format("the compression's relaxation at phi = {:.6g} did not converge in relaxation.max_steps = {} FIRE steps "
                              "(residual {:.3g} x the mean contact force); raise relaxation.max_steps",
                              phi, relax.max_steps, r.residual_ratio));
    record(r);
    return report_.pressure;
  }

  CompressionReport to_pressure() {
    const double target = settings_.target_pressure;
    // up to jamming, by steps in phi
    double phi = volume_fraction(system_), p = 0.0;
    while (!(p > 0.0)) {
      phi += phi < 0.6 ? 0.02 : 0.005;
      p = evaluate(phi, false);
    }
    // The barostat: FIRE with the box as a degree of freedom (at_check), from this jammed state.
    RelaxationSettings relax = settings_.relaxation;
    relax.time_step = time_step();
    relax.at_check = [&](System& system, bool* satisfied) { return barostat(system, satisfied); };
    const RelaxationReport r = relax_fire(system_, relax);
    if (!r.converged) {
      // Overlaps are differences of centre distances: rounding leaves each force a relative
      // error of about 2^-52 x (box side / mean overlap), under which no residual falls.
      const double floor = 0x1.0p-52 * system_.box.length(0) / mean_overlap();
      const std::string advice = floor > 0.1 * relax.force_tolerance
                                     ? fmt::format("; at this pressure the rounding of the overlaps leaves a residual of about {:.1g}: raise "
                                                   "relaxation.force_tolerance above it, or the pressure", floor)
                                     : "; raise relaxation.max_steps";
      throw Error(fmt::format("the compression did not settle at packing.target_pressure = {:.6g} Pa within relaxation.max_steps = {} FIRE "
                              "steps (p = {:.6g} Pa, residual {:.3g} x the mean contact force){}",
                              target, relax.max_steps, virial_pressure(system_), r.residual_ratio, advice));
    }
    record(r);
    report_.converged = true;
    return report_;
  }

  CompressionReport to_volume_fraction() {
    const double target = settings_.target_volume_fraction;
    double phi = volume_fraction(system_);
    while (phi < target) {
      phi = std::min(target, phi + (phi < 0.6 ? 0.02 : 0.005));
      evaluate(phi, phi == target);
    }
    if (!(phi == target)) evaluate(target, true);
    if (report_.pressure == 0.0)
      throw Error(fmt::format("packing.target_volume_fraction = {:.6g}: the packing is not jammed there (no force network after "
                              "relaxation); raise target_volume_fraction, or give packing.target_pressure", target));
    report_.converged = true;
    return report_;
  }

 private:
  // A relaxed box into the report (p = 0 where FIRE stopped it as unjammed), and its progress.
  void record(const RelaxationReport& r) {
    ++report_.evaluations;
    report_.fire_steps += r.steps;
    report_.volume_fraction = volume_fraction(system_);
    report_.pressure = r.unjammed ? 0.0 : virial_pressure(system_);
    report_.final_relaxation = r;
    if (progress_) progress_(report_.evaluations, report_.volume_fraction, report_.pressure);
  }

  // p and the affine bulk modulus B = (1/9V) sum_c k_c l_c^2 from the listed pairs; where p is
  // more than half the tolerance off the target, the box is scaled by
  // exp(0.1 (p - p_t) / (3 B)) (B at least the target's estimate; the strain at most 1e-3): the
  // pressure relaxes towards the target by about a tenth a check.
  bool barostat(System& system, bool* satisfied) {
    const PressureAndBulk state = pressure_and_bulk(system);
    const double target = settings_.target_pressure, pressure = state.pressure;
    const double bulk = std::max(state.bulk, settings_.bulk_modulus_scale);
    const double error = pressure / target - 1.0;
    *satisfied = std::abs(error) <= settings_.pressure_tolerance;
    if (std::abs(error) <= 0.5 * settings_.pressure_tolerance) return false;
    const double strain = std::clamp(0.1 * (pressure - target) / (3.0 * bulk), -1e-3, 1e-3);
    scale_box(system, std::exp(strain));
    return true;
  }

  double mean_overlap() const {
    double sum = 0.0;
    std::size_t count = 0;
    for_each_listed_pair(system_, [&](const ListedPair& pair) {
      if (pair.overlap > 0.0) sum += pair.overlap, ++count;
    });
    return count ? sum / count : HUGE_VAL;
  }

  // FIRE's initial step: 0.03 sqrt(m_min / k) at the stiffer of the reference contact and the
  // present largest overlap (the Hertz stiffness grows as its square root).
  double time_step() {
    prepare_forces(system_, settings_.relaxation.time_step, nullptr, /*snapshot=*/false);
    double radius = 0.0;
    const double overlap = largest_overlap(system_, &radius);
    const double k = overlap > 0.0 ? system_.law.normal_stiffness({overlap, radius, lightest_}) : 0.0;
    const double reference = settings_.relaxation.time_step;
    const double step = k > 0.0 ? 0.03 * std::sqrt(lightest_ / k) : reference;
    return std::min(reference, step);
  }

  System& system_;
  const CompressionSettings& settings_;
  const std::function<void(int, double, double)>& progress_;
  double lightest_ = 0.0;
  CompressionReport report_;
};

}  // namespace

CompressionReport compress_isotropic(System& system, const CompressionSettings& settings,
                                     const std::function<void(int, double, double)>& progress) {
  if (!system.box.periodic[0] || !system.box.periodic[1] || !system.box.periodic[2])
    throw Error("compress_isotropic: the box must be periodic along x, y and z (the packing is cut into slabs afterwards)");
  if ((settings.target_pressure > 0.0) == (settings.target_volume_fraction > 0.0))
    throw Error("compress_isotropic: give exactly one of target_pressure and target_volume_fraction");
  Compressor compressor(system, settings, progress);
  return settings.target_pressure > 0.0 ? compressor.to_pressure() : compressor.to_volume_fraction();
}

}  // namespace granwave
