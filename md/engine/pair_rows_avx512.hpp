// The pair loop on AVX-512: eight rows at once, one per lane. Lane l walks row i + l in list
// order and does, for each neighbour inside the shell, exactly the scalar loop's operations
// (pair_forces.hpp: the same fused minimum image and sums, which the scalar loop spells out with
// std::fma, and correctly rounded square roots and divisions), so the forces are bitwise those
// of the scalar loop
// (tests/unit/test_pair_rows.cpp holds the two to equality). Vectorising within a row instead
// would need a horizontal sum (another order), and rows are short: 1.5 to 6 neighbours.
// Lanes whose row has ended, and pairs outside the shell, are masked off, not branched on: the
// scalar loop's cutoff branch is unpredictable (a third of the listed pairs are inside R2).
#pragma once

#include <algorithm>
#include <cmath>
#include <cstdint>

#include "box.hpp"
#include "contact_laws.hpp"
#include "neighbor_list.hpp"
#include "pair_arrays.hpp"

#include "avx512_geometry.hpp"
#define GRANULAR_AVX512_PAIR_ROWS GRANULAR_AVX512_GEOMETRY

namespace granular::md {

#if GRANULAR_AVX512_PAIR_ROWS
// GCC 12's intrinsic headers trip -Wmaybe-uninitialized on their own placeholder operands where
// masked intrinsics are inlined (GCC PR 105593, fixed in GCC 13).
#pragma GCC diagnostic push
#pragma GCC diagnostic ignored "-Wmaybe-uninitialized"
#pragma GCC diagnostic ignored "-Wuninitialized"

// Rows [begin, end), at most kPairRowGroup of them; returns whether some pair was in the core.
template <class Law>
bool pair_rows_avx512(const PairArrays& a, const NeighborList& list, const Box& box,
                      const ShellPotential& shell, const Law& law, std::size_t begin,
                      std::size_t end) {
  using avx512::minimum_image, avx512::norm2;
  static_assert(kPairRowGroup == 8);
  const __mmask8 rows = static_cast<__mmask8>((1u << (end - begin)) - 1);
  const __m512d L = _mm512_set1_pd(box.L), inv_L = _mm512_set1_pd(box.inv_L);
  const __m512d R1 = _mm512_set1_pd(shell.R1), R2 = _mm512_set1_pd(shell.R2);
  const __m512d R1sq = _mm512_set1_pd(shell.R1 * shell.R1);
  const __m512d R2sq = _mm512_set1_pd(shell.R2 * shell.R2);
  const __m512d amplitude = _mm512_set1_pd(2.0 * shell.V0 * (shell.R2 - shell.R1));
  const __m512d xi = _mm512_maskz_loadu_pd(rows, a.x + begin);
  const __m512d yi = _mm512_maskz_loadu_pd(rows, a.y + begin);
  const __m512d zi = _mm512_maskz_loadu_pd(rows, a.z + begin);
  __m512d vxi = _mm512_setzero_pd(), vyi = vxi, vzi = vxi;
  if constexpr (Law::kUsesVelocity) {
    vxi = _mm512_maskz_loadu_pd(rows, a.vx + begin);
    vyi = _mm512_maskz_loadu_pd(rows, a.vy + begin);
    vzi = _mm512_maskz_loadu_pd(rows, a.vz + begin);
  }
  const __m256i first = _mm256_maskz_loadu_epi32(rows, list.offsets() + begin);
  const __m256i count =
      _mm256_sub_epi32(_mm256_maskz_loadu_epi32(rows, list.offsets() + begin + 1), first);
  alignas(32) std::uint32_t counts[8];
  _mm256_store_si256(reinterpret_cast<__m256i*>(counts), count);
  const std::uint32_t longest = *std::max_element(counts, counts + 8);

  __m512d fx = _mm512_setzero_pd(), fy = fx, fz = fx, ffx = fx, ffy = fx, ffz = fx;
  __mmask8 overlap = 0;
  for (std::uint32_t k = 0; k < longest; ++k) {
    const __m256i kk = _mm256_set1_epi32(static_cast<std::int32_t>(k));
    const __mmask8 active = _mm256_cmpgt_epu32_mask(count, kk);
    const __m256i j = _mm256_mmask_i32gather_epi32(_mm256_setzero_si256(), active,
                                                   _mm256_add_epi32(first, kk), list.entries(), 4);
    const __m512d dx =
        minimum_image(_mm512_sub_pd(xi, _mm512_mask_i32gather_pd(xi, active, j, a.x, 8)), L, inv_L);
    const __m512d dy =
        minimum_image(_mm512_sub_pd(yi, _mm512_mask_i32gather_pd(yi, active, j, a.y, 8)), L, inv_L);
    const __m512d dz =
        minimum_image(_mm512_sub_pd(zi, _mm512_mask_i32gather_pd(zi, active, j, a.z, 8)), L, inv_L);
    const __m512d r2 = norm2(dx, dy, dz);
    // "Not r2 >= R2^2", as the scalar loop's test (a NaN goes on and poisons the force there too).
    const __mmask8 inside = _mm512_mask_cmp_pd_mask(active, r2, R2sq, _CMP_NGE_UQ);
    const __mmask8 core = _mm512_mask_cmp_pd_mask(inside, r2, R1sq, _CMP_LE_OQ);
    overlap |= core;
    const __mmask8 on = inside & static_cast<__mmask8>(~core);
    if (!on) continue;
    const __m512d r = _mm512_mask_sqrt_pd(R2, on, r2);  // lanes off the shell: r = R2, finite
    const __m512d s = _mm512_sub_pd(r, R1);
    const __m512d normal = _mm512_div_pd(_mm512_mul_pd(amplitude, _mm512_sub_pd(R2, r)),
                                         _mm512_mul_pd(_mm512_mul_pd(s, s), s));
    const __m512d radial = _mm512_div_pd(normal, r);
    fx = _mm512_mask3_fmadd_pd(radial, dx, fx, on);
    fy = _mm512_mask3_fmadd_pd(radial, dy, fy, on);
    fz = _mm512_mask3_fmadd_pd(radial, dz, fz, on);
    if constexpr (Law::kUsesVelocity) {
      // SolidFriction::coefficient: mu |F^n| / max(max(|g|, 2 mu |F^n| dt), 1e-300).
      const __m512d zero = _mm512_setzero_pd();
      const __m512d gx = _mm512_sub_pd(vxi, _mm512_mask_i32gather_pd(zero, on, j, a.vx, 8));
      const __m512d gy = _mm512_sub_pd(vyi, _mm512_mask_i32gather_pd(zero, on, j, a.vy, 8));
      const __m512d gz = _mm512_sub_pd(vzi, _mm512_mask_i32gather_pd(zero, on, j, a.vz, 8));
      const __m512d g = _mm512_sqrt_pd(norm2(gx, gy, gz));
      const __m512d stick = _mm512_mul_pd(_mm512_mul_pd(_mm512_set1_pd(2.0 * law.mu), normal),
                                          _mm512_set1_pd(law.dt));
      const __m512d bound = _mm512_max_pd(_mm512_max_pd(g, stick), _mm512_set1_pd(1e-300));
      const __m512d c = _mm512_div_pd(_mm512_mul_pd(_mm512_set1_pd(law.mu), normal), bound);
      ffx = _mm512_mask3_fnmadd_pd(c, gx, ffx, on);
      ffy = _mm512_mask3_fnmadd_pd(c, gy, ffy, on);
      ffz = _mm512_mask3_fnmadd_pd(c, gz, ffz, on);
    }
  }
  if constexpr (Law::kUsesVelocity) {
    _mm256_mask_storeu_ps(a.ffx + begin, rows, _mm512_cvtpd_ps(ffx));
    _mm256_mask_storeu_ps(a.ffy + begin, rows, _mm512_cvtpd_ps(ffy));
    _mm256_mask_storeu_ps(a.ffz + begin, rows, _mm512_cvtpd_ps(ffz));
    fx = _mm512_add_pd(fx, ffx), fy = _mm512_add_pd(fy, ffy), fz = _mm512_add_pd(fz, ffz);
  }
  _mm512_mask_storeu_pd(a.fx + begin, rows, fx);
  _mm512_mask_storeu_pd(a.fy + begin, rows, fy);
  _mm512_mask_storeu_pd(a.fz + begin, rows, fz);
  return overlap != 0;
}

#pragma GCC diagnostic pop
#endif

}  // namespace granular::md
