#pragma once
// Eight particles' x y z between the interleaved arrays (Particles::position, velocity: x0 y0 z0
// x1 ...) and three AVX-512 vectors, one coordinate each: three loads (stores) and six
// two-source permutations. For the vector force pass (force_pass.cpp); count < 8 touches only
// the first 3 count doubles (the end of a block or of the arrays).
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

}  // namespace granwave
#endif
