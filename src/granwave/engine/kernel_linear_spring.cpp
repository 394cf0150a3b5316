// The kernel of a normal spring alone (no damping, tangential or rolling part): the reference
// law's linear spring, and the Hertz spring, vectorised. AVX-512 where the build targets it
// (GRANWAVE_NATIVE on a CPU with AVX-512F/VL), else a portable `omp simd` loop; both also fuse
// the velocity-Verlet kicks. The pair formulas are those of contact/normal_linear.hpp and
// contact/normal_hertz.hpp, written for vector lanes (the portable loop calls the evaluators).
#include <algorithm>
#include <cmath>
#include <cstring>
#include <type_traits>

#if defined(__AVX512F__) && defined(__AVX512VL__)
#include <immintrin.h>
#define GRANWAVE_AVX512 1
#endif

// GCC 12's own intrinsic headers start some results from _mm512_undefined_pd, and with the
// lane helpers inlined it reports those as used uninitialised (GCC bug 105593, fixed in 13).
#if defined(__GNUC__) && !defined(__clang__)
#pragma GCC diagnostic ignored "-Wmaybe-uninitialized"
#pragma GCC diagnostic ignored "-Wuninitialized"
#endif

#include "granwave/core/sphere.hpp"
#include "granwave/engine/force_blocks.hpp"
#include "granwave/engine/interleaved_xyz.hpp"
#include "granwave/engine/kernels.hpp"

