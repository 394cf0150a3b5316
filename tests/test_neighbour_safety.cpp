// Neighbour-list safety: a hot granular gas, stepped with the real integrator, whose spheres
// cross a good fraction of the skin each step (so that the list is rebuilt every few steps).
// After every step, a brute-force pass over all pairs (minimum image) checks that the list of
// each sphere holds every sphere it touches (r < r_i + r_j). A list kept too long (its
// displacement bound checked against more than half the skin) misses the pairs that close in
// from beyond the skin between two builds.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdint>
#include <random>
#include <vector>

#ifdef GRANWAVE_HAVE_OPENMP
#include <omp.h>
#endif

#include "granwave/engine/force_pass.hpp"
#include "granwave/engine/integrator.hpp"
#include "granwave/engine/system.hpp"

using namespace granwave;

namespace {

constexpr double kRadius = 1e-3, kDensity = 2000.0, kStiffness = 1e5;

double uniform(std::mt19937_64& rng) { return static_cast<double>(rng() >> 11) * 0x1p-53; }

// 1200 spheres (above the 1024 from which the force pass runs in threads) of radii 0.8 .. 1.2
// mm, placed at random without overlap in a periodic cube at a packing fraction of 0.15, each
// moving at 1 .. 2 m/s in a random direction. With k = 1e5 N/m a head-on collision at 4 m/s
// overlaps by ~2.6e-5 m (2.6 % of a radius); the step, 1/10 of the contact duration, moves the
// fastest sphere 0.08 of the skin (5e-5 m): the list is rebuilt every ~6 steps.
System hot_gas(std::mt19937_64& rng) {
  const std::size_t n = 1200;
  std::vector<double> radius(n);
  double volume = 0.0;
  for (double& r : radius) {
    r = kRadius * (0.8 + 0.4 * uniform(rng));
    volume += 4.0 / 3.0 * M_PI * r * r * r;
  }
  const double side = std::cbrt(volume / 0.15);
  System s;
  s.box.lo = {0, 0, 0};
  s.box.hi = {side, side, side};
  s.box.periodic = {true, true, true};
  std::vector<Vec3> placed;
  for (std::size_t i = 0; i < n; ++i) {
    for (int attempt = 0;; ++attempt) {
      if (attempt > 100000) throw std::runtime_error("hot_gas: no room");
      const Vec3 x{side * uniform(rng), side * uniform(rng), side * uniform(rng)};
      bool free = true;
      for (std::size_t j = 0; j < placed.size() && free; ++j) {
        Vec3 d = x - placed[j];
        for (int a = 0; a < 3; ++a) d[a] -= side * std::nearbyint(d[a] / side);
        free = norm(d) > 1.05 * (radius[i] + radius[j]);
      }
      if (!free) continue;
      placed.push_back(x);
      break;
    }
    s.particles.add(placed.back(), radius[i], kDensity, 0, false);
    const double cos_t = 2.0 * uniform(rng) - 1.0, phi = 2.0 * M_PI * uniform(rng);
    const double sin_t = std::sqrt(1.0 - cos_t * cos_t), speed = 1.0 + uniform(rng);
    s.particles.velocity[i] = speed * Vec3{sin_t * std::cos(phi), sin_t * std::sin(phi), cos_t};
  }
  s.law.normal = LinearSpring{kStiffness};
  s.particles.drop_rotations();
  s.neighbours = NeighbourList(0.05 * kRadius);
  return s;
}

// Every pair i < j closer than r_i + r_j, by brute force over all pairs (minimum image; the
// positions may have drifted out of the box since the last build).
std::vector<std::pair<std::uint32_t, std::uint32_t>> touching(const System& s) {
  const auto& p = s.particles;
  const std::size_t n = p.size();
  std::vector<double> x(n), y(n), z(n);
  for (std::size_t i = 0; i < n; ++i) x[i] = p.position[i].x, y[i] = p.position[i].y, z[i] = p.position[i].z;
  const double lx = s.box.length(0), ly = s.box.length(1), lz = s.box.length(2);
  const double ilx = 1.0 / lx, ily = 1.0 / ly, ilz = 1.0 / lz;
  std::vector<double> gap(n);  // r^2 - (r_i + r_j)^2
  const double* __restrict xs = x.data();
  const double* __restrict ys = y.data();
  const double* __restrict zs = z.data();
  const double* __restrict r = p.radius.data();
  double* __restrict g = gap.data();
  std::vector<std::pair<std::uint32_t, std::uint32_t>> pairs;
  for (std::size_t i = 0; i < n; ++i) {
    // every j > i (a loop that vectorises), then the few that touch
    const double xi = xs[i], yi = ys[i], zi = zs[i], ri = r[i];
    constexpr double kMagic = 6755399441055744.0;  // 1.5 * 2^52: (v + kMagic) - kMagic rounds v to an integer
#pragma omp simd
    for (std::size_t j = i + 1; j < n; ++j) {
      double dx = xi - xs[j], dy = yi - ys[j], dz = zi - zs[j];
      dx -= lx * ((dx * ilx + kMagic) - kMagic);
      dy -= ly * ((dy * ily + kMagic) - kMagic);
      dz -= lz * ((dz * ilz + kMagic) - kMagic);
      const double reach = ri + r[j];
      g[j] = dx * dx + dy * dy + dz * dz - reach * reach;
    }
    for (std::size_t j = i + 1; j < n; ++j)
      if (g[j] < 0.0) pairs.emplace_back(static_cast<std::uint32_t>(i), static_cast<std::uint32_t>(j));
  }
  return pairs;
}

bool listed(const NeighbourList& list, std::uint32_t a, std::uint32_t b) {
  for (std::uint32_t slot = 0; slot < list.count(a); ++slot)
    if (list.indices()[slot * list.stride() + a] == b) return true;
  return false;
}

class HotGranularGas : public testing::TestWithParam<int> {};

}  // namespace

