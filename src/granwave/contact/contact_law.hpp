#pragma once
// The contact law: one normal part, one damping part, one tangential part and one rolling
// part, each a small evaluator type holding its pair formula in one place (force, energy,
// tangent stiffness, what it needs). The law in use is chosen at run time from the config
// (io/config.cpp: contact_law); the force pass turns it into one compiled kernel per
// combination through visit_law, so a part that is switched off costs nothing per contact and
// every combination has a kernel (std::visit is exhaustive: a part without a kernel is a
// compile error, never a silent fallback).
//
// Adding a law part: one header here with its evaluator, one alternative in the variant below,
// one config value in io/config.cpp. The kernels, the theory (stiffness tensor, time scales)
// and the reference tests take it from the evaluator's interface:
//   normal:     force(pair), energy(pair), tangent_stiffness(pair), needs_effective_radius
//   damping:    coefficient(m*, k_n), active, needs_effective_mass
//   tangential: stiffness(pair), update(history, n, slip, F_n, pair), energy(history, pair), active
//   rolling:    update(history, n, v_r, dt, F_n), energy(history), active
#include <string>
#include <utility>
#include <variant>

#include "granwave/contact/damping_viscous.hpp"
#include "granwave/contact/normal_hertz.hpp"
#include "granwave/contact/normal_linear.hpp"
#include "granwave/contact/pair.hpp"
#include "granwave/contact/rolling_sds.hpp"
#include "granwave/contact/tangential_linear.hpp"
#include "granwave/contact/tangential_mindlin.hpp"

namespace granwave {

using NormalPart = std::variant<LinearSpring, HertzSpring>;
using DampingPart = std::variant<NoDamping, ConstantViscous, RestitutionViscous>;
using TangentialPart = std::variant<NoTangential, LinearTangential, MindlinTangential>;
using RollingPart = std::variant<NoRolling, SdsRolling>;

struct ContactLaw {
  NormalPart normal = LinearSpring{};
  DampingPart damping = NoDamping{};
  TangentialPart tangential = NoTangential{};
  RollingPart rolling = NoRolling{};

  bool damped() const { return damping.index() != 0; }
  bool has_tangential() const { return tangential.index() != 0; }
  bool has_rolling() const { return rolling.index() != 0; }
  // Parts that exert torques (the spheres then rotate).
  bool makes_torques() const { return has_tangential() || has_rolling(); }
  // Forces that read velocities (or the spin) cannot be fused with the kicks.
  bool reads_velocities() const { return damped() || has_tangential() || has_rolling(); }
  // A normal spring alone (linear or Hertz): the hand-vectorised kernel's laws, whose forces
  // read neither velocities nor histories.
  bool is_normal_spring_only() const { return !reads_velocities(); }

  // The normal elastic force, energy and tangent stiffness dF/ddelta of a pair.
  double normal_force(const ContactPair& c) const {
    return std::visit([&](const auto& n) { return n.force(c); }, normal);
  }
  double normal_energy(const ContactPair& c) const {
    return std::visit([&](const auto& n) { return n.energy(c); }, normal);
  }
  double normal_stiffness(const ContactPair& c) const {
    return std::visit([&](const auto& n) { return n.tangent_stiffness(c); }, normal);
  }
  double normal_overlap_at_force(double force, double effective_radius) const {
    return std::visit([&](const auto& n) { return n.overlap_at_force(force, effective_radius); }, normal);
  }
  double normal_energy_at_force(double force, double effective_radius) const {
    return std::visit([&](const auto& n) { return n.energy_at_force(force, effective_radius); }, normal);
  }
  // The tangential spring's stiffness k_t of a pair (0 without a tangential part).
  double tangential_stiffness(const ContactPair& c) const {
    return std::visit([&](const auto& t) { return t.stiffness(c); }, tangential);
  }
  // The dashpot coefficient eta of a pair (0 undamped).
  double damping_coefficient(const ContactPair& c) const {
    const double k = normal_stiffness(c);
    return std::visit([&](const auto& d) { return d.coefficient(c.effective_mass, k); }, damping);
  }
  // The tangential spring's energy for a history xi (0 without a tangential part).
  double tangential_energy(const Vec3& history, const ContactPair& c) const {
    return std::visit(
        [&](const auto& t) {
          if constexpr (std::decay_t<decltype(t)>::active) return t.energy(history, c);
          else return 0.0;
        },
        tangential);
  }
  double rolling_energy(const Vec3& history) const {
    return std::visit(
        [&](const auto& r) {
          if constexpr (std::decay_t<decltype(r)>::active) return r.energy(history);
          else return 0.0;
        },
        rolling);
  }
  // "hertz + restitution + mindlin + sds", for messages and file attributes.
  std::string describe() const {
    auto name = [](const auto& v) { return std::visit([](const auto& p) { return std::string(p.name); }, v); };
    return name(normal) + " normal, " + name(damping) + " damping, " + name(tangential) + " tangential, " + name(rolling) +
           " rolling";
  }
};

// Calls f(normal, damping, tangential, rolling) with the concrete part types of the law.
template <class F>
decltype(auto) visit_law(const ContactLaw& law, F&& f) {
  return std::visit(std::forward<F>(f), law.normal, law.damping, law.tangential, law.rolling);
}

}  // namespace granwave
