#pragma once
// The AVX-512 lane helpers of the vector force kernels (kernel_linear_spring.cpp,
// kernel_hertz_mindlin.cpp): eight particles' x y z between the interleaved arrays
// (Particles::position, velocity: x0 y0 z0 x1 ...) and three AVX-512 vectors, one coordinate
// each (load_xyz, store_xyz: three loads (stores) and six two-source permutations; count < 8
// touches only the first 3 count doubles, the end of a block or of the arrays); the same for
// eight particles by index (gather_xyz); and 1/sqrt.
#if defined(__AVX512F__) && defined(__AVX512VL__)
#include <cstdint>
#include <immintrin.h>

namespace granwave {

// Eight particles' x y z, 24 interleaved doubles from p (3 count of them if count < 8: the
// rest read as zero), as three vectors of eight: three loads and six permutations.
[[gnu::always_inline]] inline void load_xyz(const double* p, std::uint32_t count, __m512d& x, __m512d& y, __m512d& z) {
  __m512d a, b, c;
  if (count >= 8) [[likely]] {
    a = _mm512_loadu_pd(p), b = _mm512_loadu_pd(p + 8), c = _mm512_loadu_pd(p + 16);
  } else {
    const unsigned n = 3 * count;  // < 24
    a = _mm512_maskz_loadu_pd(static_cast<__mmask8>(n >= 8 ? 0xFFu : (1u << n) - 1u), p);
    b = _mm512_maskz_loadu_pd(static_cast<__mmask8>(n >= 16 ? 0xFFu : n > 8 ? (1u << (n - 8)) - 1u : 0u), p + 8);
    c = _mm512_maskz_loadu_pd(static_cast<__mmask8>(n > 16 ? (1u << (n - 16)) - 1u : 0u), p + 16);
  }
  // a = x0 y0 z0 x1 y1 z1 x2 y2, b = z2 x3 y3 z3 x4 y4 z4 x5, c = y5 z5 x6 y6 z6 x7 y7 z7
  x = _mm512_permutex2var_pd(_mm512_permutex2var_pd(a, _mm512_setr_epi64(0, 3, 6, 9, 12, 15, 0, 0), b),
                             _mm512_setr_epi64(0, 1, 2, 3, 4, 5, 10, 13), c);
  y = _mm512_permutex2var_pd(_mm512_permutex2var_pd(a, _mm512_setr_epi64(1, 4, 7, 10, 13, 0, 0, 0), b),
                             _mm512_setr_epi64(0, 1, 2, 3, 4, 8, 11, 14), c);
  z = _mm512_permutex2var_pd(_mm512_permutex2var_pd(a, _mm512_setr_epi64(2, 5, 8, 11, 14, 0, 0, 0), b),
                             _mm512_setr_epi64(0, 1, 2, 3, 4, 9, 12, 15), c);
}

// The inverse of load_xyz: x y z of eight particles (count of them) stored interleaved at p.
[[gnu::always_inline]] inline void store_xyz(double* p, std::uint32_t count, __m512d x, __m512d y, __m512d z) {
  const __m512d a = _mm512_permutex2var_pd(_mm512_permutex2var_pd(x, _mm512_setr_epi64(0, 8, 0, 1, 9, 0, 2, 10), y),
                                           _mm512_setr_epi64(0, 1, 8, 3, 4, 9, 6, 7), z);
  const __m512d b = _mm512_permutex2var_pd(_mm512_permutex2var_pd(x, _mm512_setr_epi64(0, 3, 11, 0, 4, 12, 0, 5), y),
                                           _mm512_setr_epi64(10, 1, 2, 11, 4, 5, 12, 7), z);
  const __m512d c = _mm512_permutex2var_pd(_mm512_permutex2var_pd(x, _mm512_setr_epi64(13, 0, 6, 14, 0, 7, 15, 0), y),
                                           _mm512_setr_epi64(0, 13, 2, 3, 14, 5, 6, 15), z);
  if (count >= 8) [[likely]] {
    _mm512_storeu_pd(p, a), _mm512_storeu_pd(p + 8, b), _mm512_storeu_pd(p + 16, c);
    return;
  }
  const unsigned n = 3 * count;
  _mm512_mask_storeu_pd(p, static_cast<__mmask8>(n >= 8 ? 0xFFu : (1u << n) - 1u), a);
  _mm512_mask_storeu_pd(p + 8, static_cast<__mmask8>(n >= 16 ? 0xFFu : n > 8 ? (1u << (n - 8)) - 1u : 0u), b);
  _mm512_mask_storeu_pd(p + 16, static_cast<__mmask8>(n > 16 ? (1u << (n - 16)) - 1u : 0u), c);
}


// [lo, hi]
[[gnu::always_inline]] inline __m512d halves(__m256d lo, __m256d hi) {
  return _mm512_insertf64x4(_mm512_castpd256_pd512(lo), hi, 1);
}

// x y z of the eight particles jj[0..7] (gathered from the interleaved array p) as three
// vectors: eight 3-double loads and a transpose, cheaper than three gathers. `whole`: every
// particle has a next one (4-double loads, the fourth double unused); else 3-double masked loads
// (the last particle of the array has no next one).
[[gnu::always_inline]] inline void gather_xyz(const double* p, const std::uint32_t* jj, bool whole, __m512d& x,
                                              __m512d& y, __m512d& z) {
  __m512d a01, a23, a45, a67;
  if (whole) [[likely]] {
    a01 = halves(_mm256_loadu_pd(p + 3 * jj[0]), _mm256_loadu_pd(p + 3 * jj[1]));
    a23 = halves(_mm256_loadu_pd(p + 3 * jj[2]), _mm256_loadu_pd(p + 3 * jj[3]));
    a45 = halves(_mm256_loadu_pd(p + 3 * jj[4]), _mm256_loadu_pd(p + 3 * jj[5]));
    a67 = halves(_mm256_loadu_pd(p + 3 * jj[6]), _mm256_loadu_pd(p + 3 * jj[7]));
  } else {
    a01 = halves(_mm256_maskz_loadu_pd(7, p + 3 * jj[0]), _mm256_maskz_loadu_pd(7, p + 3 * jj[1]));
    a23 = halves(_mm256_maskz_loadu_pd(7, p + 3 * jj[2]), _mm256_maskz_loadu_pd(7, p + 3 * jj[3]));
    a45 = halves(_mm256_maskz_loadu_pd(7, p + 3 * jj[4]), _mm256_maskz_loadu_pd(7, p + 3 * jj[5]));
    a67 = halves(_mm256_maskz_loadu_pd(7, p + 3 * jj[6]), _mm256_maskz_loadu_pd(7, p + 3 * jj[7]));
  }
  const __m512i pick_xy = _mm512_setr_epi64(0, 4, 8, 12, 1, 5, 9, 13);
  const __m512i pick_z = _mm512_setr_epi64(2, 6, 10, 14, 3, 7, 11, 15);
  const __m512i low = _mm512_setr_epi64(0, 1, 2, 3, 8, 9, 10, 11);
  const __m512i high = _mm512_setr_epi64(4, 5, 6, 7, 12, 13, 14, 15);
  const __m512d xy03 = _mm512_permutex2var_pd(a01, pick_xy, a23), xy47 = _mm512_permutex2var_pd(a45, pick_xy, a67);
  const __m512d z03 = _mm512_permutex2var_pd(a01, pick_z, a23), z47 = _mm512_permutex2var_pd(a45, pick_z, a67);
  x = _mm512_permutex2var_pd(xy03, low, xy47);
  y = _mm512_permutex2var_pd(xy03, high, xy47);
  z = _mm512_permutex2var_pd(z03, low, z47);
}

// 1 / sqrt(r2) from rsqrt14 and one fourth-order correction step, y (1 + e/2 + 3e^2/8 +
// 5e^3/16) with e = 1 - r2 y^2 (|e| < 2^-13): at most 1.5 ulp off (measured over 16 million
// r2), cheaper than a square root and a division. Deterministic on a given CPU.
[[gnu::always_inline]] inline __m512d inverse_sqrt(__m512d r2) {
  const __m512d y = _mm512_rsqrt14_pd(r2);
  const __m512d e = _mm512_fnmadd_pd(_mm512_mul_pd(r2, y), y, _mm512_set1_pd(1.0));
  const __m512d poly = _mm512_fmadd_pd(_mm512_fmadd_pd(_mm512_set1_pd(5.0 / 16.0), e, _mm512_set1_pd(3.0 / 8.0)), e,
                                       _mm512_set1_pd(0.5));
  return _mm512_fmadd_pd(_mm512_mul_pd(y, e), poly, y);
}

}  // namespace granwave
#endif
