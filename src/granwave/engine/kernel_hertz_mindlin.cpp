// The kernel of Hertz + Mindlin with Coulomb friction (no damping, no rolling part), vectorised
// by hand in AVX-512, eight particles a lane each: the frictional law of real sand, the one the
// generic kernel runs slowest (the compiler does not vectorise its slider). Builds without
// AVX-512 run this law on the generic kernel (kHertzMindlinKernel, kernels.hpp).
//
// The pair formulas are those of contact/normal_hertz.hpp, tangential_mindlin.hpp and
// spring_slider.hpp, in the generic kernel's order (kernel_generic.cpp), written for lanes:
//   d = x_a - x_j (minimum image), 1/r = inverse_sqrt(r^2), overlap = r_a + r_j - r, n = d / r;
//   a = sqrt(R* overlap), F_n = (4/3) E* a overlap, k_t = 8 G* a;
//   v_t: the tangential part of v_a - v_j - (arm_a w_a + arm_j w_j) x n (arms to the contact point;
//   the spin term rounded alike from both ends, so that their springs are exact opposites);
//   xi: the history turned into the tangent plane, keeping its length, plus dt v_t;
//   f_t = -k_t xi, capped at mu F_n (then xi = -f_t / k_t);
//   force on a F_n n + f_t, torque -arm_a n x f_t; with Sampling the Love-Weber sums
//   arm_a f n and half the pair's elastic energy, (2/5) F_n overlap / 2 + k_t |xi|^2 / 4.
// 1/r and the length-keeping factor sqrt(|h|^2 / |h_t|^2) come from inverse_sqrt (1.5 ulp),
// the other roots and quotients are exact; the square root and division of the Coulomb cut run
// only for groups where some pair slides. The numbers agree with the generic kernel's to a few
// ulp (not bit for bit) and are the same for any number of threads: each particle sums its
// neighbours in slot order, each block its particles in order.
#include <cfloat>
#include <cstring>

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

#if defined(__AVX512F__) && defined(__AVX512VL__)

