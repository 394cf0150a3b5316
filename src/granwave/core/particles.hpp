#pragma once
// The spheres, as structure-of-arrays: one array per quantity, indexed by particle.
// No per-particle objects: the hot loop streams these arrays.
#include <cstddef>
#include <cstdint>
#include <numbers>
#include <vector>

#include "granwave/core/sphere.hpp"
#include "granwave/core/vec3.hpp"

namespace granwave {

struct Particles {
  std::vector<Vec3> position;          // [m]
  std::vector<Vec3> velocity;          // [m/s]
  std::vector<Vec3> angular_velocity;  // [rad/s]          } rotations: empty when dropped
  std::vector<Vec3> force;             // [N], from the last force pass
  std::vector<Vec3> torque;            // [N m]            }
  std::vector<double> radius;          // [m]
  std::vector<double> mass;            // [kg]
  std::vector<double> inv_mass;        // [1/kg]; 0 for frozen particles
  std::vector<double> inv_inertia;     // [1/(kg m^2)]; 0 for frozen particles   } (rotations)
  std::vector<std::int32_t> layer;     // lattice layer index along z (-1, nz: boundary layers)
  std::vector<std::uint8_t> frozen;    // 1: held immobile (boundary layer)

  std::size_t size() const { return position.size(); }

  // Rotational state (angular velocity, torque, inverse inertia): kept by default; a run whose
  // contact law exerts no torque drops it, which saves 56 bytes a particle. Without it the
  // spheres do not rotate and their rotational energy is zero.
  bool has_rotations() const { return !inv_inertia.empty() || position.empty(); }
  void drop_rotations() {
    std::vector<Vec3>().swap(angular_velocity);
    std::vector<Vec3>().swap(torque);
    std::vector<double>().swap(inv_inertia);
  }

  // Room for n particles in every array (so that adding them does not over-allocate).
  void reserve(std::size_t n) {
    position.reserve(n), velocity.reserve(n), angular_velocity.reserve(n), force.reserve(n), torque.reserve(n);
    radius.reserve(n), mass.reserve(n), inv_mass.reserve(n), inv_inertia.reserve(n), layer.reserve(n), frozen.reserve(n);
  }

  // Appends a solid sphere of the given radius and density at rest.
  void add(const Vec3& p, double r, double density, std::int32_t layer_index, bool is_frozen) {
    const double m = sphere_mass(r, density);
    const double inertia = sphere_inertia(m, r);
    const bool rotations = has_rotations();
    position.push_back(p);
    velocity.push_back({});
    force.push_back({});
    radius.push_back(r);
    mass.push_back(m);
    inv_mass.push_back(is_frozen ? 0.0 : 1.0 / m);
    if (rotations) {
      angular_velocity.push_back({});
      torque.push_back({});
      inv_inertia.push_back(is_frozen ? 0.0 : 1.0 / inertia);
    }
    layer.push_back(layer_index);
    frozen.push_back(is_frozen ? 1 : 0);
  }

  double inertia(std::size_t i) const { return sphere_inertia(mass[i], radius[i]); }
};

}  // namespace granwave