TEST_P(HotGranularGas, NeighbourListHoldsEveryTouchingPairAfterEveryStep) {
#ifdef GRANWAVE_HAVE_OPENMP
  omp_set_num_threads(GetParam());
#else
  if (GetParam() > 1) GTEST_SKIP() << "built without OpenMP";
#endif
  std::mt19937_64 rng(17);
  System s = hot_gas(rng);
  const double m = s.particles.mass[0];
  const double tc = M_PI * std::sqrt(0.5 * m / kStiffness);
  const double dt = tc / 10.0;
  prepare_forces(s, dt, nullptr, false);
  const int steps = 200;
  std::size_t collisions_seen = 0, missing = 0;
  for (int step = 1; step <= steps; ++step) {
    velocity_verlet_step(s, dt);
    const auto pairs = touching(s);
    collisions_seen += pairs.size();
    for (const auto& [i, j] : pairs) {
      const bool both = listed(s.neighbours, i, j) && listed(s.neighbours, j, i);
      if (!both && ++missing <= 5)
        ADD_FAILURE() << "step " << step << ": spheres " << i << " and " << j << " touch but are not in each other's list ("
                      << s.neighbours.builds() << " builds so far)";
    }
  }
  EXPECT_EQ(missing, 0u) << "touching pairs missing from the list, summed over the steps";
  // the test only means something if the gas collided and the list was rebuilt often
  EXPECT_GT(collisions_seen, 500u);
  EXPECT_GT(s.neighbours.builds(), static_cast<std::size_t>(steps / 10));
#ifdef GRANWAVE_HAVE_OPENMP
  omp_set_num_threads(1);
#endif
}

INSTANTIATE_TEST_SUITE_P(Threads, HotGranularGas, testing::Values(1, 2),
                         [](const testing::TestParamInfo<int>& info) { return std::to_string(info.param) + "_threads"; });
