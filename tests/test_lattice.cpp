// The FCC packing of square layers, its contacts across periodic faces, and its static equilibrium.
#include <gtest/gtest.h>

#include <algorithm>
#include <set>
#include <tuple>
#include <vector>

#include "granwave/core/error.hpp"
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
  s.law.normal.stiffness = 1e5;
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

TEST(NeighbourList, ImageAxesMarkExactlyTheParticlesWithPairsThroughPeriodicFaces) {
  // 12 x 12 spheres a layer: the force pass skips the image arithmetic for groups of particles
  // whose pairs all lie inside the box, so the flags must miss no pair that crosses a face.
  Config config = test::small_case(6);
  config.packing.nx = config.packing.ny = 12;
  System s = make_system(build_packing(config), config);
  prepare_forces(s, 1e-7, nullptr, false);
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
  const std::size_t layers = static_cast<std::size_t>(config.packing.layers) + 2;
  EXPECT_EQ(flagged[0], 2 * 12 * layers);
  EXPECT_EQ(flagged[1], 2 * 12 * layers);
}

TEST(NeighbourList, WindowsHoldEveryNeighbourOfTheirGroupAndSlot) {
  // The force pass loads a group's neighbours of one slot from a window of 16 consecutive
  // particles when the list says they all lie in it: a wrong window gives wrong forces.
  for (const int side : {4, 12}) {
    Config config = test::small_case(6, 1.0);
    config.packing.nx = config.packing.ny = side;
    System s = make_system(build_packing(config), config);
    prepare_forces(s, 1e-7, nullptr, false);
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
