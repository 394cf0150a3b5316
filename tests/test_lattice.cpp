// The FCC packing of square layers, its contacts across periodic faces, and its static equilibrium.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <limits>
#include <random>
#include <set>
#include <tuple>
#include <vector>

#include "granwave/core/error.hpp"
#include "granwave/engine/force_pass.hpp"
#include "granwave/engine/interleaved_xyz.hpp"
#include "granwave/packing/fcc_lattice.hpp"
#include "granwave/packing/polydispersity.hpp"
#include "granwave/probe/layer_probes.hpp"
#include "granwave/study/case_setup.hpp"
#include "test_support.hpp"

using namespace granwave;

TEST(FccLattice, EveryContactOverlapsByDelta) {
  const Config config = test::small_case(20);
  const Packing packing = build_packing(config);
  System s = make_system(packing, config);
  prepare_forces(s, 1e-7);
  const double delta = config.packing.overlap();
  int touching = 0;
  for (std::size_t k = 0; k < s.contacts.size(); ++k) {
    if (s.contacts.overlap[k] <= 0) continue;
    ++touching;
    EXPECT_NEAR(s.contacts.overlap[k] / delta, 1.0, 1e-9);
  }
  // pairs: 2 in-layer per sphere, 4 to the layer above per sphere (boundary layers included)
  const int spheres_per_layer = 16, all_layers = 22;
  EXPECT_EQ(touching, spheres_per_layer * (2 * all_layers + 4 * (all_layers - 1)));
}

TEST(FccLattice, StaticMonodispersePackingStaysAtRestWithTwelveContactsEach) {
  const Config config = test::small_case(200);
  const Packing packing = build_packing(config);
  System s = make_system(packing, config);
  const double dt = config.wave.time_step;
  prepare_forces(s, dt);

  auto check_contacts = [&] {
    collect_contacts(s);
    const auto count = contacts_per_particle(s.particles, s.contacts);
    for (std::size_t p = 0; p < s.particles.size(); ++p) {
      // mobile spheres: 4 in the layer, 4 above, 4 below; boundary layers: 4 + 4
      ASSERT_EQ(count[p], s.particles.frozen[p] ? 8 : 12) << "particle " << p << " layer " << s.particles.layer[p];
    }
  };
  check_contacts();
  // Contacts through the periodic faces: in each layer 4 pairs cross x and 4 cross y; of the
  // 16 x 4 pairs between two layers, 1 of the 8 x-offsets and 1 of the 8 y-offsets wrap, so
  // 64 - 7 * 7 = 15 cross a face. 202 layers (boundary layers included), 201 gaps.
  std::size_t through_faces = 0;
  for (std::size_t k = 0; k < s.contacts.size(); ++k)
    if (s.contacts.overlap[k] > 0 && norm2(s.contacts.image[k]) > 0) ++through_faces;
  EXPECT_EQ(through_faces, 8u * 202 + 15u * 201);

  double max_speed = 0.0;
  for (int step = 0; step < 10000; ++step) {
    velocity_verlet_step(s, dt);
    if (step % 100 == 99)
      for (const auto& v : s.particles.velocity) max_speed = std::max(max_speed, norm(v));
  }
  EXPECT_LT(max_speed, 1e-9);
  check_contacts();
}

TEST(FccLattice, ContactsThroughPeriodicFacesMatchABruteForceImageSearch) {
  // Narrow box (3 spheres across) and polydisperse radii: compare the neighbour list with an
  // all-pairs search over the 27 images.
  Config config = test::small_case(10, 2.0);
  config.packing.nx = 3;
  config.packing.ny = 5;
  Packing packing = build_packing(config);
  System s = make_system(packing, config);
  prepare_forces(s, 1e-7);
  std::set<std::tuple<std::uint32_t, std::uint32_t>> listed;
  for (std::size_t k = 0; k < s.contacts.size(); ++k)
    if (s.contacts.overlap[k] > 0) {
      const bool inserted = listed.insert({s.contacts.i[k], s.contacts.j[k]}).second;
      EXPECT_TRUE(inserted) << "pair listed twice";
    }
  std::set<std::tuple<std::uint32_t, std::uint32_t>> brute;
  const auto& p = s.particles;
  for (std::uint32_t a = 0; a < p.size(); ++a)
    for (std::uint32_t b = a + 1; b < p.size(); ++b) {
      int images = 0;
      for (int ix = -1; ix <= 1; ++ix)
        for (int iy = -1; iy <= 1; ++iy) {
          const Vec3 shift{ix * s.box.length(0), iy * s.box.length(1), 0.0};
          if (norm(p.position[a] - p.position[b] - shift) < p.radius[a] + p.radius[b]) ++images;
        }
      ASSERT_LE(images, 1);
      if (images) brute.insert({a, b});
    }
  EXPECT_EQ(listed, brute);
}

