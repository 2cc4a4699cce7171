// The stages of the vector pair rows (pair_rows_vector.hpp) that do not depend on the vector
// width: the entries' row labels, the buffer of shell pairs, the force evaluation on a width's
// lanes, the scalar scatter into both partners, and the loop over chunks that runs a width's own
// select stage.
#pragma once

#include <algorithm>
#include <cmath>
#include <cstddef>
#include <cstdint>

#include "box.hpp"
#include "contact_laws.hpp"
#include "neighbor_list.hpp"
#include "pair_arrays.hpp"
#include "pair_rows_vector.hpp"

#if GRANULAR_AVX2_KERNELS
#include <immintrin.h>

namespace granular::md::row_stages {

inline constexpr std::uint32_t kChunk = 128;  // list entries per pass of the vector stage

// The pairs of one chunk that lie inside the shell, in list order, with what the scatter needs:
// without friction the pair's |F^n|/r and separation (the scalar loop fuses their products into
// its sums), with friction the conservative and friction forces themselves (which it rounds).
struct ShellPairs {
  alignas(64) std::int32_t i[kChunk + 16];
  alignas(64) std::int32_t j[kChunk + 16];
  alignas(64) double dx[kChunk + 8], dy[kChunk + 8], dz[kChunk + 8];
  alignas(64) double r2[kChunk + 8];
  alignas(64) double radial[kChunk + 8];                              // |F^n| / r
  alignas(64) double px[kChunk + 8], py[kChunk + 8], pz[kChunk + 8];  // conservative, on i
  alignas(64) double qx[kChunk + 8], qy[kChunk + 8], qz[kChunk + 8];  // friction, on i
  std::uint32_t count = 0;
};

// Row index of each entry k in [k0, k1): rows[k - k0] (room for kChunk + 8). `row` is a row
// whose entries start at or before k0; returns the row holding k1 - 1. Each row stores its index
// eight at a time from its first entry on, and the next row overwrites the excess: without a
// branch on the row's length, which varies at random (0 to ~10 entries) and mispredicted.
inline std::size_t label_rows(const std::uint32_t* offsets, std::size_t row, std::uint32_t k0,
                              std::uint32_t k1, std::int32_t* rows) {
  while (offsets[row + 1] <= k0) ++row;
  const std::size_t first_row = row;
  for (; offsets[row] < k1; ++row) {
    const __m256i label = _mm256_set1_epi32(static_cast<std::int32_t>(row));
    std::uint32_t k = row == first_row ? k0 : offsets[row];
    const std::uint32_t stop = std::min(offsets[row + 1], k1);
    do {
      _mm256_storeu_si256(reinterpret_cast<__m256i*>(rows + (k - k0)), label);
      k += 8;
    } while (k < stop);
  }
  return row - 1;
}

// The running sums of the row being scattered; a row's sum goes to its particle once the next
// row starts, as in the scalar loop (every later row's partners lie above it).
struct RowSums {
  std::int32_t row = -1;
  double fx = 0.0, fy = 0.0, fz = 0.0;
  double ffx = 0.0, ffy = 0.0, ffz = 0.0;
};

// Forced inline: with the books GCC left it out of line, and the call's return then waited on
// the row sums it had to store to memory; inline they stay in registers (+6% with books at
// phi = 0.40, N = 32000, one thread; the laws without books were inlined already).
template <class Law>
[[gnu::always_inline]] inline void flush_row(const PairArrays& a, RowSums& sums) {
  if (sums.row < 0) return;
  const std::int32_t i = sums.row;
  if constexpr (Law::kUsesVelocity) {
    if constexpr (Law::kKeepsFrictionPart) {
      a.ffx[i] += static_cast<float>(sums.ffx);
      a.ffy[i] += static_cast<float>(sums.ffy);
      a.ffz[i] += static_cast<float>(sums.ffz);
    }
    sums.fx += sums.ffx, sums.fy += sums.ffy, sums.fz += sums.ffz;
  }
  a.fx[i] += sums.fx;
  a.fy[i] += sums.fy;
  a.fz[i] += sums.fz;
}

// The scalar stage: each shell pair's force to both partners, with the scalar loop's operations
// in its order (its fused multiply-adds written out as std::fma), hence its bits.
template <class Law>
inline void scatter_shell_pairs(const PairArrays& a, const ShellPairs& pairs, RowSums& sums) {
  double* __restrict fx_out = a.fx;
  double* __restrict fy_out = a.fy;
  double* __restrict fz_out = a.fz;
  for (std::uint32_t q = 0; q < pairs.count; ++q) {
    const std::int32_t i = pairs.i[q], j = pairs.j[q];
    if (i != sums.row) {
      flush_row<Law>(a, sums);
      sums = RowSums{i};
    }
    if constexpr (Law::kUsesVelocity) {
      const double px = pairs.px[q], py = pairs.py[q], pz = pairs.pz[q];
      const double qx = pairs.qx[q], qy = pairs.qy[q], qz = pairs.qz[q];
      sums.fx += px, sums.fy += py, sums.fz += pz;
      sums.ffx += qx, sums.ffy += qy, sums.ffz += qz;
      if constexpr (Law::kKeepsFrictionPart) {
        a.ffx[j] -= static_cast<float>(qx);
        a.ffy[j] -= static_cast<float>(qy);
        a.ffz[j] -= static_cast<float>(qz);
      }
      fx_out[j] -= px + qx;
      fy_out[j] -= py + qy;
      fz_out[j] -= pz + qz;
    } else {
      const double w = pairs.radial[q], dx = pairs.dx[q], dy = pairs.dy[q], dz = pairs.dz[q];
      sums.fx = std::fma(w, dx, sums.fx);
      sums.fy = std::fma(w, dy, sums.fy);
      sums.fz = std::fma(w, dz, sums.fz);
      fx_out[j] = std::fma(-w, dx, fx_out[j]);
      fy_out[j] = std::fma(-w, dy, fy_out[j]);
      fz_out[j] = std::fma(-w, dz, fz_out[j]);
    }
  }
}

// The second vector stage, on the shell pairs only (every lane busy): the shell force, and with
// friction SolidFriction::coefficient, with the scalar loop's operations lane-wise. Written
// once for both widths: `Lanes` (in pair_rows_avx512.cpp and pair_rows_avx2.cpp) gives the
// vector type V, its loads, stores, square root, max and fused multiply-add, and the pairs'
// relative velocity. V's + - * / are GCC's element-wise operators; no product here feeds a sum
// (where GCC would fuse the two), except in g, which is fused explicitly as the scalar loop's
// is.
template <class Lanes, class Law>
void evaluate_shell_pairs(const PairArrays& a, const ShellPotential& shell, const Law& law,
                          ShellPairs& pairs) {
  using V = typename Lanes::V;
  const V R1 = Lanes::set1(shell.R1), R2 = Lanes::set1(shell.R2);
  const V amplitude = Lanes::set1(2.0 * shell.V0 * (shell.R2 - shell.R1));
  for (std::uint32_t q = 0; q < pairs.count; q += Lanes::kWidth) {
    const std::uint32_t left = pairs.count - q;
    // Padding lanes hold r2 = 0: their results are never read.
    const V r = Lanes::sqrt(Lanes::load_first(pairs.r2 + q, left));
    const V s = r - R1;
    const V normal = ((R2 - r) * amplitude) / ((s * s) * s);
    const V radial = normal / r;
    if constexpr (Law::kUsesVelocity) {
      const std::int32_t* i = pairs.i + q;
      const std::int32_t* j = pairs.j + q;
      const V gx = Lanes::relative(a.vx, i, j, left), gy = Lanes::relative(a.vy, i, j, left),
              gz = Lanes::relative(a.vz, i, j, left);
      const V g = Lanes::sqrt(Lanes::fmadd(gz, gz, Lanes::fmadd(gx, gx, gy * gy)));
      const V stick = (Lanes::set1(2.0 * law.mu) * normal) * Lanes::set1(law.dt);
      // (-mu |F^n|) / max(...) is exactly -c of the scalar form (rounding is odd-symmetric).
      const V minus_c =
          (normal * Lanes::set1(-law.mu)) / Lanes::max(Lanes::max(stick, g), Lanes::set1(1e-300));
      const V dx = Lanes::load(pairs.dx + q), dy = Lanes::load(pairs.dy + q),
              dz = Lanes::load(pairs.dz + q);
      Lanes::store(pairs.px + q, radial * dx);
      Lanes::store(pairs.py + q, radial * dy);
      Lanes::store(pairs.pz + q, radial * dz);
      Lanes::store(pairs.qx + q, minus_c * gx);
      Lanes::store(pairs.qy + q, minus_c * gy);
      Lanes::store(pairs.qz + q, minus_c * gz);
    } else {
      (void)a, (void)law;
      Lanes::store(pairs.radial + q, radial);
    }
  }
}

// The rows [begin, end) chunk by chunk: label each entry with its row, then a width's own select
// stage, Select (the shell pairs into the buffer; returns whether a pair was inside the core),
// the evaluate stage on its Lanes, and the scatter. Returns whether a pair was inside the core.
template <class Law, class Lanes, auto Select>
bool run_in_stages(const PairArrays& a, const NeighborList& list, const Box& box,
                   const ShellPotential& shell, const Law& law, std::size_t begin,
                   std::size_t end) {
  const std::uint32_t* offsets = list.offsets();
  const std::uint32_t first = offsets[begin], last = offsets[end];
  alignas(64) std::int32_t rows[kChunk + 8];
  ShellPairs pairs;
  RowSums sums;
  bool core = false;
  std::size_t row = begin;
  for (std::uint32_t k0 = first; k0 < last; k0 += kChunk) {
    const std::uint32_t k1 = std::min(last, k0 + kChunk);
    row = label_rows(offsets, row, k0, k1, rows);
    core = Select(a, list.rows(), list.entries(), rows, k0, k1, box, shell, pairs) || core;
    evaluate_shell_pairs<Lanes>(a, shell, law, pairs);
    scatter_shell_pairs<Law>(a, pairs, sums);
  }
  flush_row<Law>(a, sums);
  return core;
}

}  // namespace granular::md::row_stages
#endif