namespace {

// What the slot loop of one work block reads and writes.
struct MindlinBlock {
  const double* __restrict X;  // all positions, x y z interleaved
  const double* __restrict V;  // all velocities
  const double* __restrict W;  // all angular velocities
  const double* __restrict radius;
  const std::uint32_t* __restrict nbr;  // the block's first entry of slot 0
  double* __restrict H;                 // the tangential history of that entry (x y z interleaved)
  std::size_t stride;
  std::uint32_t slots;
  const std::uint32_t* __restrict cnt;  // the block's neighbour counts
  std::uint32_t m;                      // particles in the block
  std::uint32_t first;                  // the block's first particle
  std::size_t n;                        // particles in all
  double hertz;                         // (4/3) E*
  double mindlin;                       // 8 G*
  double friction;                      // mu
  double dt;
  double lx, ilx, ly, ily, lz, ilz;  // periodic lengths and their inverses (0 along bounded axes)
  double* __restrict F;  // all forces, x y z interleaved (the block's are written)
  double* __restrict T;  // all torques
  double* const* stress;  // 9 rows, row-major arm f_a n_b
  double* el;
  double* zc;             // touching neighbours
  const std::uint64_t* consecutive;  // NeighbourList::consecutive_slots from the block's first group, or null
  const std::uint8_t* images;        // NeighbourList::image_axes from the block's first particle
  unsigned periodic;                 // the box's periodic axes (bits x, y, z)
};

__m512d dot3(__m512d ax, __m512d ay, __m512d az, __m512d bx, __m512d by, __m512d bz) {
  return _mm512_fmadd_pd(az, bz, _mm512_fmadd_pd(ay, by, _mm512_mul_pd(ax, bx)));
}

// The group of eight particles from t of a block. Image: some pair of the group may cross the
// box (else the minimum image is skipped: it is exactly zero then).
template <bool Sampling, bool UniformRadius, bool Image>
[[gnu::always_inline]] inline void mindlin_group(const MindlinBlock& in, std::uint32_t t) {
  const std::uint32_t m = in.m, left = m - t;
  const __mmask8 lanes = left >= 8 ? static_cast<__mmask8>(0xFF) : static_cast<__mmask8>((1u << left) - 1u);
  const __m256i count = _mm256_maskz_loadu_epi32(lanes, in.cnt + t);
  const std::size_t a = static_cast<std::size_t>(in.first) + t;
  __m512d xa, ya, za, vax, vay, vaz, wax, way, waz;
  load_xyz(in.X + 3 * a, left, xa, ya, za);
  load_xyz(in.V + 3 * a, left, vax, vay, vaz);
  load_xyz(in.W + 3 * a, left, wax, way, waz);
  const __m512d zero = _mm512_setzero_pd(), one = _mm512_set1_pd(1.0), half = _mm512_set1_pd(0.5);
  const __m512d ra = UniformRadius ? _mm512_set1_pd(in.radius[0]) : _mm512_maskz_loadu_pd(lanes, in.radius + a);
  const __m512d vlx = _mm512_set1_pd(in.lx), vilx = _mm512_set1_pd(in.ilx), vly = _mm512_set1_pd(in.ly),
                vily = _mm512_set1_pd(in.ily), vlz = _mm512_set1_pd(in.lz), vilz = _mm512_set1_pd(in.ilz);
  const __m512d hertz = _mm512_set1_pd(in.hertz), mindlin = _mm512_set1_pd(in.mindlin),
                friction = _mm512_set1_pd(in.friction), dt = _mm512_set1_pd(in.dt);
  constexpr int kRound = _MM_FROUND_TO_NEAREST_INT | _MM_FROUND_NO_EXC;
  const __m256i last_particle = _mm256_set1_epi32(static_cast<int>(in.n - 1));
  __m512d fx = zero, fy = zero, fz = zero, tx = zero, ty = zero, tz = zero;
  __m512d s[9] = {zero, zero, zero, zero, zero, zero, zero, zero, zero};
  __m512d energy = zero, contacts = zero;
  const std::uint64_t consecutive = in.consecutive ? in.consecutive[t / 8] : 0;
  for (std::uint32_t slot = 0; slot < in.slots; ++slot) {
    const __mmask8 valid = _mm256_mask_cmpgt_epu32_mask(lanes, count, _mm256_set1_epi32(static_cast<int>(slot)));
    if (!valid) continue;
    const std::uint32_t* __restrict jj = in.nbr + slot * in.stride + t;
    double* __restrict h = in.H + 3 * (slot * in.stride + t);
    // the list is slot-major: many streams; ask for the next groups' entries and histories
    _mm_prefetch(reinterpret_cast<const char*>(jj + 64), _MM_HINT_T0);
    _mm_prefetch(reinterpret_cast<const char*>(h + 3 * 32), _MM_HINT_T0);
    _mm_prefetch(reinterpret_cast<const char*>(h + 3 * 32 + 8), _MM_HINT_T0);
    _mm_prefetch(reinterpret_cast<const char*>(h + 3 * 32 + 16), _MM_HINT_T0);
    __m512d xj, yj, zj, vjx, vjy, vjz, wjx, wjy, wjz, rj;
    const __m256i j = _mm256_loadu_si256(reinterpret_cast<const __m256i*>(jj));
    if ((consecutive >> slot) & 1u) {
      // neighbours j .. j + 7 (lattice order): three loads and six permutations an array
      const std::size_t j0 = jj[0];
      load_xyz(in.X + 3 * j0, 8, xj, yj, zj);
      load_xyz(in.V + 3 * j0, 8, vjx, vjy, vjz);
      load_xyz(in.W + 3 * j0, 8, wjx, wjy, wjz);
      rj = UniformRadius ? ra : _mm512_loadu_pd(in.radius + j0);
    } else {
      const bool whole = !_mm256_cmpeq_epi32_mask(j, last_particle);
      gather_xyz(in.X, jj, whole, xj, yj, zj);
      gather_xyz(in.V, jj, whole, vjx, vjy, vjz);
      gather_xyz(in.W, jj, whole, wjx, wjy, wjz);
      rj = UniformRadius ? ra : _mm512_mask_i32gather_pd(ra, valid, j, in.radius, 8);
    }
    __m512d dx = _mm512_sub_pd(xa, xj), dy = _mm512_sub_pd(ya, yj), dz = _mm512_sub_pd(za, zj);
    if constexpr (Image) {
      dx = _mm512_fnmadd_pd(vlx, _mm512_roundscale_pd(_mm512_mul_pd(dx, vilx), kRound), dx);
      dy = _mm512_fnmadd_pd(vly, _mm512_roundscale_pd(_mm512_mul_pd(dy, vily), kRound), dy);
      dz = _mm512_fnmadd_pd(vlz, _mm512_roundscale_pd(_mm512_mul_pd(dz, vilz), kRound), dz);
    }
    // padding entries (the particle itself, r = 0) and lanes past the block get r^2 = 1
    const __m512d r2 = _mm512_mask_blend_pd(valid, one, dot3(dx, dy, dz, dx, dy, dz));
    const __m512d inv_r = inverse_sqrt(r2);
    const __m512d reach = _mm512_add_pd(ra, rj);
    const __m512d overlap_all = _mm512_fnmadd_pd(r2, inv_r, reach);  // reach - r
    const __mmask8 touching = _mm512_mask_cmp_pd_mask(valid, overlap_all, zero, _CMP_GT_OQ);
    const __m512d overlap = _mm512_maskz_mov_pd(touching, overlap_all);
    const __m512d nx = _mm512_maskz_mul_pd(touching, dx, inv_r), ny = _mm512_maskz_mul_pd(touching, dy, inv_r),
                  nz = _mm512_maskz_mul_pd(touching, dz, inv_r);
    // R* (a0 / 2 for equal radii), contact radius, normal force, tangential stiffness
    const __m512d rstar = UniformRadius ? _mm512_mul_pd(half, ra) : _mm512_div_pd(_mm512_mul_pd(ra, rj), reach);
    const __m512d contact = _mm512_maskz_sqrt_pd(touching, _mm512_mul_pd(rstar, overlap));
    const __m512d fn = _mm512_mul_pd(_mm512_mul_pd(hertz, contact), overlap);
    const __m512d kt = _mm512_mul_pd(mindlin, contact);
    // the arms to the contact point and the slip velocity there, its tangential part
    const __m512d arm_a = _mm512_fnmadd_pd(half, overlap, ra), arm_j = _mm512_fnmadd_pd(half, overlap, rj);
    // o = arm_a w_a + arm_j w_j: both products rounded, then added, so that both ends of the pair
    // get the same bits (an FMA would round each end's own product less). The products with an
    // explicit rounding mode: the compiler fuses a plain product into the add (measured: the ends
    // then differ), not these.
    constexpr int kNearest = _MM_FROUND_TO_NEAREST_INT | _MM_FROUND_NO_EXC;
    const __m512d ox = _mm512_add_pd(_mm512_mul_round_pd(arm_a, wax, kNearest), _mm512_mul_round_pd(arm_j, wjx, kNearest));
    const __m512d oy = _mm512_add_pd(_mm512_mul_round_pd(arm_a, way, kNearest), _mm512_mul_round_pd(arm_j, wjy, kNearest));
    const __m512d oz = _mm512_add_pd(_mm512_mul_round_pd(arm_a, waz, kNearest), _mm512_mul_round_pd(arm_j, wjz, kNearest));
    // v_c = v_a - v_j - o x n
    const __m512d vcx = _mm512_fmadd_pd(oz, ny, _mm512_fnmadd_pd(oy, nz, _mm512_sub_pd(vax, vjx)));
    const __m512d vcy = _mm512_fmadd_pd(ox, nz, _mm512_fnmadd_pd(oz, nx, _mm512_sub_pd(vay, vjy)));
    const __m512d vcz = _mm512_fmadd_pd(oy, nx, _mm512_fnmadd_pd(ox, ny, _mm512_sub_pd(vaz, vjz)));
    const __m512d vcn = dot3(vcx, vcy, vcz, nx, ny, nz);
    const __m512d vtx = _mm512_fnmadd_pd(vcn, nx, vcx), vty = _mm512_fnmadd_pd(vcn, ny, vcy),
                  vtz = _mm512_fnmadd_pd(vcn, nz, vcz);
    // the history (zero for open pairs), turned into the tangent plane keeping its length
    __m512d hx, hy, hz;
    load_xyz(h, left, hx, hy, hz);
    hx = _mm512_maskz_mov_pd(touching, hx), hy = _mm512_maskz_mov_pd(touching, hy), hz = _mm512_maskz_mov_pd(touching, hz);
    const __m512d old2 = dot3(hx, hy, hz, hx, hy, hz);
    const __m512d hn = dot3(hx, hy, hz, nx, ny, nz);
    const __m512d px = _mm512_fnmadd_pd(hn, nx, hx), py = _mm512_fnmadd_pd(hn, ny, hy), pz = _mm512_fnmadd_pd(hn, nz, hz);
    const __m512d new2 = dot3(px, py, pz, px, py, pz);
    // sqrt(old2 / new2) = old2 / sqrt(old2 new2), or 1 where the projection is zero (or so
    // short, |h| < 1e-77 m, that old2 new2 is not a normal number: then the length is not given
    // back, a change far below anything a force could show)
    const __mmask8 turned = _mm512_cmp_pd_mask(_mm512_mul_pd(old2, new2), _mm512_set1_pd(DBL_MIN), _CMP_GE_OQ);
    const __m512d keep = _mm512_mask_mul_pd(one, turned, old2, inverse_sqrt(_mm512_mask_mul_pd(one, turned, old2, new2)));
    const __m512d lx = _mm512_fmadd_pd(dt, vtx, _mm512_mul_pd(keep, px));
    const __m512d ly = _mm512_fmadd_pd(dt, vty, _mm512_mul_pd(keep, py));
    const __m512d lz = _mm512_fmadd_pd(dt, vtz, _mm512_mul_pd(keep, pz));
    // the spring, and the Coulomb cut where it passes mu F_n
    // (open lanes: k_t = 0 and xi finite, so f_t = 0; their history is set to zero below)
    const __m512d minus_kt = _mm512_sub_pd(zero, kt);
    __m512d ftx = _mm512_mul_pd(minus_kt, lx), fty = _mm512_mul_pd(minus_kt, ly), ftz = _mm512_mul_pd(minus_kt, lz);
    __m512d nhx = lx, nhy = ly, nhz = lz;
    const __m512d limit = _mm512_mul_pd(friction, _mm512_max_pd(fn, zero));
    const __m512d f2 = dot3(ftx, fty, ftz, ftx, fty, ftz);
    const __mmask8 slides = _mm512_mask_cmp_pd_mask(touching, f2, _mm512_mul_pd(limit, limit), _CMP_GT_OQ);
    if (slides) {
      const __m512d scale = _mm512_maskz_div_pd(slides, limit, _mm512_mask_sqrt_pd(one, slides, f2));
      ftx = _mm512_mask_mul_pd(ftx, slides, scale, ftx);
      fty = _mm512_mask_mul_pd(fty, slides, scale, fty);
      ftz = _mm512_mask_mul_pd(ftz, slides, scale, ftz);
      const __m512d back = _mm512_mask_div_pd(one, slides, _mm512_set1_pd(-1.0), kt);  // -1 / k_t
      nhx = _mm512_mask_mul_pd(nhx, slides, back, ftx);
      nhy = _mm512_mask_mul_pd(nhy, slides, back, fty);
      nhz = _mm512_mask_mul_pd(nhz, slides, back, ftz);
    }
    // the history left: the new one where touching, zero where open (and for padding entries,
    // which no reader takes a history from)
    nhx = _mm512_maskz_mov_pd(touching, nhx), nhy = _mm512_maskz_mov_pd(touching, nhy), nhz = _mm512_maskz_mov_pd(touching, nhz);
    store_xyz(h, left, nhx, nhy, nhz);
    // force F_n n + f_t, torque -arm_a n x f_t
    const __m512d px_ = _mm512_fmadd_pd(fn, nx, ftx), py_ = _mm512_fmadd_pd(fn, ny, fty), pz_ = _mm512_fmadd_pd(fn, nz, ftz);
    fx = _mm512_add_pd(fx, px_), fy = _mm512_add_pd(fy, py_), fz = _mm512_add_pd(fz, pz_);
    const __m512d cx = _mm512_fmsub_pd(ny, ftz, _mm512_mul_pd(nz, fty));
    const __m512d cy = _mm512_fmsub_pd(nz, ftx, _mm512_mul_pd(nx, ftz));
    const __m512d cz = _mm512_fmsub_pd(nx, fty, _mm512_mul_pd(ny, ftx));
    tx = _mm512_fnmadd_pd(arm_a, cx, tx), ty = _mm512_fnmadd_pd(arm_a, cy, ty), tz = _mm512_fnmadd_pd(arm_a, cz, tz);
    if constexpr (Sampling) {
      const __m512d wx = _mm512_mul_pd(arm_a, px_), wy = _mm512_mul_pd(arm_a, py_), wz = _mm512_mul_pd(arm_a, pz_);
      s[0] = _mm512_fmadd_pd(wx, nx, s[0]), s[1] = _mm512_fmadd_pd(wx, ny, s[1]), s[2] = _mm512_fmadd_pd(wx, nz, s[2]);
      s[3] = _mm512_fmadd_pd(wy, nx, s[3]), s[4] = _mm512_fmadd_pd(wy, ny, s[4]), s[5] = _mm512_fmadd_pd(wy, nz, s[5]);
      s[6] = _mm512_fmadd_pd(wz, nx, s[6]), s[7] = _mm512_fmadd_pd(wz, ny, s[7]), s[8] = _mm512_fmadd_pd(wz, nz, s[8]);
      // half of (2/5) F_n overlap + k_t |xi|^2 / 2 (each pair is visited from both sides)
      const __m512d xi2 = dot3(nhx, nhy, nhz, nhx, nhy, nhz);
      energy = _mm512_fmadd_pd(_mm512_set1_pd(0.2), _mm512_mul_pd(fn, overlap), energy);
      energy = _mm512_fmadd_pd(_mm512_set1_pd(0.25), _mm512_mul_pd(kt, xi2), energy);
      contacts = _mm512_mask_add_pd(contacts, touching, contacts, one);
    }
  }
  // straight into the interleaved arrays (no copy from block buffers)
  store_xyz(in.F + 3 * a, left, fx, fy, fz);
  store_xyz(in.T + 3 * a, left, tx, ty, tz);
  if constexpr (Sampling) {
    for (int c = 0; c < 9; ++c) _mm512_mask_storeu_pd(in.stress[c] + t, lanes, s[c]);
    _mm512_mask_storeu_pd(in.el + t, lanes, energy);
    _mm512_mask_storeu_pd(in.zc + t, lanes, contacts);
  }
}

template <bool Sampling, bool UniformRadius>
void mindlin_slots(const MindlinBlock& in) {
  for (std::uint32_t t = 0; t < in.m; t += 8) {
    std::uint64_t g;  // the group's eight image flags (the array is padded: a short last group reads past the block)
    std::memcpy(&g, in.images + t, 8);
    g |= g >> 32, g |= g >> 16, g |= g >> 8;
    if (static_cast<unsigned>(g) & in.periodic & 7u) mindlin_group<Sampling, UniformRadius, true>(in, t);
    else mindlin_group<Sampling, UniformRadius, false>(in, t);
  }
}

}  // namespace