TEST(FccLattice, TooNarrowPeriodicBoxIsRefused) {
  Packing packing = build_fcc_square_layers(LatticeSpec{.nx = 2, .ny = 4, .nz = 4});
  System s;
  s.particles = packing.particles;
  s.box = packing.box;
  s.law.normal = LinearSpring{1e5};
  s.neighbours = NeighbourList(5e-5);
  EXPECT_THROW(prepare_forces(s, 1e-7), Error);
}

TEST(Polydispersity, RadiiAreUniformInTheBandAndSeeded) {
  const double a0 = 1e-3, da = 2e-6;
  Packing a = build_fcc_square_layers(LatticeSpec{.nz = 200});
  Packing b = a, c = a;
  assign_uniform_radii(a, a0, da, 7);
  assign_uniform_radii(b, a0, da, 7);
  assign_uniform_radii(c, a0, da, 8);
  EXPECT_EQ(a.particles.radius, b.particles.radius);
  EXPECT_NE(a.particles.radius, c.particles.radius);
  double sum = 0, sum2 = 0;
  for (double r : a.particles.radius) {
    EXPECT_GE(r, a0 - da);
    EXPECT_LE(r, a0 + da);
    sum += r - a0;
    sum2 += (r - a0) * (r - a0);
  }
  const double n = a.particles.size();
  EXPECT_NEAR(sum / n / da, 0.0, 0.03);                     // mean a0
  EXPECT_NEAR(sum2 / n / (da * da), 1.0 / 3.0, 0.02);       // variance da^2/3 of a uniform law
  EXPECT_THROW(assign_uniform_radii(a, a0, a0, 1), Error);  // radii would reach zero
}

namespace {

// Six layers of side x side spheres (radii spread by `polydispersity` overlaps), with their
// neighbour list and forces.
System listed_lattice(int side, double polydispersity = 0.0) {
  Config config = test::small_case(6, polydispersity);
  config.packing.nx = config.packing.ny = side;
  System s = make_system(build_packing(config), config);
  prepare_forces(s, 1e-7, nullptr, false);
  return s;
}

}  // namespace

TEST(NeighbourList, ImageAxesMarkExactlyTheParticlesWithPairsThroughPeriodicFaces) {
  // 12 x 12 spheres a layer: the force pass skips the image arithmetic for groups of particles
  // whose pairs all lie inside the box, so the flags must miss no pair that crosses a face.
  const System s = listed_lattice(12);
  const auto& list = s.neighbours;
  ASSERT_EQ(list.image_axes().size(), list.rows() + 8);
  std::size_t flagged[2] = {0, 0};
  for (std::size_t a = 0; a < list.rows(); ++a) {
    unsigned crosses = 0;
    for (std::uint32_t slot = 0; slot < list.count(a); ++slot) {
      const std::uint32_t b = list.indices()[slot * list.stride() + a];
      const Vec3 image = s.box.image_offset(s.particles.position[a], s.particles.position[b]);
      for (int axis = 0; axis < 3; ++axis)
        if (image[axis] != 0.0) crosses |= 1u << axis;
    }
    EXPECT_EQ(list.image_axes()[a], crosses) << "particle " << a;
    for (int axis = 0; axis < 2; ++axis) flagged[axis] += (list.image_axes()[a] >> axis) & 1u;
  }
  // z is bounded; in x (y), the first and last columns (rows) of every layer cross
  const std::size_t layers = 6 + 2;  // listed_lattice: six layers and the two boundary ones
  EXPECT_EQ(flagged[0], 2 * 12 * layers);
  EXPECT_EQ(flagged[1], 2 * 12 * layers);
}

