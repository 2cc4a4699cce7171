#include "pair_rows_vector.hpp"

#if GRANULAR_AVX512_KERNELS

#include <immintrin.h>

#include "pair_row_stages.hpp"
#include "simd_lanes.hpp"

#include <algorithm>
#include <cmath>

namespace granular::md {
namespace {

using row_stages::ShellPairs;

// GCC 12's own intrinsic headers trip -Wmaybe-uninitialized on masked loads and gathers (GCC PR
// 105593, fixed in GCC 13); the warning is about the header's dummy operands.
#pragma GCC diagnostic push
#pragma GCC diagnostic ignored "-Wmaybe-uninitialized"

// The first vector stage: entries [k0, k1) eight at a time; the pairs inside the shell are
// compressed into `out` with their separations. Returns whether a pair was inside the core.
inline bool select_shell_pairs(const PairArrays& a, std::size_t n, const std::int32_t* entries,
                               const std::int32_t* rows, std::uint32_t k0, std::uint32_t k1,
                               const Box& box, const ShellPotential& shell, ShellPairs& out) {
  const __m512d L = _mm512_set1_pd(box.L), inv_L = _mm512_set1_pd(box.inv_L);
  const __m512d R1sq = _mm512_set1_pd(shell.R1 * shell.R1);
  const __m512d R2sq = _mm512_set1_pd(shell.R2 * shell.R2);
  const __m512d zero = _mm512_setzero_pd();
  __mmask8 core = 0;
  std::uint32_t m = 0;
  for (std::uint32_t k = k0; k < k1; k += 8) {
    const std::uint32_t left = k1 - k;
    const __mmask8 valid = left >= 8 ? 0xff : static_cast<__mmask8>((1u << left) - 1);
    const __m256i j = _mm256_maskz_loadu_epi32(valid, entries + k);
    const __m256i i = _mm256_maskz_loadu_epi32(valid, rows + (k - k0));
    auto gather = [&](const double* base, __m256i index) {
      return _mm512_mask_i32gather_pd(zero, valid, index, base, 8);
    };
    // The lanes' own rows are few and consecutive (ascending labels): their coordinates come
    // from two plain loads and a permute where they span fewer than 16 rows, which is nearly
    // always (a gather costs several times as much); the last rows of the arrays are gathered.
    __m512d xi, yi, zi;
    const std::int32_t low = rows[k - k0], high = rows[k - k0 + (left >= 8 ? 7 : left - 1)];
    if (high - low < 16 && static_cast<std::size_t>(low) + 16 <= n) {
      const __m512i index = _mm512_cvtepi32_epi64(_mm256_sub_epi32(i, _mm256_set1_epi32(low)));
      auto window = [&](const double* base) {
        return _mm512_permutex2var_pd(_mm512_loadu_pd(base + low), index,
                                      _mm512_loadu_pd(base + low + 8));
      };
      xi = window(a.x), yi = window(a.y), zi = window(a.z);
    } else {
      xi = gather(a.x, i), yi = gather(a.y, i), zi = gather(a.z, i);
    }
    const __m512d dx = minimum_image_lanes(_mm512_sub_pd(xi, gather(a.x, j)), L, inv_L);
    const __m512d dy = minimum_image_lanes(_mm512_sub_pd(yi, gather(a.y, j)), L, inv_L);
    const __m512d dz = minimum_image_lanes(_mm512_sub_pd(zi, gather(a.z, j)), L, inv_L);
    // dy^2 first, then dx^2 and dz^2 fused in: the order GCC gives the scalar loop's
    // dx * dx + dy * dy + dz * dz, so that both paths give the same bits.
    const __m512d r2 = _mm512_fmadd_pd(dz, dz, _mm512_fmadd_pd(dx, dx, _mm512_mul_pd(dy, dy)));
    const __mmask8 inside = _mm512_mask_cmp_pd_mask(valid, r2, R2sq, _CMP_LT_OQ);
    const __mmask8 hit_core = _mm512_mask_cmp_pd_mask(inside, r2, R1sq, _CMP_LE_OQ);
    core |= hit_core;
    const __mmask8 shell_lanes = inside & static_cast<__mmask8>(~hit_core);
    auto keep = [&](double* to, __m512d v) {
      _mm512_storeu_pd(to + m, _mm512_maskz_compress_pd(shell_lanes, v));
    };
    auto keep_index = [&](std::int32_t* to, __m256i v) {
      _mm256_storeu_si256(reinterpret_cast<__m256i*>(to + m),
                          _mm256_maskz_compress_epi32(shell_lanes, v));
    };
    keep_index(out.i, i);
    keep_index(out.j, j);
    keep(out.dx, dx);
    keep(out.dy, dy);
    keep(out.dz, dz);
    keep(out.r2, r2);
    m += static_cast<std::uint32_t>(__builtin_popcount(shell_lanes));
  }
  out.count = m;
  return core != 0;
}

// The evaluate stage's operations on eight lanes; the velocities by masked gathers.
struct EightLanes {
  using V = __m512d;
  static constexpr std::uint32_t kWidth = 8;
  static __mmask8 first(std::uint32_t count) {
    return count >= 8 ? 0xff : static_cast<__mmask8>((1u << count) - 1);
  }
  static V set1(double v) { return _mm512_set1_pd(v); }
  static V load(const double* p) { return _mm512_loadu_pd(p); }
  static V load_first(const double* p, std::uint32_t count) {
    return _mm512_maskz_loadu_pd(first(count), p);
  }
  static void store(double* p, V v) { _mm512_storeu_pd(p, v); }
  static V sqrt(V v) { return _mm512_sqrt_pd(v); }
  static V max(V a, V b) { return _mm512_max_pd(a, b); }
  static V fmadd(V a, V b, V c) { return _mm512_fmadd_pd(a, b, c); }
  static V relative(const double* v, const std::int32_t* i, const std::int32_t* j,
                    std::uint32_t count) {
    auto gather = [&](const std::int32_t* index) {
      return _mm512_mask_i32gather_pd(_mm512_setzero_pd(), first(count),
                                      _mm256_loadu_si256(reinterpret_cast<const __m256i*>(index)),
                                      v, 8);
    };
    return _mm512_sub_pd(gather(i), gather(j));
  }
};

#pragma GCC diagnostic pop

}  // namespace

template <class Law>
bool pair_rows_avx512(const PairArrays& a, const NeighborList& list, const Box& box,
                      const ShellPotential& shell, const Law& law, std::size_t begin,
                      std::size_t end) {
  return row_stages::run_in_stages<Law, EightLanes, select_shell_pairs>(a, list, box, shell, law,
                                                                        begin, end);
}

template bool pair_rows_avx512(const PairArrays&, const NeighborList&, const Box&,
                               const ShellPotential&, const Frictionless&, std::size_t,
                               std::size_t);
template bool pair_rows_avx512(const PairArrays&, const NeighborList&, const Box&,
                               const ShellPotential&, const SolidFriction&, std::size_t,
                               std::size_t);
template bool pair_rows_avx512(const PairArrays&, const NeighborList&, const Box&,
                               const ShellPotential&, const UnbookedSolidFriction&, std::size_t,
                               std::size_t);

}  // namespace granular::md

#endif
