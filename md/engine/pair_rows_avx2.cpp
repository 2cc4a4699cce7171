// The vector pair rows on four lanes (AVX2 with FMA): the AVX-512 form's stages
// (pair_rows_avx512.cpp) with a permutation table for its compress and mask registers held as
// 4-bit integers. Same operations in the same order as pair_rows, hence the same bits.
#include "pair_rows_vector.hpp"

#if GRANULAR_AVX2_PAIRS

#include <immintrin.h>

#include "pair_row_stages.hpp"
#include "simd_lanes.hpp"

namespace granular::md {
namespace {

using row_stages::ShellPairs;

// GCC 12's own intrinsic headers trip -Wmaybe-uninitialized on masked gathers (GCC PR 105593,
// fixed in GCC 13); the warning is about the header's dummy operands.
#pragma GCC diagnostic push
#pragma GCC diagnostic ignored "-Wmaybe-uninitialized"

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
    // gathers (the rows 1.25x faster at phi = 0.40, N = 32000). Lanes past `left` repeat the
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

// The second vector stage, on the shell pairs only: the shell force, and with friction
// SolidFriction::coefficient, with the scalar loop's operations lane-wise.
template <class Law>
void evaluate_shell_pairs(const PairArrays& a, const ShellPotential& shell, const Law& law,
                          ShellPairs& pairs) {
  const __m256d R1 = _mm256_set1_pd(shell.R1), R2 = _mm256_set1_pd(shell.R2);
  const __m256d amplitude = _mm256_set1_pd(2.0 * shell.V0 * (shell.R2 - shell.R1));
  for (std::uint32_t q = 0; q < pairs.count; q += 4) {
    const __m128i valid_words = first_lanes_words(pairs.count - q);
    const __m256d valid = first_lanes_doubles(valid_words);
    // Padding lanes hold r2 = 0: their results are never read.
    const __m256d r = _mm256_sqrt_pd(_mm256_maskload_pd(pairs.r2 + q, _mm256_castpd_si256(valid)));
    const __m256d s = _mm256_sub_pd(r, R1);
    const __m256d normal = _mm256_div_pd(_mm256_mul_pd(_mm256_sub_pd(R2, r), amplitude),
                                         _mm256_mul_pd(_mm256_mul_pd(s, s), s));
    const __m256d radial = _mm256_div_pd(normal, r);
    if constexpr (Law::kUsesVelocity) {
      // Scalar loads, as in the first stage; lanes past the count repeat the first pair.
      const std::uint32_t left = pairs.count - q;
      const std::uint32_t l1 = left > 1 ? 1 : 0, l2 = left > 2 ? 2 : 0, l3 = left > 3 ? 3 : 0;
      const std::int32_t* i = pairs.i + q;
      const std::int32_t* j = pairs.j + q;
      auto relative = [&](const double* v) {
        return _mm256_sub_pd(_mm256_setr_pd(v[i[0]], v[i[l1]], v[i[l2]], v[i[l3]]),
                             _mm256_setr_pd(v[j[0]], v[j[l1]], v[j[l2]], v[j[l3]]));
      };
      const __m256d gx = relative(a.vx), gy = relative(a.vy), gz = relative(a.vz);
      const __m256d g =
          _mm256_sqrt_pd(_mm256_fmadd_pd(gz, gz, _mm256_fmadd_pd(gx, gx, _mm256_mul_pd(gy, gy))));
      const __m256d stick = _mm256_mul_pd(_mm256_mul_pd(_mm256_set1_pd(2.0 * law.mu), normal),
                                          _mm256_set1_pd(law.dt));
      // (-mu |F^n|) / max(...) is exactly -c of the scalar form (rounding is odd-symmetric).
      const __m256d minus_c =
          _mm256_div_pd(_mm256_mul_pd(normal, _mm256_set1_pd(-law.mu)),
                        _mm256_max_pd(_mm256_max_pd(stick, g), _mm256_set1_pd(1e-300)));
      const __m256d dx = _mm256_loadu_pd(pairs.dx + q), dy = _mm256_loadu_pd(pairs.dy + q),
                    dz = _mm256_loadu_pd(pairs.dz + q);
      _mm256_storeu_pd(pairs.px + q, _mm256_mul_pd(radial, dx));
      _mm256_storeu_pd(pairs.py + q, _mm256_mul_pd(radial, dy));
      _mm256_storeu_pd(pairs.pz + q, _mm256_mul_pd(radial, dz));
      _mm256_storeu_pd(pairs.qx + q, _mm256_mul_pd(minus_c, gx));
      _mm256_storeu_pd(pairs.qy + q, _mm256_mul_pd(minus_c, gy));
      _mm256_storeu_pd(pairs.qz + q, _mm256_mul_pd(minus_c, gz));
    } else {
      (void)a, (void)law;
      _mm256_storeu_pd(pairs.radial + q, radial);
    }
  }
}

#pragma GCC diagnostic pop

}  // namespace

template <class Law>
bool pair_rows_avx2(const PairArrays& a, const NeighborList& list, const Box& box,
                    const ShellPotential& shell, const Law& law, std::size_t begin,
                    std::size_t end) {
  return row_stages::run_in_stages<Law, select_shell_pairs, evaluate_shell_pairs<Law>>(
      a, list, box, shell, law, begin, end);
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