TEST(NeighbourList, WindowsHoldEveryNeighbourOfTheirGroupAndSlot) {
  // The force pass loads a group's neighbours of one slot from a window of 16 consecutive
  // particles when the list says they all lie in it: a wrong window gives wrong forces.
  for (const int side : {4, 12}) {
    const System s = listed_lattice(side, 1.0);
    const auto& list = s.neighbours;
    const std::size_t groups = (list.rows() + 7) / 8;
    ASSERT_EQ(list.windows().size(), groups * list.slots());
    std::size_t with_window = 0, with_neighbours = 0;
    for (std::size_t g = 0; g < groups; ++g) {
      for (std::size_t slot = 0; slot < list.slots(); ++slot) {
        const std::int16_t w = list.windows()[g * list.slots() + slot];
        bool any = false, inside = true;
        for (std::size_t a = 8 * g; a < std::min(list.rows(), 8 * g + 8); ++a) {
          if (slot >= list.count(a)) continue;
          any = true;
          const long j = list.indices()[slot * list.stride() + a];
          const long first = static_cast<long>(8 * g) + w;
          inside = inside && j >= first && j < first + 16;
        }
        with_neighbours += any;
        if (w == NeighbourList::kNoWindow) continue;
        ++with_window;
        EXPECT_TRUE(any && inside) << "side " << side << " group " << g << " slot " << slot;
      }
    }
    // 4 x 4 layers: every slot's neighbours of a group lie in one layer of 16; 12 x 12: most
    EXPECT_GT(with_window, side == 4 ? with_neighbours - 1 : with_neighbours / 2) << "side " << side;
  }
}

TEST(NeighbourList, ConsecutiveSlotsAreExactlyThoseOfEightConsecutiveNeighboursAndPackedSo) {
  // The force pass loads such a slot's neighbour positions as 24 consecutive doubles: a wrong
  // mark gives wrong forces.
  const System s = listed_lattice(24);
  const auto& list = s.neighbours;
  const std::size_t groups = (list.rows() + 7) / 8;
  ASSERT_EQ(list.consecutive_slots().size(), groups);
  std::size_t marked = 0, group_slots = 0;
  for (std::size_t g = 0; g < groups; ++g) {
    for (std::size_t slot = 0; slot < list.slots(); ++slot) {
      bool consecutive = 8 * g + 8 <= list.rows();
      for (std::size_t a = 8 * g; consecutive && a < 8 * g + 8; ++a)
        consecutive = slot < list.count(a) &&
                      list.indices()[slot * list.stride() + a] == list.indices()[slot * list.stride() + 8 * g] + (a - 8 * g);
      const bool mark = (list.consecutive_slots()[g] >> slot) & 1u;
      EXPECT_EQ(mark, consecutive) << "group " << g << " slot " << slot;
      marked += mark;
      ++group_slots;
    }
  }
  // rows of 24 in groups of eight: the groups inside a row (one in three) and the slots of the
  // edge groups that do not cross the periodic x face are consecutive
  EXPECT_GT(marked, group_slots / 2);
  // the packed list decodes to the slot-major one: a run's first entry, or the eight entries
  ASSERT_EQ(list.packed_start().size(), groups);
  std::size_t at = 0, wrong = 0;
  for (std::size_t g = 0; g < groups; ++g) {
    EXPECT_EQ(list.packed_start()[g], at) << "group " << g;
    for (std::size_t slot = 0; slot < list.slots(); ++slot) {
      const bool run = (list.consecutive_slots()[g] >> slot) & 1u;
      for (std::size_t q = 0; q < 8; ++q) {
        const std::size_t a = 8 * g + q;
        if (a >= list.rows() || slot >= list.count(a)) continue;
        const std::uint32_t j = run ? list.packed_indices()[at] + static_cast<std::uint32_t>(q) : list.packed_indices()[at + q];
        wrong += j != list.indices()[slot * list.stride() + a];
      }
      at += run ? 1 : 8;
    }
  }
  EXPECT_EQ(at, list.packed_indices().size());
  EXPECT_EQ(wrong, 0u);
  EXPECT_LT(list.packed_indices().size(), list.rows() * list.slots() / 2) << "runs pack the list";
}

TEST(NeighbourList, OnlyALawOfTheNormalSpringKernelKeepsThePackedCopyOfTheList) {
  // (the packed copy is read by the normal-spring kernel alone: 4 B per entry that a frictional
  // law's run does not hold)
  const System spring = listed_lattice(24);
  EXPECT_FALSE(spring.neighbours.packed_indices().empty());
  Config config = test::small_case(6);
  config.packing.nx = config.packing.ny = 24;
  config.contact.tangential = "linear";
  config.contact.tangential_stiffness = 5e4;
  config.contact.friction = 0.5;
  System frictional = make_system(build_packing(config), config);
  prepare_forces(frictional, 1e-7, nullptr, false);
  EXPECT_TRUE(frictional.neighbours.packed_indices().empty());
  EXPECT_TRUE(frictional.neighbours.packed_start().empty());
  EXPECT_EQ(frictional.neighbours.entries(), spring.neighbours.entries()) << "the same list otherwise";
}

