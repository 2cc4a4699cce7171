// What the vector kernels (the list build's scan, the pair rows) share: the geometry on eight
// double lanes (AVX-512) or four (AVX2), with the scalar forms' operations so that every form
// gives the same bits, and AVX2's stand-in for AVX-512's compress.
#pragma once

#include <cstdint>

#if defined(__AVX2__) || defined(__AVX512F__)
#include <immintrin.h>
#endif

// Which vector forms of the engine's kernels (the pair rows, the list scan) this build
// compiles, from the compiler's target (-march=native); each kernel runs the widest. An AVX-512
// build has both, so that its tests hold the AVX2 forms to the scalar bits too.
#if defined(__AVX512F__) && defined(__AVX512VL__)
#define GRANULAR_AVX512_KERNELS 1
#else
#define GRANULAR_AVX512_KERNELS 0
#endif
#if defined(__AVX2__) && defined(__FMA__)
#define GRANULAR_AVX2_KERNELS 1
#else
#define GRANULAR_AVX2_KERNELS 0
#endif

namespace granular::md {

// The form those kernels run in, for a run's summary and `bench md`: throughput depends on it.
inline const char* vector_kernels_form() {
#if GRANULAR_AVX512_KERNELS
  return "AVX-512, 8 lanes";
#elif GRANULAR_AVX2_KERNELS
  return "AVX2, 4 lanes";
#else
  return "portable";
#endif
}

#if defined(__AVX512F__)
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
#endif

#if GRANULAR_AVX2_KERNELS
// Box::minimum_image on four lanes.
inline __m256d minimum_image_lanes(__m256d d, __m256d L, __m256d inv_L) {
  const __m256d images =
      _mm256_round_pd(_mm256_mul_pd(d, inv_L), _MM_FROUND_CUR_DIRECTION | _MM_FROUND_NO_EXC);
  return _mm256_fnmadd_pd(images, L, d);
}

// AVX2 has no compress: for each 4-bit mask of lanes to keep, the permutations that move those
// lanes to the front in order, for four doubles (as pairs of 32-bit words, for vpermps) and
// for four 32-bit integers (vpermilps). The lanes past the kept ones are don't-cares.
struct CompressTables {
  alignas(32) std::int32_t doubles[16][8];
  alignas(16) std::int32_t words[16][4];
};

constexpr CompressTables make_compress_tables() {
  CompressTables t{};
  for (int mask = 0; mask < 16; ++mask) {
    int kept = 0;
    for (int lane = 0; lane < 4; ++lane)
      if (mask & (1 << lane)) {
        t.doubles[mask][2 * kept] = 2 * lane;
        t.doubles[mask][2 * kept + 1] = 2 * lane + 1;
        t.words[mask][kept] = lane;
        ++kept;
      }
  }
  return t;
}
inline constexpr CompressTables kCompressTables = make_compress_tables();

// The lanes of v named by `mask`, moved to the front in order.
inline __m256d compress_lanes(int mask, __m256d v) {
  const __m256i permutation =
      _mm256_load_si256(reinterpret_cast<const __m256i*>(kCompressTables.doubles[mask]));
  return _mm256_castps_pd(_mm256_permutevar8x32_ps(_mm256_castpd_ps(v), permutation));
}
inline __m128i compress_lanes(int mask, __m128i v) {
  const __m128i permutation =
      _mm_load_si128(reinterpret_cast<const __m128i*>(kCompressTables.words[mask]));
  return _mm_castps_si128(_mm_permutevar_ps(_mm_castsi128_ps(v), permutation));
}

// The first `count` of four lanes set (count may exceed 4), as 32-bit and as 64-bit masks.
inline __m128i first_lanes_words(std::uint32_t count) {
  const int n = count >= 4 ? 4 : static_cast<int>(count);
  return _mm_cmpgt_epi32(_mm_set1_epi32(n), _mm_setr_epi32(0, 1, 2, 3));
}
inline __m256d first_lanes_doubles(__m128i words) {
  return _mm256_castsi256_pd(_mm256_cvtepi32_epi64(words));
}
#endif

}  // namespace granular::md
