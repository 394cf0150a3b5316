#pragma once
// Small builders shared by the tests.
#include <cmath>
#include <functional>
#include <numbers>
#include <string>

#include "granwave/core/error.hpp"

#include "granwave/core/sphere.hpp"
#include "granwave/engine/force_pass.hpp"
#include "granwave/engine/integrator.hpp"
#include "granwave/engine/system.hpp"
#include "granwave/io/config.hpp"

namespace granwave::test {

// The tests' sphere mass is granwave's own (core/sphere.hpp).
using granwave::sphere_mass;

// Two spheres in an open (non-periodic) box, no contact law parts beyond `law`.
inline System two_spheres(const ContactLaw& law, double radius, double density, Vec3 xa, Vec3 xb, Vec3 va, Vec3 vb,
                          double skin) {
  System s;
  s.particles.add(xa, radius, density, 0, false);
  s.particles.add(xb, radius, density, 0, false);
  s.particles.velocity[0] = va;
  s.particles.velocity[1] = vb;
  s.box.lo = {-1, -1, -1};
  s.box.hi = {1, 1, 1};
  s.box.periodic = {false, false, false};
  s.law = law;
  s.neighbours = NeighbourList(skin);
  return s;
}

// The message of the Error that `f` throws ("" if none).
inline std::string error_of(const std::function<void()>& f) {
  try {
    f();
  } catch (const Error& e) {
    return e.what();
  }
  return "";
}

// A small reference-like case (4 x 4 layers), quiet and quick.
inline Config small_case(int layers, double polydispersity = 0.0) {
  Config c;
  c.name = "test";
  c.packing.layers = layers;
  c.packing.polydispersity = polydispersity;
  return c;
}

}  // namespace granwave::test