// Each vector path of the force pass (neighbour windows of the lane copy in small packings;
// consecutive neighbours and eight single loads in large ones) against the pair formula summed
// in long double. Positions jiggled by a fifth of the overlap so that the forces do not cancel,
// polydisperse so that radii differ. The separation of a pair through a periodic face rounds
// differently by the two routes (a few ulp of the box length), so each force may differ by k
// times a few such ulp (~1e-12 N here, against forces ~k delta = 0.1 N); a wrong neighbour or a
// coarse 1/r would be off by far more (one Newton step fewer: ~1e-6 N).
TEST(ForcePass, EveryPathGivesThePairFormulasForces) {
  for (const int side : {4, 24}) {  // 4 x 4: the lane copy; 24 x 24 x 18 = 10,368 spheres: none
    Config config = test::small_case(16, 0.5);
    config.packing.nx = config.packing.ny = side;
    System s = make_system(build_packing(config), config);
    std::mt19937_64 rng(5);
    const double delta = config.packing.overlap_ratio * config.packing.radius;
    std::uniform_real_distribution<double> jiggle(-0.2 * delta, 0.2 * delta);
    for (auto& x : s.particles.position) x += Vec3{jiggle(rng), jiggle(rng), jiggle(rng)};
    prepare_forces(s, 1e-7, nullptr, false);
    const auto& p = s.particles;
    const auto& list = s.neighbours;
    const double k = config.contact.stiffness;
    double worst = 0.0, extent = 0.0;
    for (const auto& x : p.position) extent = std::max({extent, std::abs(x.x), std::abs(x.y), std::abs(x.z)});
    const double tolerance = 8.0 * k * std::numeric_limits<double>::epsilon() * extent;
    for (std::size_t a = 0; a < p.size(); ++a) {
      long double f[3] = {0, 0, 0};
      for (std::uint32_t slot = 0; slot < list.count(a); ++slot) {
        const std::uint32_t j = list.indices()[slot * list.stride() + a];
        const Vec3 d = p.position[a] - (p.position[j] + s.box.image_offset(p.position[a], p.position[j]));
        const long double r = std::sqrt(static_cast<long double>(d.x) * d.x + static_cast<long double>(d.y) * d.y +
                                        static_cast<long double>(d.z) * d.z);
        const long double overlap = static_cast<long double>(p.radius[a]) + p.radius[j] - r;
        if (overlap <= 0) continue;
        for (int c = 0; c < 3; ++c) f[c] += k * overlap * d[c] / r;
      }
      for (int c = 0; c < 3; ++c) worst = std::max(worst, std::abs(static_cast<double>(f[c] - p.force[a][c])));
    }
    EXPECT_LT(worst, tolerance) << "side " << side << ": " << p.size() << " spheres";
    EXPECT_LT(tolerance, 1e-10 * k * delta);
  }
}

// The vector force pass moves eight particles' x y z between the interleaved arrays and one
// vector per coordinate. Every count from 1 to 8, at every offset: the values land in the right
// lanes (the rest read zero), and a store writes its 3 count doubles and nothing beside them.
TEST(InterleavedXyz, LoadsAndStoresTheirParticlesAndNothingElse) {
#if defined(__AVX512F__) && defined(__AVX512VL__)
  constexpr int kRoom = 40;
  for (std::uint32_t count = 1; count <= 8; ++count) {
    for (int offset = 0; offset < 8; ++offset) {
      std::vector<double> in(kRoom), out(kRoom, -1.0);
      for (int k = 0; k < kRoom; ++k) in[k] = 1000.0 * (k - offset) + 0.5;  // particle (k - offset) / 3, axis % 3
      __m512d x, y, z;
      load_xyz(in.data() + offset, count, x, y, z);
      alignas(64) double lane[3][8];
      _mm512_store_pd(lane[0], x), _mm512_store_pd(lane[1], y), _mm512_store_pd(lane[2], z);
      for (int axis = 0; axis < 3; ++axis)
        for (std::uint32_t q = 0; q < 8; ++q)
          EXPECT_EQ(lane[axis][q], q < count ? in[offset + 3 * q + axis] : 0.0)
              << "count " << count << " offset " << offset << " axis " << axis << " lane " << q;
      store_xyz(out.data() + offset, count, x, y, z);
      for (int k = 0; k < kRoom; ++k) {
        const bool written = k >= offset && k < offset + 3 * static_cast<int>(count);
        EXPECT_EQ(out[k], written ? in[k] : -1.0) << "count " << count << " offset " << offset << " double " << k;
      }
    }
  }
#else
  GTEST_SKIP() << "built without AVX-512";
#endif
}
