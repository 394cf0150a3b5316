#pragma once
// What the force-pass kernels share (engine-internal; not for probes or studies): the work
// blocks, the minimum image, and the per-block tally a sampling pass fills for the recorder.
//
// The tally: a sampling pass writes, per layer block, kTallyValues sums in this layout, and
// finish_sample (force_pass.cpp) adds the blocks up layer by layer, in block order (the same
// numbers for any number of threads or ranks). One layout, defined here only:
//   [kTallyStress, +9)   Love-Weber stress sums arm f_a n_b, row-major (mobile particles of
//                        recorded layers)
//   kTallyElastic        elastic energy of the block's pairs (half of each pair)
//   [kTallyMotion, +5)   BlockMotion::store: 3 velocity sums, count, kinetic energy
//   kTallyContacts       touching neighbours of the block's mobile particles of recorded layers
//   [kTallyShares, +9 (kShareSlots - 1))  shared slabs (core/layers.hpp): the stress sums the
//                        block's spheres give the slabs layer - kShareReach .. layer + kShareReach
//                        other than their own, in that order (their own slab's share is at
//                        kTallyStress)
#include <algorithm>
#include <cmath>
#include <cstdint>
#include <fmt/format.h>
#include <span>
#include <vector>

#include "granwave/core/error.hpp"
#include "granwave/engine/force_pass.hpp"

