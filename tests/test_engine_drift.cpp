// The engine room's stepping and neighbour-list safety: a sphere that leaves the box through a
// periodic face is wrapped back at once (plain steps and fused ones), and in a hot granular gas
// with frequent rebuilds the list holds every touching pair after every step and the force pass
// gives the pair forces of a brute-force search (no list, minimum image).
#include <gtest/gtest.h>

#include "test_random.hpp"

#include <cmath>
#include <ostream>
#include <cstdint>
#include <string>
#include <vector>

#include "granwave/engine/force_pass.hpp"
#include "granwave/engine/integrator.hpp"
#include "granwave/engine/system.hpp"

using namespace granwave;

namespace {

constexpr double kRadius = 1e-3;
constexpr double kDensity = 2500.0;

// Deterministic uniform numbers in [0, 1) (splitmix64).
struct Random {
  std::uint64_t state;
  double operator()() {
    return test::splitmix_unit(state);
  }
};

// 4 x 4 spheres at rest, far apart, in a box periodic along x and y.
System sparse_layer() {
  System s;
  s.box.lo = {0.0, 0.0, -0.01};
  s.box.hi = {0.04, 0.04, 0.01};
  s.box.periodic = {true, true, false};
  for (int iy = 0; iy < 4; ++iy)
    for (int ix = 0; ix < 4; ++ix) s.particles.add({0.005 + 0.01 * ix, 0.005 + 0.01 * iy, 0.0}, kRadius, kDensity, 0, false);
  s.particles.drop_rotations();
  s.law.normal = LinearSpring{1e5};
  s.neighbours = NeighbourList(0.2 * kRadius);
  return s;
}

bool inside(const System& s, std::size_t p) {
  for (int a = 0; a < 2; ++a)
    if (s.particles.position[p][a] < s.box.lo[a] || s.particles.position[p][a] >= s.box.hi[a]) return false;
  return true;
}

struct Crossing {
  std::string name;
  int axis;
  bool upper;
  bool fused;
};

// (names, not bytes, in the test list)
void PrintTo(const Crossing& c, std::ostream* os) { *os << c.name; }

class EngineDrift : public ::testing::TestWithParam<Crossing> {};

}  // namespace

TEST_P(EngineDrift, ASphereLeavingThroughAPeriodicFaceIsWrappedBackAtOnce) {
  const Crossing c = GetParam();
  System s = sparse_layer();
  const double dt = 1e-6, speed = 1.0;  // 1 um a step: far less than half the skin (100 um)
  // sphere 2 (in the first group of eight) starts half a micrometre from the face
  const std::size_t p = 2;
  s.particles.position[p][c.axis] = c.upper ? s.box.hi[c.axis] - 0.5e-6 : s.box.lo[c.axis] + 0.5e-6;
  s.particles.velocity[p][c.axis] = c.upper ? speed : -speed;
  prepare_forces(s, dt);
  const std::size_t builds = s.neighbours.builds();
  // fused: the first step also does the second one's opening kick, so the second step's drift
  // is the one that takes the sphere over the face
  if (c.fused) {
    s.particles.position[p][c.axis] += c.upper ? -1.0e-6 : 1.0e-6;
    velocity_verlet_step(s, dt, nullptr, true);
    ASSERT_TRUE(s.stepping.opening_kick_done) << "the linear law fuses the kicks";
    ASSERT_TRUE(inside(s, p));
  }
  velocity_verlet_step(s, dt);
  EXPECT_TRUE(inside(s, p)) << "position " << s.particles.position[p][c.axis] << " along axis " << c.axis;
  EXPECT_GT(s.neighbours.builds(), builds) << "leaving the box rebuilds the list (which wraps)";
  for (std::size_t q = 0; q < s.particles.size(); ++q) EXPECT_TRUE(inside(s, q)) << "sphere " << q;
}

