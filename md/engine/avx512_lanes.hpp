// What the AVX-512 kernels (the list build's scan, the pair rows) share: the geometry on eight
// double lanes, with the scalar forms' operations so that both give the same bits.
#pragma once

#if defined(__AVX512F__)
#include <immintrin.h>

namespace granular::md {

// GCC 12's own intrinsic headers trip -Wmaybe-uninitialized on _mm512_roundscale_pd (GCC PR
// 105593, fixed in GCC 13); the warning is about the header's dummy operands.
#pragma GCC diagnostic push
#pragma GCC diagnostic ignored "-Wmaybe-uninitialized"
// Box::minimum_image on eight lanes: d - L nearbyint(d / L).
inline __m512d minimum_image_lanes(__m512d d, __m512d L, __m512d inv_L) {
  const __m512d images =
      _mm512_roundscale_pd(_mm512_mul_pd(d, inv_L), _MM_FROUND_CUR_DIRECTION | _MM_FROUND_NO_EXC);
  return _mm512_fnmadd_pd(images, L, d);
}
#pragma GCC diagnostic pop

}  // namespace granular::md
#endif
