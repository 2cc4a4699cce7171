#include "range_scan.hpp"

#include <algorithm>

#include "simd_lanes.hpp"  // GRANULAR_*_KERNELS: the same choice as the pair rows

namespace granular::md {
namespace {

// In cell order the candidates at positions up to i are particles up to i: none is kept, so
// they are not scanned (this halves the scan).
std::uint32_t first_scanned(const RangeScanInputs& in, std::size_t i, std::uint32_t begin) {
  return in.order_is_identity ? std::max(begin, static_cast<std::uint32_t>(i + 1)) : begin;
}

[[maybe_unused]] std::uint32_t scan_portable(const RangeScanInputs& in, std::size_t i,
                                             std::uint32_t begin, std::uint32_t end,
                                             std::int32_t* out) {
  std::uint32_t m = 0;
  for (std::uint32_t k = begin; k < end; ++k) {
    const std::uint32_t j = in.order_is_identity ? k : in.order[k];
    const double dx = in.box.minimum_image(in.x[i] - in.x[j]);
    const double dy = in.box.minimum_image(in.y[i] - in.y[j]);
    const double dz = in.box.minimum_image(in.z[i] - in.z[j]);
    out[m] = static_cast<std::int32_t>(j);  // kept if in range and j > i (each pair once)
    m += static_cast<std::uint32_t>(dx * dx + dy * dy + dz * dz < in.range2) &
         static_cast<std::uint32_t>(j > i);
  }
  return m;
}

#if GRANULAR_AVX512_KERNELS
// GCC 12's own intrinsic headers trip -Wmaybe-uninitialized on masked loads and gathers (GCC PR
// 105593, fixed in GCC 13); the warning is about the header's dummy operands.
#pragma GCC diagnostic push
#pragma GCC diagnostic ignored "-Wmaybe-uninitialized"
std::uint32_t scan_avx512(const RangeScanInputs& in, std::size_t i, const CandidateRuns& runs,
                          std::int32_t* out) {
  const __m512d L = _mm512_set1_pd(in.box.L), inv_L = _mm512_set1_pd(in.box.inv_L);
  const __m512d range2 = _mm512_set1_pd(in.range2);
  const __m512d xi = _mm512_set1_pd(in.x[i]), yi = _mm512_set1_pd(in.y[i]),
                zi = _mm512_set1_pd(in.z[i]);
  const __m256i self = _mm256_set1_epi32(static_cast<std::int32_t>(i));
  const __m256i lane = _mm256_setr_epi32(0, 1, 2, 3, 4, 5, 6, 7);
  std::uint32_t m = 0;
  for (int r = 0; r < runs.count; ++r) {
    const std::uint32_t begin = first_scanned(in, i, runs.begin[r]), end = runs.end[r];
    for (std::uint32_t k = begin; k < end; k += 8) {
      const std::uint32_t left = end - k;
      const __mmask8 valid = left >= 8 ? 0xff : static_cast<__mmask8>((1u << left) - 1);
      __m256i j;
      __m512d xj, yj, zj;
      if (in.order_is_identity) {
        j = _mm256_add_epi32(_mm256_set1_epi32(static_cast<std::int32_t>(k)), lane);
        xj = _mm512_maskz_loadu_pd(valid, in.x + k);
        yj = _mm512_maskz_loadu_pd(valid, in.y + k);
        zj = _mm512_maskz_loadu_pd(valid, in.z + k);
      } else {
        j = _mm256_maskz_loadu_epi32(valid, in.order + k);
        xj = _mm512_mask_i32gather_pd(_mm512_setzero_pd(), valid, j, in.x, 8);
        yj = _mm512_mask_i32gather_pd(_mm512_setzero_pd(), valid, j, in.y, 8);
        zj = _mm512_mask_i32gather_pd(_mm512_setzero_pd(), valid, j, in.z, 8);
      }
      const __m512d dx = minimum_image_lanes(_mm512_sub_pd(xi, xj), L, inv_L);
      const __m512d dy = minimum_image_lanes(_mm512_sub_pd(yi, yj), L, inv_L);
      const __m512d dz = minimum_image_lanes(_mm512_sub_pd(zi, zj), L, inv_L);
      const __m512d r2 = _mm512_fmadd_pd(dz, dz, _mm512_fmadd_pd(dx, dx, _mm512_mul_pd(dy, dy)));
      // Each pair once, in the row of its lower index.
      const __mmask8 near =
          _mm512_mask_cmp_pd_mask(valid, r2, range2, _CMP_LT_OQ) & _mm256_cmpgt_epu32_mask(j, self);
      // Packed in the register, then stored whole (out has room for 8 beyond the candidates): a
      // compress straight to memory is microcoded on AMD's Zen 4 and several times slower.
      _mm256_storeu_si256(reinterpret_cast<__m256i*>(out + m),
                          _mm256_maskz_compress_epi32(near, j));
      m += static_cast<std::uint32_t>(__builtin_popcount(near));
    }
  }
  return m;
}
#pragma GCC diagnostic pop
#endif

#if GRANULAR_AVX2_KERNELS && !GRANULAR_AVX512_KERNELS
// scan_avx512 on four lanes, with the compress from a permutation table (simd_lanes.hpp).
std::uint32_t scan_avx2(const RangeScanInputs& in, std::size_t i, const CandidateRuns& runs,
                        std::int32_t* out) {
  const __m256d L = _mm256_set1_pd(in.box.L), inv_L = _mm256_set1_pd(in.box.inv_L);
  const __m256d range2 = _mm256_set1_pd(in.range2);
  const __m256d xi = _mm256_set1_pd(in.x[i]), yi = _mm256_set1_pd(in.y[i]),
                zi = _mm256_set1_pd(in.z[i]);
  // Particle indices are below 2^31, so the signed comparison orders them as unsigned.
  const __m128i self = _mm_set1_epi32(static_cast<std::int32_t>(i));
  const __m128i lane = _mm_setr_epi32(0, 1, 2, 3);
  std::uint32_t m = 0;
  for (int r = 0; r < runs.count; ++r) {
    const std::uint32_t begin = first_scanned(in, i, runs.begin[r]), end = runs.end[r];
    for (std::uint32_t k = begin; k < end; k += 4) {
      const __m128i valid_words = first_lanes_words(end - k);
      const __m256d valid = first_lanes_doubles(valid_words);
      __m128i j;
      __m256d xj, yj, zj;
      if (in.order_is_identity) {
        j = _mm_add_epi32(_mm_set1_epi32(static_cast<std::int32_t>(k)), lane);
        // Plain loads where four stay inside the arrays: Zen 3's masked loads cost more (a
        // build in 0.94x to 0.95x the time at phi = 0.10, 0.91x to 0.94x at 0.40, N = 32000,
        // medians of seven to nine process pairs). The lanes past the run hold other
        // particles' coordinates, which `valid` masks off.
        if (k + 4 <= in.count) {
          xj = _mm256_loadu_pd(in.x + k);
          yj = _mm256_loadu_pd(in.y + k);
          zj = _mm256_loadu_pd(in.z + k);
        } else {
          const __m256i valid_mask = _mm256_castpd_si256(valid);
          xj = _mm256_maskload_pd(in.x + k, valid_mask);
          yj = _mm256_maskload_pd(in.y + k, valid_mask);
          zj = _mm256_maskload_pd(in.z + k, valid_mask);
        }
      } else {
        j = _mm_maskload_epi32(reinterpret_cast<const int*>(in.order + k), valid_words);
        xj = _mm256_mask_i32gather_pd(_mm256_setzero_pd(), in.x, j, valid, 8);
        yj = _mm256_mask_i32gather_pd(_mm256_setzero_pd(), in.y, j, valid, 8);
        zj = _mm256_mask_i32gather_pd(_mm256_setzero_pd(), in.z, j, valid, 8);
      }
      const __m256d dx = minimum_image_lanes(_mm256_sub_pd(xi, xj), L, inv_L);
      const __m256d dy = minimum_image_lanes(_mm256_sub_pd(yi, yj), L, inv_L);
      const __m256d dz = minimum_image_lanes(_mm256_sub_pd(zi, zj), L, inv_L);
      const __m256d r2 = _mm256_fmadd_pd(dz, dz, _mm256_fmadd_pd(dx, dx, _mm256_mul_pd(dy, dy)));
      // Each pair once, in the row of its lower index.
      const int near =
          _mm256_movemask_pd(_mm256_and_pd(valid, _mm256_cmp_pd(r2, range2, _CMP_LT_OQ))) &
          _mm_movemask_ps(_mm_castsi128_ps(_mm_cmpgt_epi32(j, self)));
      _mm_storeu_si128(reinterpret_cast<__m128i*>(out + m), compress_lanes(near, j));
      m += static_cast<std::uint32_t>(__builtin_popcount(near));
    }
  }
  return m;
}
#endif

}  // namespace

std::uint32_t scan_runs(const RangeScanInputs& in, std::size_t i, const CandidateRuns& runs,
                        std::int32_t* out) {
#if GRANULAR_AVX512_KERNELS
  return scan_avx512(in, i, runs, out);
#elif GRANULAR_AVX2_KERNELS
  return scan_avx2(in, i, runs, out);
#else
  std::uint32_t m = 0;
  for (int r = 0; r < runs.count; ++r)
    m += scan_portable(in, i, first_scanned(in, i, runs.begin[r]), runs.end[r], out + m);
  return m;
#endif
}

}  // namespace granular::md