template <bool Sampling>
void hertz_mindlin_pass(System& s, const HertzSpring& normal, const MindlinTangential& tangential, double dt,
                        ForceSample* sample) {
  auto& p = s.particles;
  const double* X = &p.position.data()->x;
  const double* V = &p.velocity.data()->x;
  const double* W = &p.angular_velocity.data()->x;
  double* H = &s.tangential_history.data()->x;
  double* F = &p.force.data()->x;
  double* T = &p.torque.data()->x;
  const std::uint32_t* counts = s.neighbours.counts().data();
  const std::uint32_t* nbr = s.neighbours.indices().data();
  const std::size_t stride = s.neighbours.stride();
  const std::uint32_t slots = static_cast<std::uint32_t>(s.neighbours.slots());
  const ImageLengths image = image_lengths(s.box);
  const double lx = image.lx, ilx = image.ilx, ly = image.ly, ily = image.ily, lz = image.lz, ilz = image.ilz;
  const std::uint32_t* block_start = s.cache.block_start.data();
  const std::uint32_t* groups = s.cache.layer_block_groups.data();
  const std::size_t work = s.cache.layer_block_groups.size() - 1;  // groups of whole layer blocks
  double* block_values = Sampling ? sample->block_values.data() : nullptr;
  const bool uniform = s.neighbours.uniform_radius();
  const unsigned periodic = image.periodic;

#pragma omp parallel for schedule(static) if (work > 1 && p.size() > 1024)
  for (std::size_t g = 0; g < work; ++g) {
    const std::uint32_t a0 = block_start[groups[g]];
    const std::uint32_t m = block_start[groups[g + 1]] - a0;
    alignas(64) double st[Sampling ? 9 : 1][Sampling ? kMaxBlock : 1];
    alignas(64) double el[Sampling ? kMaxBlock : 1], zc[Sampling ? kMaxBlock : 1];
    double* stress[9];
    for (int c = 0; c < 9; ++c) stress[c] = Sampling ? st[c] : nullptr;
    const MindlinBlock in{X,     V,           W,
                          p.radius.data(), nbr + a0, H + 3 * std::size_t{a0},
                          stride, slots, counts + a0,
                          m,     a0,          p.size(),
                          (4.0 / 3.0) * normal.modulus, 8.0 * tangential.shear_modulus, tangential.friction,
                          dt,    lx,          ilx,
                          ly,    ily,         lz,
                          ilz,   F,           T,
                          stress,      Sampling ? el : nullptr,
                          Sampling ? zc : nullptr,
                          a0 % 8 == 0 ? s.neighbours.consecutive_slots().data() + a0 / 8 : nullptr,
                          s.neighbours.image_axes().data() + a0, periodic};
    if (uniform) mindlin_slots<Sampling, true>(in);
    else mindlin_slots<Sampling, false>(in);
    if constexpr (Sampling) {
      // per layer block: the stress of its mobile particles of recorded layers, and the
      // elastic energy of its pairs, particle by particle
      for (std::uint32_t lb = groups[g]; lb < groups[g + 1]; ++lb) {
        double* out = block_values + kBlockValues * lb;
        double elastic = 0.0;
        for (std::uint32_t a = block_start[lb]; a < block_start[lb + 1]; ++a) {
          tally_stress(p, a, sample->geometry, st, a - a0, zc[a - a0], out);
          elastic += el[a - a0];
        }
        out[kTallyElastic] = elastic;
      }
    }
  }
}

template void hertz_mindlin_pass<false>(System&, const HertzSpring&, const MindlinTangential&, double, ForceSample*);
template void hertz_mindlin_pass<true>(System&, const HertzSpring&, const MindlinTangential&, double, ForceSample*);

#endif

}  // namespace granwave::force_detail