INSTANTIATE_TEST_SUITE_P(Faces, EngineDrift,
                         ::testing::Values(Crossing{"upper_x_plain", 0, true, false}, Crossing{"lower_x_plain", 0, false, false},
                                           Crossing{"upper_y_fused", 1, true, true}, Crossing{"lower_y_fused", 1, false, true},
                                           Crossing{"upper_x_fused", 0, true, true}),
                         [](const ::testing::TestParamInfo<Crossing>& info) { return info.param.name; });

namespace {

// N spheres of radii a0 (1 +- 10 %) at random non-overlapping places in a fully periodic box,
// with random velocities of up to v0 along each axis.
System hot_gas(std::size_t n, double v0, bool polydisperse) {
  System s;
  const double fraction = 0.25;
  const double side = std::cbrt(static_cast<double>(n) * 4.18879 * kRadius * kRadius * kRadius / fraction);
  s.box.lo = {0.0, 0.0, 0.0};
  s.box.hi = {side, side, side};
  s.box.periodic = {true, true, true};
  Random random{2026};
  while (s.particles.size() < n) {
    const Vec3 x{side * random(), side * random(), side * random()};
    const double r = polydisperse ? kRadius * (0.9 + 0.2 * random()) : kRadius;
    bool free = true;
    for (std::size_t q = 0; q < s.particles.size() && free; ++q) {
      const Vec3 d = x - (s.particles.position[q] + s.box.image_offset(x, s.particles.position[q]));
      free = norm(d) > r + s.particles.radius[q];
    }
    if (!free) continue;
    s.particles.add(x, r, kDensity, 0, false);
    s.particles.velocity.back() = {v0 * (2 * random() - 1), v0 * (2 * random() - 1), v0 * (2 * random() - 1)};
  }
  s.particles.drop_rotations();
  s.law.normal = LinearSpring{1e5};
  s.neighbours = NeighbourList(0.1 * kRadius);
  return s;
}

bool listed(const System& s, std::uint32_t a, std::uint32_t b) {
  const auto& nl = s.neighbours;
  for (std::uint32_t slot = 0; slot < nl.count(a); ++slot)
    if (nl.indices()[slot * nl.stride() + a] == b) return true;
  return false;
}

}  // namespace

TEST(EngineNeighbours, AHotGasKeepsEveryTouchingPairListedAndFeelsThePairForcesAfterEveryStep) {
  for (bool polydisperse : {false, true}) {
    System s = hot_gas(200, 6.0, polydisperse);
    const double dt = 1e-6;  // 6 um a step at most per axis: a rebuild every few steps
    prepare_forces(s, dt, nullptr, false);
    const std::size_t n = s.particles.size();
    long contacts_seen = 0;
    for (int step = 0; step < 800; ++step) {
      velocity_verlet_step(s, dt);
      const auto& p = s.particles;
      std::vector<Vec3> force(n);
      double fmax = 0.0;
      for (std::uint32_t a = 0; a < n; ++a) {
        for (std::uint32_t b = 0; b < n; ++b) {
          if (a == b) continue;
          const Vec3 d = p.position[a] - (p.position[b] + s.box.image_offset(p.position[a], p.position[b]));
          const double r = norm(d), overlap = p.radius[a] + p.radius[b] - r;
          if (overlap <= 0.0) continue;
          ++contacts_seen;
          ASSERT_TRUE(listed(s, a, b)) << "step " << step << ": touching pair " << a << ", " << b << " (overlap " << overlap
                                       << " m) is not in the list" << (polydisperse ? " (polydisperse)" : "");
          force[a] += (1e5 * overlap / r) * d;
        }
        fmax = std::max(fmax, norm(force[a]));
      }
      for (std::uint32_t a = 0; a < n; ++a)
        ASSERT_LT(norm(p.force[a] - force[a]), 1e-9 * fmax + 1e-12) << "step " << step << ", sphere " << a;
    }
    EXPECT_GT(s.neighbours.builds(), 100u) << "frequent rebuilds";
    EXPECT_GT(contacts_seen, 1000) << "a gas with collisions";
  }
}