namespace granwave::force_detail {

inline constexpr int kTallyStress = 0;
inline constexpr int kTallyElastic = 9;
inline constexpr int kTallyMotion = 10;
inline constexpr int kTallyContacts = 15;
inline constexpr int kTallyShares = 16;
static_assert(kTallyShares + 9 * (kShareSlots - 1) == kBlockValues, "the tally layout fills kBlockValues (force_pass.hpp)");

// The nine stress sums of share slot j (slab layer + j - kShareReach) in a block's tally.
inline double* share_tally(double* out, int j) {
  if (j == kShareReach) return out + kTallyStress;
  return out + kTallyShares + 9 * (j < kShareReach ? j : j - 1);
}
inline const double* share_tally(const double* out, int j) { return share_tally(const_cast<double*>(out), j); }

constexpr std::uint32_t kMaxBlock = 256;
// Packings of at most this many particles (ghosts included) keep the lane copy of the positions.
constexpr std::size_t kLaneParticles = 8192;

// Runs of particles of equal layer, cut into blocks of at most kMaxBlock (cut from each run's
// start: the same blocks however the layers are shared out between processes).
inline void layer_blocks(const std::vector<std::int32_t>& layer, std::uint32_t n, std::vector<std::uint32_t>& starts) {
  starts.clear();
  std::uint32_t start = 0;
  while (start < n) {
    std::uint32_t end = start + 1;
    while (end < n && layer[end] == layer[start] && end - start < kMaxBlock) ++end;
    if (end < n && layer[end] < layer[start]) {
      throw Error(fmt::format("particles must be ordered by layer (particle {} of layer {} follows layer {}); "
                              "packings built or saved by granwave are", end, layer[end], layer[start]));
    }
    starts.push_back(start);
    start = end;
  }
  starts.push_back(n);
}

inline void ensure_blocks(System& s) {
  const std::uint32_t n = static_cast<std::uint32_t>(s.owned());  // ghosts get no forces
  if (!s.cache.block_start.empty() && s.cache.block_start.back() == n) return;
  layer_blocks(s.particles.layer, n, s.cache.block_start);
  s.cache.wide_block_start.clear();
  for (std::uint32_t a = 0; a < n; a += kMaxBlock) s.cache.wide_block_start.push_back(a);
  s.cache.wide_block_start.push_back(n);
  // thin layers (the reference packing's 16 spheres) share a work block: fewer, longer loops
  s.cache.layer_block_groups.clear();
  const std::uint32_t layer_blocks = static_cast<std::uint32_t>(s.cache.block_start.size() - 1);
  for (std::uint32_t b = 0; b < layer_blocks; ++b) {
    if (s.cache.layer_block_groups.empty() || s.cache.block_start[b + 1] - s.cache.block_start[s.cache.layer_block_groups.back()] > kMaxBlock)
      s.cache.layer_block_groups.push_back(b);
  }
  s.cache.layer_block_groups.push_back(layer_blocks);
}

// Adds particle a's Love-Weber sums (column t of the nine rows st, row-major arm f_a n_b) and
// its touching neighbours to its layer block's tally `out` when a is a mobile particle of a
// recorded layer (of g.layers): whole to its layer's stress, or, with shared slabs, its share to
// each slab it overlaps.
inline void tally_stress(const Particles& p, std::uint32_t a, const LayerGeometry& g, const double (*st)[kMaxBlock],
                         std::uint32_t t, double contacts, double* out) {
  const int l = p.layer[a];
  if (p.frozen[a] || l < 0 || l >= g.layers) return;
  if (g.slab_thickness > 0.0) {
    double shares[kShareSlots];
    slab_shares(p.position[a].z, p.radius[a], l, g.slab_thickness, shares);
    for (int j = 0; j < kShareSlots; ++j) {
      if (shares[j] == 0.0) continue;
      double* slot = share_tally(out, j);
      for (int c = 0; c < 9; ++c) slot[c] += shares[j] * st[c][t];
    }
  } else {
    for (int c = 0; c < 9; ++c) out[kTallyStress + c] += st[c][t];
  }
  out[kTallyContacts] += contacts;
}

// The minimum image of the kernels, d -= L round(d / L) along each axis, without branches:
// the box length and its inverse along periodic axes, 0 along bounded ones (d - 0 round(0) = d
// exactly); `periodic` has bit c set for a periodic axis c.
struct ImageLengths {
  double lx, ilx, ly, ily, lz, ilz;
  unsigned periodic;
};
inline ImageLengths image_lengths(const Box& box) {
  ImageLengths im{};
  double* l[3] = {&im.lx, &im.ly, &im.lz};
  double* il[3] = {&im.ilx, &im.ily, &im.ilz};
  for (int c = 0; c < 3; ++c) {
    if (!box.periodic[c]) continue;
    *l[c] = box.length(c);
    *il[c] = 1.0 / *l[c];
    im.periodic |= 1u << c;
  }
  return im;
}

// What the recorder needs of the motion, summed over one layer block in particle order.
struct BlockMotion {
  double velocity[3] = {0.0, 0.0, 0.0};  // mobile particles of a recorded layer
  double count = 0.0;
  double kinetic = 0.0;  // mobile particles
  // particle a of layer `layer`, moving with velocity u (translation; rotation as stored)
  void add(const Particles& p, std::size_t a, const Vec3& u, int layer, int layers, bool rotations) {
    if (p.frozen[a]) return;
    const double translation = 0.5 * p.mass[a] * speed2(u);
    kinetic += rotations ? translation + 0.5 * p.inertia(a) * speed2(p.angular_velocity[a]) : translation;
    if (layer < 0 || layer >= layers) return;
    velocity[0] += u.x, velocity[1] += u.y, velocity[2] += u.z;
    count += 1.0;
  }
  void store(double* out) const {
    out[0] = velocity[0], out[1] = velocity[1], out[2] = velocity[2], out[3] = count, out[4] = kinetic;
  }
};

// Adds a block's motion sums (as BlockMotion::store wrote them) to the layer_motion sums.
inline void add_block_motion(const double* block, int layer, int layers, std::span<double> out) {
  const MotionLayout at(layers);
  out[at.kinetic(static_cast<std::size_t>(std::clamp(layer + 1, 0, layers + 1)))] += block[4];
  if (layer < 0 || layer >= layers) return;
  for (int c = 0; c < 3; ++c) out[at.velocity(static_cast<std::size_t>(layer), c)] += block[c];
  out[at.count(static_cast<std::size_t>(layer))] += block[3];
}

// Rounds to the nearest integer, ties to even, for |v| < 2^51 (as nearbyint in the default
// rounding mode, but in two additions that vectorise). Symmetric: round(-v) = -round(v).
inline double round_to_integer(double v) {
  constexpr double kMagic = 6755399441055744.0;  // 1.5 * 2^52
  return (v + kMagic) - kMagic;
}

// Minimum-image separation along the periodic axes (exactly antisymmetric in i, j).
struct Periodicity {
  bool px, py, pz;
  double lx, ly, lz, ilx, ily, ilz;
  explicit Periodicity(const Box& b)
      : px(b.periodic[0]), py(b.periodic[1]), pz(b.periodic[2]), lx(b.length(0)), ly(b.length(1)), lz(b.length(2)),
        ilx(1.0 / lx), ily(1.0 / ly), ilz(1.0 / lz) {}
  void apply(Vec3& d) const {
    if (px) d.x -= lx * std::nearbyint(d.x * ilx);
    if (py) d.y -= ly * std::nearbyint(d.y * ily);
    if (pz) d.z -= lz * std::nearbyint(d.z * ilz);
  }
};
}  // namespace granwave::force_detail