namespace granwave::force_detail {

namespace {

#ifdef GRANWAVE_AVX512
// The slot loop of normal_spring_kernel (forces only) in AVX-512, eight particles a lane each.
// 1/r comes from inverse_sqrt (interleaved_xyz.hpp: rsqrt14 and one fourth-order correction,
// at most 1.5 ulp off; two Newton steps gave 2.3 ulp, one instruction more) instead of a square
// root and a division, the two slowest instructions of the pair formula; the force is
// k (R/r - 1) d. Deterministic on a given CPU; the last bits may differ from the portable loop
// and between CPU vendors.
// With Sampling, also the per-particle stress sums (arm * f_a * n_b: xx yy zz yz xz xy) and
// elastic energy (a quarter of k overlap^2 from each side of a pair).
// What the slot loop of one block reads and writes (block-local arrays: fx .. el, ux .. uz).
struct BlockSlots {
  const double* __restrict X;  // all positions, x y z interleaved
  const double* __restrict radius;
  const std::uint32_t* __restrict nbr;  // the block's first entry of slot 0
  std::size_t stride;
  std::uint32_t slots;
  const std::uint32_t* __restrict cnt;  // the block's neighbour counts
  std::uint32_t m;                      // particles in the block
  std::size_t n;                        // particles in all
  double *fx, *fy, *fz;
  double k, lx, ilx, ly, ily, lz, ilz;
  double* const* stress;
  double* el;
  double* zc;           // (Sampling) touching neighbours of each particle
  std::uint32_t first;  // the block's first particle
  const double *lane_x, *lane_y, *lane_z;  // LanePositions
  const std::int16_t* windows;             // the block's first group's (groups aligned to 8), or null
  const std::uint64_t* consecutive;        // NeighbourList::consecutive_slots from the block's first group, or null
  const std::uint32_t* packed;             // NeighbourList::packed_indices, or null: read the slot-major list
  const std::uint32_t* packed_start;       // NeighbourList::packed_start from the block's first group
  double* __restrict V;                    // (Kick) all velocities, x y z interleaved
  const double* __restrict inv_m;          // (Kick) all inverse masses
  double half_kick;                        // (Kick)
  double *ux, *uy, *uz;                    // (Kick and Sampling) the block's velocities after the closing kick
};

// The group of eight particles from t of a block. PX, PY, PZ: take the minimum image along
// that axis (skipped for groups whose pairs all lie within the box along it: then the image
// is exactly zero and skipping it changes no bit). Kick: instead of storing the forces, apply
// them to the velocities as two half kicks (this step's closing, the next one's opening: the
// same arithmetic as the scalar kicks) and keep the largest |v|^2 in max_speed2; with
// Sampling, also keep the velocities between the two kicks (ux, uy, uz).
template <bool Sampling, bool PX, bool PY, bool PZ, bool UniformRadius, bool Kick, bool Hertz>
[[gnu::always_inline]] inline void avx512_group(const BlockSlots& in, std::uint32_t t, __m512d& max_speed2) {
  const double* __restrict X = in.X;
  const double* __restrict radius = in.radius;
  const std::uint32_t* __restrict nbr = in.nbr;
  const std::size_t stride = in.stride;
  const std::uint32_t slots = in.slots, m = in.m;
  const std::size_t n = in.n;
  double *fx = in.fx, *fy = in.fy, *fz = in.fz;
  double* const* stress = in.stress;
  double* el = in.el;
  const __m512d vk = _mm512_set1_pd(in.k), half = _mm512_set1_pd(0.5);
  const __m512d vlx = _mm512_set1_pd(in.lx), vilx = _mm512_set1_pd(in.ilx), vly = _mm512_set1_pd(in.ly),
                vily = _mm512_set1_pd(in.ily), vlz = _mm512_set1_pd(in.lz), vilz = _mm512_set1_pd(in.ilz);
  constexpr int kRound = _MM_FROUND_TO_NEAREST_INT | _MM_FROUND_NO_EXC;
  const double k = in.k;
  const std::uint32_t* __restrict cnt = in.cnt;
  {
    const __mmask8 lanes = m - t >= 8 ? static_cast<__mmask8>(0xFF) : static_cast<__mmask8>((1u << (m - t)) - 1u);
    const __m256i count = _mm256_maskz_loadu_epi32(lanes, cnt + t);
    __m512d xa, ya, za;
    load_xyz(X + 3 * (static_cast<std::size_t>(in.first) + t), m - t, xa, ya, za);
    const __m512d ra = UniformRadius ? _mm512_set1_pd(radius[0]) : _mm512_maskz_loadu_pd(lanes, radius + in.first + t);
    __m512d ax = _mm512_setzero_pd(), ay = _mm512_setzero_pd(), az = _mm512_setzero_pd();
    __m512d sxx = _mm512_setzero_pd(), syy = sxx, szz = sxx, syz = sxx, sxz = sxx, sxy = sxx, energy = sxx, contacts = sxx;
    // per side of a pair, half its energy: linear k overlap^2 / 4 (the sum of overlap^2 times
    // k/4), Hertz (2/5) F overlap / 2 (the sum of F overlap times 1/5)
    const __m512d energy_factor = _mm512_set1_pd(Hertz ? 0.2 : 0.25 * k);
    const __m256i last_particle = _mm256_set1_epi32(static_cast<int>(n - 1));
    const std::uint64_t consecutive = in.consecutive ? in.consecutive[t / 8] : 0;
    const std::uint32_t* __restrict packed = in.packed ? in.packed + in.packed_start[t / 8] : nullptr;
    for (std::uint32_t slot = 0; slot < slots; ++slot) {
      const bool run = (consecutive >> slot) & 1u;  // neighbours j .. j + 7
      const __mmask8 valid = _mm256_mask_cmpgt_epu32_mask(lanes, count, _mm256_set1_epi32(static_cast<int>(slot)));
      // this slot's entries: valid indices in every lane (list padding), or only the first of a run
      const std::uint32_t* __restrict jj;
      if (packed) {
        // one stream, read in order (the hardware prefetcher follows it)
        jj = packed;
        packed += run ? 1 : 8;
        if (!valid) continue;
      } else {
        if (!valid) continue;
        jj = nbr + slot * stride + t;
        // the list is slot-major: as many streams as slots, more than the hardware prefetcher
        // follows on its own (15 % faster with this hint); and the positions of this slot's
        // neighbours two groups ahead (first and last lane; mostly neighbours of consecutive
        // particles; 3-10 % faster)
        _mm_prefetch(reinterpret_cast<const char*>(jj + 128), _MM_HINT_T0);
        _mm_prefetch(reinterpret_cast<const char*>(X + 3 * jj[16]), _MM_HINT_T0);
        _mm_prefetch(reinterpret_cast<const char*>(X + 3 * jj[23]), _MM_HINT_T0);
      }
      const __m256i j = run ? _mm256_add_epi32(_mm256_set1_epi32(static_cast<int>(jj[0])), _mm256_setr_epi32(0, 1, 2, 3, 4, 5, 6, 7))
                            : _mm256_loadu_si256(reinterpret_cast<const __m256i*>(jj));
      const __m512d zero = _mm512_setzero_pd();
      // Neighbour positions: a window of the lane copy, a run, or eight loads and a transpose
      // (gather_xyz; 3-double loads for groups that hold the last particle, which has no next one).
      __m512d xj, yj, zj;
      const std::int16_t window = in.windows ? in.windows[(t / 8) * slots + slot] : NeighbourList::kNoWindow;
      if (window != NeighbourList::kNoWindow) [[likely]] {
        // all eight in [w, w + 16): two loads and a permutation a coordinate
        const std::uint32_t w = static_cast<std::uint32_t>(static_cast<long>(in.first + t) + window);
        const __m512i pick = _mm512_cvtepu32_epi64(_mm256_sub_epi32(j, _mm256_set1_epi32(static_cast<int>(w))));
        xj = _mm512_permutex2var_pd(_mm512_loadu_pd(in.lane_x + w), pick, _mm512_loadu_pd(in.lane_x + w + 8));
        yj = _mm512_permutex2var_pd(_mm512_loadu_pd(in.lane_y + w), pick, _mm512_loadu_pd(in.lane_y + w + 8));
        zj = _mm512_permutex2var_pd(_mm512_loadu_pd(in.lane_z + w), pick, _mm512_loadu_pd(in.lane_z + w + 8));
      } else if (run) {
        // j .. j + 7: 24 consecutive doubles, three loads and six permutations
        load_xyz(X + 3 * static_cast<std::size_t>(jj[0]), 8, xj, yj, zj);
      } else {
        gather_xyz(X, jj, !_mm256_cmpeq_epi32_mask(j, last_particle), xj, yj, zj);
      }
      // one radius for all (monodisperse packings): no gather
      const __m512d rj = UniformRadius ? ra
                         : run        ? _mm512_loadu_pd(radius + jj[0])
                                      : _mm512_mask_i32gather_pd(zero, valid, j, radius, 8);
      __m512d dx = _mm512_sub_pd(xa, xj), dy = _mm512_sub_pd(ya, yj), dz = _mm512_sub_pd(za, zj);
      // minimum image, only along periodic axes (d -= L round(d / L), one fused step)
      if constexpr (PX) dx = _mm512_fnmadd_pd(vlx, _mm512_roundscale_pd(_mm512_mul_pd(dx, vilx), kRound), dx);
      if constexpr (PY) dy = _mm512_fnmadd_pd(vly, _mm512_roundscale_pd(_mm512_mul_pd(dy, vily), kRound), dy);
      if constexpr (PZ) dz = _mm512_fnmadd_pd(vlz, _mm512_roundscale_pd(_mm512_mul_pd(dz, vilz), kRound), dz);
      const __m512d r2 = _mm512_fmadd_pd(dz, dz, _mm512_fmadd_pd(dy, dy, _mm512_mul_pd(dx, dx)));
      const __m512d y = inverse_sqrt(r2);
      // c = k overlap / r = k (R / r - 1)
      const __m512d stretch = _mm512_fmsub_pd(_mm512_add_pd(ra, rj), y, _mm512_set1_pd(1.0));
      const __mmask8 touching = _mm512_mask_cmp_pd_mask(valid, stretch, zero, _CMP_GT_OQ);
      [[maybe_unused]] const __m512d overlap = Sampling || Hertz ? _mm512_fnmadd_pd(r2, y, _mm512_add_pd(ra, rj)) : zero;
      // c = F / r: linear k overlap / r; Hertz (4/3) E* sqrt(R* overlap) overlap / r (vk holds
      // (4/3) E*; R* = r_i r_j / (r_i + r_j), a0 / 2 for equal radii; open lanes give 0)
      __m512d c;
      if constexpr (Hertz) {
        const __m512d rstar = UniformRadius ? _mm512_mul_pd(half, ra) : _mm512_div_pd(_mm512_mul_pd(ra, rj), _mm512_add_pd(ra, rj));
        const __m512d root = _mm512_maskz_sqrt_pd(touching, _mm512_mul_pd(rstar, overlap));
        c = _mm512_maskz_mul_pd(touching, _mm512_mul_pd(vk, root), stretch);
      } else {
        c = _mm512_maskz_mul_pd(touching, vk, stretch);
      }
      ax = _mm512_mask3_fmadd_pd(c, dx, ax, touching);
      ay = _mm512_mask3_fmadd_pd(c, dy, ay, touching);
      az = _mm512_mask3_fmadd_pd(c, dz, az, touching);
      if constexpr (Sampling) {
        // arm c / r, arm = r_i - overlap / 2: a half of r when the radii are equal (the half
        // is applied to the sums)
        const __m512d w = UniformRadius ? c : _mm512_maskz_mul_pd(touching, _mm512_mul_pd(_mm512_fnmadd_pd(half, overlap, ra), c), y);
        const __m512d wx = _mm512_mul_pd(w, dx), wy = _mm512_mul_pd(w, dy), wz = _mm512_mul_pd(w, dz);
        sxx = _mm512_fmadd_pd(wx, dx, sxx);
        syy = _mm512_fmadd_pd(wy, dy, syy);
        szz = _mm512_fmadd_pd(wz, dz, szz);
        syz = _mm512_fmadd_pd(wy, dz, syz);
        sxz = _mm512_fmadd_pd(wx, dz, sxz);
        sxy = _mm512_fmadd_pd(wx, dy, sxy);
        if constexpr (Hertz)  // F overlap, F = c r = c r^2 / r
          energy = _mm512_mask3_fmadd_pd(_mm512_mul_pd(c, _mm512_mul_pd(r2, y)), overlap, energy, touching);
        else
          energy = _mm512_mask3_fmadd_pd(overlap, overlap, energy, touching);  // times k/4 after the slots
        contacts = _mm512_mask_add_pd(contacts, touching, contacts, _mm512_set1_pd(1.0));
      }
    }
    if constexpr (Sampling) {
      if constexpr (UniformRadius) {
        sxx = _mm512_mul_pd(half, sxx), syy = _mm512_mul_pd(half, syy), szz = _mm512_mul_pd(half, szz);
        syz = _mm512_mul_pd(half, syz), sxz = _mm512_mul_pd(half, sxz), sxy = _mm512_mul_pd(half, sxy);
      }
      _mm512_mask_storeu_pd(stress[0] + t, lanes, sxx);
      _mm512_mask_storeu_pd(stress[1] + t, lanes, syy);
      _mm512_mask_storeu_pd(stress[2] + t, lanes, szz);
      _mm512_mask_storeu_pd(stress[3] + t, lanes, syz);
      _mm512_mask_storeu_pd(stress[4] + t, lanes, sxz);
      _mm512_mask_storeu_pd(stress[5] + t, lanes, sxy);
      _mm512_mask_storeu_pd(el + t, lanes, _mm512_mul_pd(energy_factor, energy));
      _mm512_mask_storeu_pd(in.zc + t, lanes, contacts);
    }
    if constexpr (Kick) {
      double* v = in.V + 3 * (static_cast<std::size_t>(in.first) + t);
      __m512d vx, vy, vz;
      load_xyz(v, m - t, vx, vy, vz);
      const __m512d h = _mm512_mul_pd(_mm512_set1_pd(in.half_kick), _mm512_maskz_loadu_pd(lanes, in.inv_m + in.first + t));
      for (int kick = 0; kick < 2; ++kick) {
        vx = _mm512_fmadd_pd(h, ax, vx), vy = _mm512_fmadd_pd(h, ay, vy), vz = _mm512_fmadd_pd(h, az, vz);
        if (Sampling && kick == 0) {  // the closed step's velocities, for the sample's motion sums
          _mm512_mask_storeu_pd(in.ux + t, lanes, vx);
          _mm512_mask_storeu_pd(in.uy + t, lanes, vy);
          _mm512_mask_storeu_pd(in.uz + t, lanes, vz);
        }
      }
      const __m512d v2 = _mm512_fmadd_pd(vz, vz, _mm512_fmadd_pd(vy, vy, _mm512_mul_pd(vx, vx)));  // as speed2
      max_speed2 = _mm512_mask_max_pd(max_speed2, lanes, max_speed2, v2);
      store_xyz(v, m - t, vx, vy, vz);
    } else {
      _mm512_mask_storeu_pd(fx + t, lanes, ax);
      _mm512_mask_storeu_pd(fy + t, lanes, ay);
      _mm512_mask_storeu_pd(fz + t, lanes, az);
    }
  }
}

// The slot loop of a block, group by group. images: per particle of the block, the axes along
// which some listed pair crosses the box (NeighbourList::image_axes); periodic: the box's.
// Returns the largest |v|^2 after the kicks (Kick), else 0.
template <bool Sampling, bool UniformRadius, bool Kick, bool Hertz>
double avx512_slots(const BlockSlots& in, const std::uint8_t* images, unsigned periodic) {
  __m512d max_speed2 = _mm512_setzero_pd();
  for (std::uint32_t t = 0; t < in.m; t += 8) {
    std::uint64_t g;  // the group's eight flags (the array is padded: a short last group reads past the block)
    std::memcpy(&g, images + t, 8);
    g |= g >> 32, g |= g >> 16, g |= g >> 8;
    switch (static_cast<unsigned>(g) & periodic & 7u) {
      case 0: avx512_group<Sampling, false, false, false, UniformRadius, Kick, Hertz>(in, t, max_speed2); break;
      case 1: avx512_group<Sampling, true, false, false, UniformRadius, Kick, Hertz>(in, t, max_speed2); break;
      case 2: avx512_group<Sampling, false, true, false, UniformRadius, Kick, Hertz>(in, t, max_speed2); break;
      case 3: avx512_group<Sampling, true, true, false, UniformRadius, Kick, Hertz>(in, t, max_speed2); break;
      case 4: avx512_group<Sampling, false, false, true, UniformRadius, Kick, Hertz>(in, t, max_speed2); break;
      case 5: avx512_group<Sampling, true, false, true, UniformRadius, Kick, Hertz>(in, t, max_speed2); break;
      case 6: avx512_group<Sampling, false, true, true, UniformRadius, Kick, Hertz>(in, t, max_speed2); break;
      default: avx512_group<Sampling, true, true, true, UniformRadius, Kick, Hertz>(in, t, max_speed2); break;
    }
  }
  return _mm512_reduce_max_pd(max_speed2);
}
#endif

}  // namespace

// A normal spring alone (the reference law's linear spring, or Hertz; no damping, no tangential
// force): the same pair formula as the generic kernel with that part alone, vectorised across
// the particles of a block. For each neighbour slot
// a branch-free loop over the block's particles reads their slot entry (consecutive, thanks to
// the slot-major list), gathers the neighbour's position and radius, and adds the pair force
// to block-local accumulators; padding entries and open pairs contribute exactly zero. The
// periodic image is a multiply-add (length 0 along bounded axes). Each particle's force is the
// sum over its neighbours in slot order: the same numbers for any number of threads.
template <class Normal, bool Sampling, bool KickTwice>
void normal_spring_pass(System& s, const Normal& normal, double half_kick, ForceSample* sample) {
  constexpr bool kHertz = std::is_same_v<Normal, HertzSpring>;
  static_assert(kHertz || std::is_same_v<Normal, LinearSpring>, "a normal part without a vector kernel here");
  auto& p = s.particles;
  const double* __restrict X = &p.position.data()->x;  // x, y, z interleaved (stride 3)
  const double* __restrict radius = p.radius.data();
  double* __restrict F = &p.force.data()->x;
  double* __restrict V = &p.velocity.data()->x;
  const double* __restrict inv_m = p.inv_mass.data();
  const std::uint32_t* __restrict counts = s.neighbours.counts().data();
  const std::uint32_t* __restrict nbr = s.neighbours.indices().data();
  const std::size_t stride = s.neighbours.stride();
  const std::uint32_t slots = static_cast<std::uint32_t>(s.neighbours.slots());
  // linear: k; Hertz: (4/3) E*, the prefactor of sqrt(R* overlap) overlap
  const double k = [&] {
    if constexpr (kHertz) return (4.0 / 3.0) * normal.modulus;
    else return normal.stiffness;
  }();
  const ImageLengths image = image_lengths(s.box);
  const double lx = image.lx, ilx = image.ilx, ly = image.ly, ily = image.ily, lz = image.lz, ilz = image.ilz;
  // Work blocks: when sampling, groups of whole layer blocks (the sums are per layer block);
  // otherwise the wide blocks (the forces are the same: each particle sums its own neighbours
  // in slot order, whatever the blocks).
  const std::uint32_t* layer_block_start = s.cache.block_start.data();
  const std::uint32_t* groups = s.cache.layer_block_groups.data();
  const std::size_t blocks = Sampling ? s.cache.layer_block_groups.size() - 1 : s.cache.wide_block_start.size() - 1;
  const std::uint32_t* wide_start = s.cache.wide_block_start.data();
  double* block_values = Sampling ? sample->block_values.data() : nullptr;
  const int recorded_layers = Sampling ? sample->geometry.layers : 0;
  const bool rotations = p.has_rotations();
  // the pass closes the step: its velocities are the ones the sample records
  if constexpr (Sampling) sample->has_motion = KickTwice || half_kick > 0.0;
  const std::uint8_t* images = s.neighbours.image_axes().data();
  const unsigned periodic = image.periodic;
  const bool uniform = s.neighbours.uniform_radius();
#ifdef GRANWAVE_AVX512
  // The lane copy pays while a packing's data stay in the caches; beyond, the traffic of a
  // second copy of the positions costs more than the loads it saves. Measured (1 thread, a
  // whole step): 3,232 particles 8 % faster, 51,200 8 % slower, 323,200 16 % slower.
  const bool use_lanes = p.size() <= kLaneParticles;
  if (!use_lanes && !s.cache.lanes.x.empty()) s.cache.lanes.release();
  if (use_lanes && !s.cache.lanes.current) s.cache.lanes.refresh(p.position);
  s.cache.lanes.current = false;  // until something that moves the particles writes it again
  const double *lane_x = s.cache.lanes.x.data(), *lane_y = s.cache.lanes.y.data(), *lane_z = s.cache.lanes.z.data();
#endif
  (void)images, (void)periodic, (void)uniform, (void)k;
  const bool prefetch_kicks = (KickTwice || half_kick > 0.0) && p.size() > kLaneParticles;

  double max_speed2 = 0.0;
#pragma omp parallel for schedule(static) reduction(max : max_speed2) if (blocks > 1 && p.size() > 1024)
  for (std::size_t b = 0; b < blocks; ++b) {
    const std::uint32_t a0 = Sampling ? layer_block_start[groups[b]] : wide_start[b];
    const std::uint32_t m = (Sampling ? layer_block_start[groups[b + 1]] : wide_start[b + 1]) - a0;
    alignas(64) double fx[kMaxBlock], fy[kMaxBlock], fz[kMaxBlock];
    alignas(64) double sxx[Sampling ? kMaxBlock : 1], syy[Sampling ? kMaxBlock : 1], szz[Sampling ? kMaxBlock : 1];
    alignas(64) double syz[Sampling ? kMaxBlock : 1], sxz[Sampling ? kMaxBlock : 1], sxy[Sampling ? kMaxBlock : 1];
    alignas(64) double el[Sampling ? kMaxBlock : 1], zc[Sampling ? kMaxBlock : 1];
    alignas(64) double ux[Sampling ? kMaxBlock : 1], uy[Sampling ? kMaxBlock : 1], uz[Sampling ? kMaxBlock : 1];
    const std::uint32_t* __restrict cnt = counts + a0;
    // The velocities and inverse masses that the kicks after the slot loop read and write:
    // asked for now (into L2), they arrive while the slots are computed. Large packings only,
    // whose data come from memory (320,000 spheres: a fused step 13 % faster); in the caches
    // the hints cost more than they save.
    if (prefetch_kicks) {
      for (std::uint32_t q = 0; q < 3 * m; q += 8) __builtin_prefetch(V + 3 * a0 + q, 0, 2);
      for (std::uint32_t q = 0; q < m; q += 8) __builtin_prefetch(inv_m + a0 + q, 0, 2);
    }
    bool kicked = false;  // by the slot loop already
#ifdef GRANWAVE_AVX512
    {
      double* const stress[6] = {sxx, syy, szz, syz, sxz, sxy};
      const std::int16_t* windows =
          use_lanes && a0 % 8 == 0 ? s.neighbours.windows().data() + (a0 / 8) * slots : nullptr;
      const bool aligned = !use_lanes && a0 % 8 == 0;  // the block's groups are the list's groups of eight
      const std::uint64_t* consecutive = aligned ? s.neighbours.consecutive_slots().data() + a0 / 8 : nullptr;
      const bool packed = aligned && !s.neighbours.packed_indices().empty();
      const std::uint32_t* packed_indices = packed ? s.neighbours.packed_indices().data() : nullptr;
      const std::uint32_t* packed_start = packed ? s.neighbours.packed_start().data() + a0 / 8 : nullptr;
      const BlockSlots in{X,  radius, nbr + a0, stride, slots,  cnt,    m,      p.size(), fx,      fy,    fz, k,
                          lx, ilx,    ly,       ily,    lz,     ilz,    stress, el,     zc,     a0,       lane_x,  lane_y,
                          lane_z, windows, consecutive, packed_indices, packed_start, V, inv_m, half_kick,
                          ux, uy, uz};
      // a fused step (KickTwice): the groups do the kicks too
      const double v2 = uniform ? avx512_slots<Sampling, true, KickTwice, kHertz>(in, images + a0, periodic)
                                : avx512_slots<Sampling, false, KickTwice, kHertz>(in, images + a0, periodic);
      if constexpr (KickTwice) max_speed2 = std::max(max_speed2, v2), kicked = true;
    }
#else
    alignas(64) double xi[kMaxBlock], yi[kMaxBlock], zi[kMaxBlock], ri[kMaxBlock];
    for (std::uint32_t t = 0; t < m; ++t) {
      xi[t] = X[3 * (a0 + t)];
      yi[t] = X[3 * (a0 + t) + 1];
      zi[t] = X[3 * (a0 + t) + 2];
      ri[t] = uniform ? radius[0] : radius[a0 + t];  // (monodisperse: one stream less)
      fx[t] = fy[t] = fz[t] = 0.0;
      if constexpr (Sampling) sxx[t] = syy[t] = szz[t] = syz[t] = sxz[t] = sxy[t] = el[t] = zc[t] = 0.0;
    }
    for (std::uint32_t slot = 0; slot < slots; ++slot) {
      const std::uint32_t* __restrict js = nbr + slot * stride + a0;
#pragma omp simd
      for (std::uint32_t t = 0; t < m; ++t) {
        const std::uint32_t j = js[t];
        double dx = xi[t] - X[3 * j], dy = yi[t] - X[3 * j + 1], dz = zi[t] - X[3 * j + 2];
        dx -= lx * round_to_integer(dx * ilx);
        dy -= ly * round_to_integer(dy * ily);
        dz -= lz * round_to_integer(dz * ilz);
        const double r2 = dx * dx + dy * dy + dz * dz;
        const double r = std::sqrt(r2);
        const double overlap = ri[t] + radius[j] - r;
        const bool touching = slot < cnt[t] && overlap > 0.0;
        // force on the particle = c * d, c = F / r
        const double rstar = kHertz ? (uniform ? 0.5 * ri[t] : reduced(ri[t], radius[j])) : 0.0;
        const double c = touching ? normal.force(ContactPair{overlap, rstar}) / r : 0.0;
        fx[t] += c * dx;
        fy[t] += c * dy;
        fz[t] += c * dz;
        if constexpr (Sampling) {
          // arm * f_a * n_b with f = c d, n = d / r, arm = r_i - overlap / 2
          const double w = touching ? (ri[t] - 0.5 * overlap) * c / r : 0.0;
          sxx[t] += w * dx * dx;
          syy[t] += w * dy * dy;
          szz[t] += w * dz * dz;
          syz[t] += w * dy * dz;
          sxz[t] += w * dx * dz;
          sxy[t] += w * dx * dy;
          el[t] += touching ? 0.5 * normal.energy(ContactPair{overlap, rstar}) : 0.0;  // each pair is seen from both sides
          zc[t] += touching ? 1.0 : 0.0;
        }
      }
    }
#endif
    // the kicks; when sampling, each layer block's sums, over its particles in order
    const std::uint32_t first_layer_block = Sampling ? groups[b] : 0;
    const std::uint32_t end_layer_block = Sampling ? groups[b + 1] : kicked ? 0 : 1;
    for (std::uint32_t lb = first_layer_block; lb < end_layer_block; ++lb) {
      const std::uint32_t t0 = Sampling ? layer_block_start[lb] - a0 : 0;
      const std::uint32_t t1 = Sampling ? layer_block_start[lb + 1] - a0 : m;
      BlockMotion motion;  // (Sampling) the velocities at the end of this step
      const int block_layer = Sampling ? p.layer[a0 + t0] : 0;
      if (kicked) {
        // by the groups, which kept the velocities of the closed step
        if constexpr (Sampling)
          for (std::uint32_t t = t0; t < t1; ++t)
            motion.add(p, a0 + t, Vec3{ux[t], uy[t], uz[t]}, block_layer, recorded_layers, rotations);
      } else {
        for (std::uint32_t t = t0; t < t1; ++t) {
          const std::uint32_t a = a0 + t;
          const Vec3 f{fx[t], fy[t], fz[t]};
          if constexpr (!KickTwice) {
            F[3 * a] = f.x, F[3 * a + 1] = f.y, F[3 * a + 2] = f.z;
            if (half_kick <= 0.0) continue;
          }
          // the closing kick; with KickTwice also the next step's opening kick, as on its own
          const double h = half_kick * inv_m[a];
          Vec3 u{V[3 * a], V[3 * a + 1], V[3 * a + 2]};
          add_scaled(u, h, f);
          if constexpr (Sampling) motion.add(p, a, u, block_layer, recorded_layers, rotations);
          if constexpr (KickTwice) {
            add_scaled(u, h, f);
            max_speed2 = std::max(max_speed2, speed2(u));  // as kick_drift finds it
          }
          V[3 * a] = u.x, V[3 * a + 1] = u.y, V[3 * a + 2] = u.z;
        }
      }
      if constexpr (Sampling) {
        // xx yy zz yz xz xy of each share slot (slot kShareReach: the block's own layer, the
        // only one without shared slabs)
        double block_stress[kShareSlots][6] = {};
        double block_elastic = 0.0, block_contacts = 0.0;
        const double slab = sample->geometry.slab_thickness;
        for (std::uint32_t t = t0; t < t1; ++t) {
          const std::uint32_t a = a0 + t;
          block_elastic += el[t];
          if (p.frozen[a] || block_layer < 0 || block_layer >= recorded_layers) continue;
          const double tensor[6] = {sxx[t], syy[t], szz[t], syz[t], sxz[t], sxy[t]};
          if (slab > 0.0) {
            double shares[kShareSlots];
            slab_shares(p.position[a].z, p.radius[a], block_layer, slab, shares);
            for (int j = 0; j < kShareSlots; ++j)
              if (shares[j] != 0.0)
                for (int c = 0; c < 6; ++c) block_stress[j][c] += shares[j] * tensor[c];
          } else {
            for (int c = 0; c < 6; ++c) block_stress[kShareReach][c] += tensor[c];
          }
          block_contacts += zc[t];
        }
        double* out = block_values + kBlockValues * lb;
        for (int j = 0; j < kShareSlots; ++j) {
          if (j != kShareReach && !(slab > 0.0)) continue;
          const double* b = block_stress[j];
          double* o = share_tally(out, j);
          o[0] = b[0], o[1] = b[5], o[2] = b[4];
          o[3] = b[5], o[4] = b[1], o[5] = b[3];
          o[6] = b[4], o[7] = b[3], o[8] = b[2];
        }
        out[kTallyElastic] = block_elastic;
        motion.store(out + kTallyMotion);
        out[kTallyContacts] = block_contacts;
      }
    }
  }
  if constexpr (KickTwice) s.stepping.kicked_max_speed2 = max_speed2;
}
template void normal_spring_pass<LinearSpring, false, false>(System&, const LinearSpring&, double, ForceSample*);
template void normal_spring_pass<LinearSpring, true, false>(System&, const LinearSpring&, double, ForceSample*);
template void normal_spring_pass<LinearSpring, false, true>(System&, const LinearSpring&, double, ForceSample*);
template void normal_spring_pass<LinearSpring, true, true>(System&, const LinearSpring&, double, ForceSample*);
template void normal_spring_pass<HertzSpring, false, false>(System&, const HertzSpring&, double, ForceSample*);
template void normal_spring_pass<HertzSpring, true, false>(System&, const HertzSpring&, double, ForceSample*);
template void normal_spring_pass<HertzSpring, false, true>(System&, const HertzSpring&, double, ForceSample*);
template void normal_spring_pass<HertzSpring, true, true>(System&, const HertzSpring&, double, ForceSample*);

}  // namespace granwave::force_detail
