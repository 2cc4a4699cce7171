// Periodic geometry on AVX-512 lanes, shared by the list build and the pair loop. Each function
// is the lane-wise twin of a scalar one in pair_forces.hpp, with the same fused operations, so
// the pair loop's lanes match the scalar loop bit for bit.
#pragma once

#if defined(__AVX512F__) && defined(__AVX512VL__)
#include <immintrin.h>
#define GRANULAR_AVX512_GEOMETRY 1

namespace granular::md::avx512 {

// fused_minimum_image: fma(-L, nearbyint(d / L), d).
inline __m512d minimum_image(__m512d d, __m512d L, __m512d inv_L) {
  const __m512d images =
      _mm512_roundscale_pd(_mm512_mul_pd(d, inv_L), _MM_FROUND_CUR_DIRECTION | _MM_FROUND_NO_EXC);
  return _mm512_fnmadd_pd(images, L, d);
}

// fused_norm2: fma(c, c, fma(a, a, b * b)).
inline __m512d norm2(__m512d a, __m512d b, __m512d c) {
  return _mm512_fmadd_pd(c, c, _mm512_fmadd_pd(a, a, _mm512_mul_pd(b, b)));
}

}  // namespace granular::md::avx512
#else
#define GRANULAR_AVX512_GEOMETRY 0
#endif
