// The vector pair rows on four lanes (AVX2 with FMA): the AVX-512 form's stages
// (pair_rows_avx512.cpp) with a permutation table for its compress and mask registers held as
// 4-bit integers. Same operations in the same order as pair_rows, hence the same bits.
#include "pair_rows_vector.hpp"

#if GRANULAR_AVX2_KERNELS

#include <immintrin.h>

#include "pair_row_stages.hpp"
#include "simd_lanes.hpp"

namespace granular::md {
namespace {

using row_stages::ShellPairs;

// The first vector stage: entries [k0, k1) four at a time; the pairs inside the shell are
// compressed into `out` with their separations. Returns whether a pair was inside the core.
inline bool select_shell_pairs(const PairArrays& a, std::size_t, const std::int32_t* entries,
                               const std::int32_t* rows, std::uint32_t k0, std::uint32_t k1,
                               const Box& box, const ShellPotential& shell, ShellPairs& out) {
  const __m256d L = _mm256_set1_pd(box.L), inv_L = _mm256_set1_pd(box.inv_L);
  const __m256d R1sq = _mm256_set1_pd(shell.R1 * shell.R1);
  const __m256d R2sq = _mm256_set1_pd(shell.R2 * shell.R2);
  __m256d core = _mm256_setzero_pd();
  std::uint32_t m = 0;
  for (std::uint32_t k = k0; k < k1; k += 4) {
    const std::uint32_t left = k1 - k;
    const __m128i valid_words = first_lanes_words(left);
    const __m256d valid = first_lanes_doubles(valid_words);
    const __m128i j = _mm_maskload_epi32(entries + k, valid_words);
    const std::int32_t* row = rows + (k - k0);
    const __m128i i = _mm_loadu_si128(reinterpret_cast<const __m128i*>(row));
    // Both particles' coordinates by scalar loads, which on AMD's Zen 3 cost less than its
    // gathers (the rows 1.34x faster at phi = 0.40, N = 32000). Lanes past `left` repeat the
    // first entry (the labels there may be stale), and are masked off below.
    const std::uint32_t l1 = left > 1 ? 1 : 0, l2 = left > 2 ? 2 : 0, l3 = left > 3 ? 3 : 0;
    const std::int32_t j0 = entries[k], j1 = entries[k + l1], j2 = entries[k + l2],
                       j3 = entries[k + l3];
    const std::int32_t i0 = row[0], i1 = row[l1], i2 = row[l2], i3 = row[l3];
    auto partners = [&](const double* base) {
      return _mm256_setr_pd(base[j0], base[j1], base[j2], base[j3]);
    };
    auto own = [&](const double* base) {
      return _mm256_setr_pd(base[i0], base[i1], base[i2], base[i3]);
    };
    const __m256d xi = own(a.x), yi = own(a.y), zi = own(a.z);
    const __m256d dx = minimum_image_lanes(_mm256_sub_pd(xi, partners(a.x)), L, inv_L);
    const __m256d dy = minimum_image_lanes(_mm256_sub_pd(yi, partners(a.y)), L, inv_L);
    const __m256d dz = minimum_image_lanes(_mm256_sub_pd(zi, partners(a.z)), L, inv_L);
    // The scalar loop's order of operations, as in the AVX-512 form.
    const __m256d r2 = _mm256_fmadd_pd(dz, dz, _mm256_fmadd_pd(dx, dx, _mm256_mul_pd(dy, dy)));
    const __m256d inside = _mm256_and_pd(valid, _mm256_cmp_pd(r2, R2sq, _CMP_LT_OQ));
    const __m256d in_core = _mm256_cmp_pd(r2, R1sq, _CMP_LE_OQ);
    // In a register: as an integer it was spilled and or-ed into memory at every step, a chain
    // through the stack.
    core = _mm256_or_pd(core, _mm256_and_pd(inside, in_core));
    const int shell_lanes = _mm256_movemask_pd(_mm256_andnot_pd(in_core, inside));
    // Whole vectors stored at m (the buffers have room past kChunk); the next store, or the
    // count, covers the lanes past the kept ones.
    _mm_storeu_si128(reinterpret_cast<__m128i*>(out.i + m), compress_lanes(shell_lanes, i));
    _mm_storeu_si128(reinterpret_cast<__m128i*>(out.j + m), compress_lanes(shell_lanes, j));
    _mm256_storeu_pd(out.dx + m, compress_lanes(shell_lanes, dx));
    _mm256_storeu_pd(out.dy + m, compress_lanes(shell_lanes, dy));
    _mm256_storeu_pd(out.dz + m, compress_lanes(shell_lanes, dz));
    _mm256_storeu_pd(out.r2 + m, compress_lanes(shell_lanes, r2));
    m += static_cast<std::uint32_t>(__builtin_popcount(shell_lanes));
  }
  out.count = m;
  return _mm256_movemask_pd(core) != 0;
}

// The evaluate stage's operations on four lanes; the velocities by scalar loads, as in the
// first stage (lanes past the count repeat the first pair).
struct FourLanes {
  using V = __m256d;
  static constexpr std::uint32_t kWidth = 4;
  static V set1(double v) { return _mm256_set1_pd(v); }
  static V load(const double* p) { return _mm256_loadu_pd(p); }
  static V load_first(const double* p, std::uint32_t count) {
    return _mm256_maskload_pd(p,
                              _mm256_castpd_si256(first_lanes_doubles(first_lanes_words(count))));
  }
  static void store(double* p, V v) { _mm256_storeu_pd(p, v); }
  static V sqrt(V v) { return _mm256_sqrt_pd(v); }
  static V max(V a, V b) { return _mm256_max_pd(a, b); }
  static V fmadd(V a, V b, V c) { return _mm256_fmadd_pd(a, b, c); }
  static V relative(const double* v, const std::int32_t* i, const std::int32_t* j,
                    std::uint32_t count) {
    const std::uint32_t l1 = count > 1 ? 1 : 0, l2 = count > 2 ? 2 : 0, l3 = count > 3 ? 3 : 0;
    return _mm256_sub_pd(_mm256_setr_pd(v[i[0]], v[i[l1]], v[i[l2]], v[i[l3]]),
                         _mm256_setr_pd(v[j[0]], v[j[l1]], v[j[l2]], v[j[l3]]));
  }
};

}  // namespace

template <class Law>
bool pair_rows_avx2(const PairArrays& a, const NeighborList& list, const Box& box,
                    const ShellPotential& shell, const Law& law, std::size_t begin,
                    std::size_t end) {
  return row_stages::run_in_stages<Law, FourLanes, select_shell_pairs>(a, list, box, shell, law,
                                                                       begin, end);
}

template bool pair_rows_avx2(const PairArrays&, const NeighborList&, const Box&,
                             const ShellPotential&, const Frictionless&, std::size_t, std::size_t);
template bool pair_rows_avx2(const PairArrays&, const NeighborList&, const Box&,
                             const ShellPotential&, const SolidFriction&, std::size_t, std::size_t);
template bool pair_rows_avx2(const PairArrays&, const NeighborList&, const Box&,
                             const ShellPotential&, const UnbookedSolidFriction&, std::size_t,
                             std::size_t);

}  // namespace granular::md

#endif
