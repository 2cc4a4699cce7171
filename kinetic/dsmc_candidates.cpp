// Built with -ffp-contract=off (kinetic/CMakeLists.txt): every fused multiply-add here is
// written out, so that the scalar, AVX2 and AVX-512 kernels perform the same operations in the
// same order and give the same bits.
#include "dsmc_candidates.hpp"

#if defined(__AVX512F__) && defined(__AVX512CD__) && defined(__AVX512DQ__)
#include <immintrin.h>
// GCC 12.2 warns of its own _mm512_undefined_* placeholders inside these intrinsics (GCC PR
// 105593, a false positive, judged at the call sites); this file has no uninitialised values.
#pragma GCC diagnostic ignored "-Wuninitialized"
#pragma GCC diagnostic ignored "-Wmaybe-uninitialized"
#define GRANULAR_AVX512_CANDIDATES 1
#endif
#if defined(__AVX2__) && defined(__FMA__)
#include <immintrin.h>
#define GRANULAR_AVX2_CANDIDATES 1
#endif

namespace granular::kinetic {

NoiseWidths::NoiseWidths(double variance_per_step) : per_step(variance_per_step), table(1024) {
  for (std::size_t k = 0; k < table.size(); ++k)
    table[k] = std::sqrt(per_step * static_cast<double>(k));
}

void CandidateChunk::draw(std::size_t n, std::uint64_t particles, bool lazy_noise, BatchedRng& rng,
                          BatchedRng& noise_rng) {
  count = n;
  // Per candidate, the words of one bits() and one uniform() call, drawn in bulk so that the
  // loop vectorises.
  alignas(64) std::array<std::uint64_t, 2 * kSize> w;
  rng.words(w.data(), 2 * n);
  for (std::size_t c = 0; c < n; ++c) {
    // Two independent indices from one 64-bit word by multiply-shift (bias < N / 2^32).
    const std::uint64_t bits = w[2 * c];
    const auto i = static_cast<std::uint32_t>(((bits >> 32) * particles) >> 32);
    const auto j = static_cast<std::uint32_t>(((bits & 0xffffffffull) * (particles - 1)) >> 32);
    first[c] = i, second[c] = j + (j >= i);
    acceptance[c] = to_unit(w[2 * c + 1]);
  }
  if (lazy_noise) noise_rng.normals(noise.data(), 6 * n);
}

// The normal n has pdf proportional to n.g on the hemisphere around g: the direction of
// m = g + |g| u, for u a uniform unit vector, has exactly that (Lambertian) law. With |u| = 1,
// m.g = |g|^2 (1 + u.g/|g|) and |m|^2 = 2 m.g, so the impulse (1+e)/2 (n.g) n is (1+e)/4 m: no
// normalisation, no division, and the energy lost is (1-e^2)/4 (n.g)^2 = (1-e^2)/8 m.g. u is
// Marsaglia's (1972) map of the disc point onto the sphere, of unit length to double rounding
// (BatchedRng::DiscPoint). At the antipode u = -g/|g|, m = 0: the grazing limit, no impulse.
double collide_ihs(double e, Vec& vi, Vec& vj, const Vec& g, double g2, BatchedRng::DiscPoint d) {
  const double gabs = std::sqrt(g2);
  const double r = d.root * gabs;
  const Vec m = {std::fma(r, d.x, g[0]), std::fma(r, d.y, g[1]),
                 std::fma(gabs, 1.0 - 2.0 * d.s, g[2])};
  const double impulse = 0.25 * (1.0 + e);
  for (int a = 0; a < 3; ++a) vi[a] = std::fma(-impulse, m[a], vi[a]);
  for (int a = 0; a < 3; ++a) vj[a] = std::fma(impulse, m[a], vj[a]);
  return 0.125 * (1.0 - e * e) * dot(m, g);  // reduced mass 1/2
}

namespace {
// The scalar loop's collision: collide_ihs with the next disc point.
auto ihs_collider(double e, BatchedRng& rng) {
  return [e, &rng](Vec& vi, Vec& vj, const Vec& g, double g2) {
    return collide_ihs(e, vi, vj, g, g2, rng.disc());
  };
}
}  // namespace

#ifdef GRANULAR_AVX512_CANDIDATES
namespace {

// Eight records, one per lane: the three velocity components and the noise step's bits.
// load_records and store_records are forced inline: GCC kept them out of line, and four
// registers returned through memory cost 11% of a run.
struct Records {
  __m512d x, y, z, step;
};

[[gnu::always_inline]] inline Records load_records(const std::vector<Molecule>& gas,
                                                   const std::uint32_t* index) {
  auto pair = [&](int l) {
    return _mm512_insertf64x4(_mm512_castpd256_pd512(_mm256_load_pd(gas[index[l]].v.data())),
                              _mm256_load_pd(gas[index[l + 1]].v.data()), 1);
  };
  const __m512d r01 = pair(0), r23 = pair(2), r45 = pair(4), r67 = pair(6);
  // [x0 x2 z0 z2 x1 x3 z1 z3] and [y0 y2 s0 s2 y1 y3 s1 s3], then the same for records 4-7.
  const __m512d xz_low = _mm512_unpacklo_pd(r01, r23), ys_low = _mm512_unpackhi_pd(r01, r23);
  const __m512d xz_high = _mm512_unpacklo_pd(r45, r67), ys_high = _mm512_unpackhi_pd(r45, r67);
  const __m512i even = _mm512_setr_epi64(0, 4, 1, 5, 8, 12, 9, 13);
  const __m512i odd = _mm512_setr_epi64(2, 6, 3, 7, 10, 14, 11, 15);
  return {
      _mm512_permutex2var_pd(xz_low, even, xz_high), _mm512_permutex2var_pd(ys_low, even, ys_high),
      _mm512_permutex2var_pd(xz_low, odd, xz_high), _mm512_permutex2var_pd(ys_low, odd, ys_high)};
}

[[gnu::always_inline]] inline void store_records(std::vector<Molecule>& gas,
                                                 const std::uint32_t* index, const Records& r) {
  // (x, y) and (z, step) pairs of lanes 0 2 4 6 and 1 3 5 7, then whole records in 256 bits.
  const __m512d xy_even = _mm512_unpacklo_pd(r.x, r.y), xy_odd = _mm512_unpackhi_pd(r.x, r.y);
  const __m512d zs_even = _mm512_unpacklo_pd(r.z, r.step), zs_odd = _mm512_unpackhi_pd(r.z, r.step);
  const __m512d low_even = _mm512_shuffle_f64x2(xy_even, zs_even, _MM_SHUFFLE(1, 0, 1, 0));
  const __m512d low_odd = _mm512_shuffle_f64x2(xy_odd, zs_odd, _MM_SHUFFLE(1, 0, 1, 0));
  const __m512d high_even = _mm512_shuffle_f64x2(xy_even, zs_even, _MM_SHUFFLE(3, 2, 3, 2));
  const __m512d high_odd = _mm512_shuffle_f64x2(xy_odd, zs_odd, _MM_SHUFFLE(3, 2, 3, 2));
  const __m512d records[4] = {_mm512_shuffle_f64x2(low_even, low_odd, _MM_SHUFFLE(2, 0, 2, 0)),
                              _mm512_shuffle_f64x2(low_even, low_odd, _MM_SHUFFLE(3, 1, 3, 1)),
                              _mm512_shuffle_f64x2(high_even, high_odd, _MM_SHUFFLE(2, 0, 2, 0)),
                              _mm512_shuffle_f64x2(high_even, high_odd, _MM_SHUFFLE(3, 1, 3, 1))};
  for (int k = 0; k < 4; ++k) {
    _mm256_store_pd(gas[index[2 * k]].v.data(), _mm512_castpd512_pd256(records[k]));
    _mm256_store_pd(gas[index[2 * k + 1]].v.data(), _mm512_extractf64x4_pd(records[k], 1));
  }
}

__m512d lanes_norm2(__m512d a, __m512d b, __m512d c) {
  return _mm512_fmadd_pd(c, c, _mm512_fmadd_pd(b, b, _mm512_mul_pd(a, a)));
}

// The scalar NoiseWidths::catch_up on eight lanes: the width sqrt(k xi^2 dt) is the table's value
// (computed here, which is as fast as a gather from the table).
void catch_up_lanes(Records& r, __m512i step, const NoiseWidths& widths, const double* z,
                    std::size_t stride) {
  const __m512d pending = _mm512_cvtepi64_pd(_mm512_sub_epi64(step, _mm512_castpd_si512(r.step)));
  const __m512d s = _mm512_sqrt_pd(_mm512_mul_pd(_mm512_set1_pd(widths.per_step), pending));
  r.x = _mm512_fmadd_pd(s, _mm512_loadu_pd(z), r.x);
  r.y = _mm512_fmadd_pd(s, _mm512_loadu_pd(z + stride), r.y);
  r.z = _mm512_fmadd_pd(s, _mm512_loadu_pd(z + 2 * stride), r.z);
  r.step = _mm512_castsi512_pd(step);
}

// collide_ihs on the lanes in `accepted`, with their disc points in lane order; returns each
// lane's energy loss.
__m512d collide_lanes(double e, __mmask8 accepted, Records& a, Records& b, __m512d gx, __m512d gy,
                      __m512d gz, __m512d g2, BatchedRng& rng) {
  double scratch[4][8] = {};
  const auto run = rng.disc_run(static_cast<std::size_t>(__builtin_popcount(accepted)), scratch);
  const __m512d x = _mm512_maskz_expand_pd(accepted, _mm512_loadu_pd(run.x));
  const __m512d y = _mm512_maskz_expand_pd(accepted, _mm512_loadu_pd(run.y));
  const __m512d s = _mm512_maskz_expand_pd(accepted, _mm512_loadu_pd(run.s));
  const __m512d root = _mm512_maskz_expand_pd(accepted, _mm512_loadu_pd(run.root));
  const __m512d gabs = _mm512_sqrt_pd(g2);
  const __m512d r = _mm512_mul_pd(root, gabs);
  const __m512d mx = _mm512_fmadd_pd(r, x, gx), my = _mm512_fmadd_pd(r, y, gy);
  const __m512d mz = _mm512_fmadd_pd(
      gabs, _mm512_sub_pd(_mm512_set1_pd(1.0), _mm512_mul_pd(_mm512_set1_pd(2.0), s)), gz);
  const __m512d impulse = _mm512_set1_pd(0.25 * (1.0 + e));
  a.x = _mm512_mask_blend_pd(accepted, a.x, _mm512_fnmadd_pd(impulse, mx, a.x));
  a.y = _mm512_mask_blend_pd(accepted, a.y, _mm512_fnmadd_pd(impulse, my, a.y));
  a.z = _mm512_mask_blend_pd(accepted, a.z, _mm512_fnmadd_pd(impulse, mz, a.z));
  b.x = _mm512_mask_blend_pd(accepted, b.x, _mm512_fmadd_pd(impulse, mx, b.x));
  b.y = _mm512_mask_blend_pd(accepted, b.y, _mm512_fmadd_pd(impulse, my, b.y));
  b.z = _mm512_mask_blend_pd(accepted, b.z, _mm512_fmadd_pd(impulse, mz, b.z));
  const __m512d gm = _mm512_fmadd_pd(mz, gz, _mm512_fmadd_pd(my, gy, _mm512_mul_pd(mx, gx)));
  return _mm512_mul_pd(_mm512_set1_pd(0.125 * (1.0 - e * e)), gm);
}

// Eight candidates at once, one per lane, where that is the scalar loop's result: no molecule
// appears twice among them (else a later one must see the earlier collision) and none is faster
// than g_max (else the bound rises in the middle). Otherwise, about one group in 900 at
// N = 1e5, the scalar loop takes the group.
StepCollisions collide_ihs_avx512(std::vector<Molecule>& gas, const CandidateChunk& chunk,
                                  std::int64_t step, bool lazy_noise, const NoiseWidths& widths,
                                  double e, AcceptanceBound& bound, BatchedRng& rng) {
  constexpr std::size_t kLanes = StepCollisions::kLanes, kAhead = 16;
  const auto collide = ihs_collider(e, rng);
  StepCollisions out;
  const __m512i step_lanes = _mm512_set1_epi64(step);
  // Lane l holds the losses of candidates l, l + 8, ... (StepCollisions); the scalar fallback
  // adds to out.lost_lanes, so the register is written back around it.
  __m512d lost = _mm512_setzero_pd();
  auto scalar_group = [&](std::size_t first) {
    _mm512_store_pd(out.lost_lanes.data(), lost);
    candidate_loop(gas, chunk, first, first + kLanes, step, lazy_noise, widths, bound, out,
                   collide);
    lost = _mm512_load_pd(out.lost_lanes.data());
  };
  std::size_t c = 0;
  for (; c + kLanes <= chunk.count; c += kLanes) {
    for (std::size_t k = c + kAhead; k < std::min(c + kAhead + kLanes, chunk.count); ++k)
      __builtin_prefetch(&gas[chunk.first[k]], 1), __builtin_prefetch(&gas[chunk.second[k]], 1);
    const __m512i indices = _mm512_inserti64x4(
        _mm512_castsi256_si512(
            _mm256_load_si256(reinterpret_cast<const __m256i*>(&chunk.first[c]))),
        _mm256_load_si256(reinterpret_cast<const __m256i*>(&chunk.second[c])), 1);
    const __m512i conflicts = _mm512_conflict_epi32(indices);
    if (_mm512_test_epi32_mask(conflicts, conflicts)) {
      scalar_group(c);
      continue;
    }
    Records a = load_records(gas, &chunk.first[c]), b = load_records(gas, &chunk.second[c]);
    if (lazy_noise) {
      catch_up_lanes(a, step_lanes, widths, chunk.noise_row(0) + c, chunk.count);
      catch_up_lanes(b, step_lanes, widths, chunk.noise_row(3) + c, chunk.count);
    }
    const __m512d gx = _mm512_sub_pd(a.x, b.x), gy = _mm512_sub_pd(a.y, b.y),
                  gz = _mm512_sub_pd(a.z, b.z);
    const __m512d g2 = lanes_norm2(gx, gy, gz);
    const __m512d g_max = _mm512_set1_pd(bound.g_max);
    if (_mm512_cmp_pd_mask(g2, _mm512_mul_pd(g_max, g_max), _CMP_GT_OQ)) {
      scalar_group(c);
      continue;
    }
    const __m512d threshold = _mm512_mul_pd(_mm512_loadu_pd(&chunk.acceptance[c]), g_max);
    const __mmask8 accepted =
        _mm512_cmp_pd_mask(_mm512_mul_pd(threshold, threshold), g2, _CMP_LT_OQ);
    if (accepted) {
      // A rejected lane adds +0, which leaves its sum's bits as they are (a lane starts at +0,
      // so it is never -0): the scalar loop's sums.
      lost = _mm512_add_pd(lost, _mm512_maskz_mov_pd(accepted, collide_lanes(e, accepted, a, b, gx,
                                                                             gy, gz, g2, rng)));
      out.accepted += __builtin_popcount(accepted);
    }
    store_records(gas, &chunk.first[c], a);
    store_records(gas, &chunk.second[c], b);
  }
  _mm512_store_pd(out.lost_lanes.data(), lost);
  candidate_loop(gas, chunk, c, chunk.count, step, lazy_noise, widths, bound, out, collide);
  return out;
}

}  // namespace

#endif

#ifdef GRANULAR_AVX2_CANDIDATES
namespace {

// Four records, one per lane, by a 4x4 transpose of the molecules' 256-bit records (its own
// inverse, for the stores).
struct Records4 {
  __m256d x, y, z, step;
};

[[gnu::always_inline]] inline void transpose(__m256d& a, __m256d& b, __m256d& c, __m256d& d) {
  const __m256d ab_low = _mm256_unpacklo_pd(a, b), ab_high = _mm256_unpackhi_pd(a, b);
  const __m256d cd_low = _mm256_unpacklo_pd(c, d), cd_high = _mm256_unpackhi_pd(c, d);
  a = _mm256_permute2f128_pd(ab_low, cd_low, 0x20);
  b = _mm256_permute2f128_pd(ab_high, cd_high, 0x20);
  c = _mm256_permute2f128_pd(ab_low, cd_low, 0x31);
  d = _mm256_permute2f128_pd(ab_high, cd_high, 0x31);
}

[[gnu::always_inline]] inline Records4 load_records4(const std::vector<Molecule>& gas,
                                                     const std::uint32_t* index) {
  Records4 r = {_mm256_load_pd(gas[index[0]].v.data()), _mm256_load_pd(gas[index[1]].v.data()),
                _mm256_load_pd(gas[index[2]].v.data()), _mm256_load_pd(gas[index[3]].v.data())};
  transpose(r.x, r.y, r.z, r.step);
  return r;
}

[[gnu::always_inline]] inline void store_records4(std::vector<Molecule>& gas,
                                                  const std::uint32_t* index, Records4 r) {
  transpose(r.x, r.y, r.z, r.step);
  _mm256_store_pd(gas[index[0]].v.data(), r.x);
  _mm256_store_pd(gas[index[1]].v.data(), r.y);
  _mm256_store_pd(gas[index[2]].v.data(), r.z);
  _mm256_store_pd(gas[index[3]].v.data(), r.step);
}

// NoiseWidths::catch_up on four lanes. AVX2 has no int64 -> double conversion: the pending
// count (0 <= k < 2^52) is added to 2^52's bits and 2^52 taken off, which is exact.
void catch_up_lanes4(Records4& r, __m256i step, const NoiseWidths& widths, const double* z,
                     std::size_t stride) {
  const __m256i pending = _mm256_sub_epi64(step, _mm256_castpd_si256(r.step));
  const __m256d two52 = _mm256_set1_pd(0x1.0p52);
  const __m256d k = _mm256_sub_pd(
      _mm256_castsi256_pd(_mm256_add_epi64(pending, _mm256_castpd_si256(two52))), two52);
  const __m256d s = _mm256_sqrt_pd(_mm256_mul_pd(_mm256_set1_pd(widths.per_step), k));
  r.x = _mm256_fmadd_pd(s, _mm256_loadu_pd(z), r.x);
  r.y = _mm256_fmadd_pd(s, _mm256_loadu_pd(z + stride), r.y);
  r.z = _mm256_fmadd_pd(s, _mm256_loadu_pd(z + 2 * stride), r.z);
  r.step = _mm256_castsi256_pd(step);
}

// collide_ihs on the lanes in `accepted` (its mask and bits), with their disc points in lane
// order; returns each lane's energy loss.
__m256d collide_lanes4(double e, __m256d accepted, int accepted_bits, Records4& a, Records4& b,
                       __m256d gx, __m256d gy, __m256d gz, __m256d g2, BatchedRng& rng) {
  double scratch[4][8] = {};
  const auto run =
      rng.disc_run(static_cast<std::size_t>(__builtin_popcount(accepted_bits)), scratch);
  alignas(32) double px[4] = {}, py[4] = {}, ps[4] = {}, proot[4] = {};
  for (int l = 0, k = 0; l < 4; ++l)  // the run's points expanded to their lanes
    if (accepted_bits >> l & 1)
      px[l] = run.x[k], py[l] = run.y[k], ps[l] = run.s[k], proot[l] = run.root[k], ++k;
  const __m256d gabs = _mm256_sqrt_pd(g2);
  const __m256d r = _mm256_mul_pd(_mm256_load_pd(proot), gabs);
  const __m256d mx = _mm256_fmadd_pd(r, _mm256_load_pd(px), gx);
  const __m256d my = _mm256_fmadd_pd(r, _mm256_load_pd(py), gy);
  const __m256d mz = _mm256_fmadd_pd(
      gabs,
      _mm256_sub_pd(_mm256_set1_pd(1.0), _mm256_mul_pd(_mm256_set1_pd(2.0), _mm256_load_pd(ps))),
      gz);
  const __m256d impulse = _mm256_set1_pd(0.25 * (1.0 + e));
  a.x = _mm256_blendv_pd(a.x, _mm256_fnmadd_pd(impulse, mx, a.x), accepted);
  a.y = _mm256_blendv_pd(a.y, _mm256_fnmadd_pd(impulse, my, a.y), accepted);
  a.z = _mm256_blendv_pd(a.z, _mm256_fnmadd_pd(impulse, mz, a.z), accepted);
  b.x = _mm256_blendv_pd(b.x, _mm256_fmadd_pd(impulse, mx, b.x), accepted);
  b.y = _mm256_blendv_pd(b.y, _mm256_fmadd_pd(impulse, my, b.y), accepted);
  b.z = _mm256_blendv_pd(b.z, _mm256_fmadd_pd(impulse, mz, b.z), accepted);
  const __m256d gm = _mm256_fmadd_pd(mz, gz, _mm256_fmadd_pd(my, gy, _mm256_mul_pd(mx, gx)));
  return _mm256_mul_pd(_mm256_set1_pd(0.125 * (1.0 - e * e)), gm);
}

// Whether the eight molecules of four candidates hold one twice (a candidate's own two differ
// by construction): each of the four lanes' first and second against the others, rotated.
bool repeats_a_molecule(const std::uint32_t* first, const std::uint32_t* second) {
  const __m128i a = _mm_load_si128(reinterpret_cast<const __m128i*>(first));
  const __m128i b = _mm_load_si128(reinterpret_cast<const __m128i*>(second));
  const __m128i a1 = _mm_shuffle_epi32(a, 0x39), a2 = _mm_shuffle_epi32(a, 0x4e);
  const __m128i b1 = _mm_shuffle_epi32(b, 0x39), b2 = _mm_shuffle_epi32(b, 0x4e);
  const __m128i a3 = _mm_shuffle_epi32(a, 0x93);
  __m128i equal = _mm_or_si128(_mm_cmpeq_epi32(a, a1), _mm_cmpeq_epi32(a, a2));
  equal = _mm_or_si128(equal, _mm_or_si128(_mm_cmpeq_epi32(b, b1), _mm_cmpeq_epi32(b, b2)));
  equal = _mm_or_si128(equal, _mm_or_si128(_mm_cmpeq_epi32(b, a1), _mm_cmpeq_epi32(b, a2)));
  equal = _mm_or_si128(equal, _mm_or_si128(_mm_cmpeq_epi32(b, a3), _mm_cmpeq_epi32(b, a)));
  return !_mm_testz_si128(equal, equal);
}

// collide_ihs_avx512 on four lanes: four candidates at once where that is the scalar loop's
// result, the scalar loop otherwise. Candidate c's loss goes to lane c % 8 of StepCollisions,
// so a group of four adds to one half of the lanes, the halves in turn.
StepCollisions collide_ihs_avx2(std::vector<Molecule>& gas, const CandidateChunk& chunk,
                                std::int64_t step, bool lazy_noise, const NoiseWidths& widths,
                                double e, AcceptanceBound& bound, BatchedRng& rng) {
  constexpr std::size_t kLanes = 4, kAhead = 16;
  static_assert(StepCollisions::kLanes == 2 * kLanes);
  const auto collide = ihs_collider(e, rng);
  StepCollisions out;
  const __m256i step_lanes = _mm256_set1_epi64x(step);
  __m256d lost[2] = {_mm256_setzero_pd(), _mm256_setzero_pd()};
  auto scalar_group = [&](std::size_t first) {
    _mm256_store_pd(&out.lost_lanes[0], lost[0]);
    _mm256_store_pd(&out.lost_lanes[4], lost[1]);
    candidate_loop(gas, chunk, first, first + kLanes, step, lazy_noise, widths, bound, out,
                   collide);
    lost[0] = _mm256_load_pd(&out.lost_lanes[0]);
    lost[1] = _mm256_load_pd(&out.lost_lanes[4]);
  };
  std::size_t c = 0;
  for (; c + kLanes <= chunk.count; c += kLanes) {
    for (std::size_t k = c + kAhead; k < std::min(c + kAhead + kLanes, chunk.count); ++k)
      __builtin_prefetch(&gas[chunk.first[k]], 1), __builtin_prefetch(&gas[chunk.second[k]], 1);
    if (repeats_a_molecule(&chunk.first[c], &chunk.second[c])) {
      scalar_group(c);
      continue;
    }
    Records4 a = load_records4(gas, &chunk.first[c]), b = load_records4(gas, &chunk.second[c]);
    if (lazy_noise) {
      catch_up_lanes4(a, step_lanes, widths, chunk.noise_row(0) + c, chunk.count);
      catch_up_lanes4(b, step_lanes, widths, chunk.noise_row(3) + c, chunk.count);
    }
    const __m256d gx = _mm256_sub_pd(a.x, b.x), gy = _mm256_sub_pd(a.y, b.y),
                  gz = _mm256_sub_pd(a.z, b.z);
    const __m256d g2 = _mm256_fmadd_pd(gz, gz, _mm256_fmadd_pd(gy, gy, _mm256_mul_pd(gx, gx)));
    const __m256d g_max = _mm256_set1_pd(bound.g_max);
    if (_mm256_movemask_pd(_mm256_cmp_pd(g2, _mm256_mul_pd(g_max, g_max), _CMP_GT_OQ))) {
      scalar_group(c);
      continue;
    }
    const __m256d threshold = _mm256_mul_pd(_mm256_loadu_pd(&chunk.acceptance[c]), g_max);
    const __m256d accepted = _mm256_cmp_pd(_mm256_mul_pd(threshold, threshold), g2, _CMP_LT_OQ);
    const int accepted_bits = _mm256_movemask_pd(accepted);
    if (accepted_bits) {
      // A rejected lane adds +0, as in the AVX-512 kernel: the scalar loop's sums.
      __m256d& half = lost[(c / kLanes) % 2];
      half =
          _mm256_add_pd(half, _mm256_and_pd(accepted, collide_lanes4(e, accepted, accepted_bits, a,
                                                                     b, gx, gy, gz, g2, rng)));
      out.accepted += __builtin_popcount(accepted_bits);
    }
    store_records4(gas, &chunk.first[c], a);
    store_records4(gas, &chunk.second[c], b);
  }
  _mm256_store_pd(&out.lost_lanes[0], lost[0]);
  _mm256_store_pd(&out.lost_lanes[4], lost[1]);
  candidate_loop(gas, chunk, c, chunk.count, step, lazy_noise, widths, bound, out, collide);
  return out;
}

}  // namespace
#endif

CandidateKernel fastest_candidate_kernel() {
#if defined(GRANULAR_AVX512_CANDIDATES)
  return CandidateKernel::kAvx512;
#elif defined(GRANULAR_AVX2_CANDIDATES)
  return CandidateKernel::kAvx2;
#else
  return CandidateKernel::kScalar;
#endif
}
bool candidate_kernel_available(CandidateKernel kernel) {
  switch (kernel) {
    case CandidateKernel::kScalar:
      return true;
    case CandidateKernel::kAvx2:
#ifdef GRANULAR_AVX2_CANDIDATES
      return true;
#else
      return false;
#endif
    case CandidateKernel::kAvx512:
#ifdef GRANULAR_AVX512_CANDIDATES
      return true;
#else
      return false;
#endif
  }
  return false;
}

StepCollisions collide_ihs_chunk(std::vector<Molecule>& gas, const CandidateChunk& chunk,
                                 std::int64_t step, bool lazy_noise, const NoiseWidths& widths,
                                 double e, AcceptanceBound& bound, BatchedRng& rng,
                                 CandidateKernel kernel) {
#ifdef GRANULAR_AVX512_CANDIDATES
  if (kernel == CandidateKernel::kAvx512)
    return collide_ihs_avx512(gas, chunk, step, lazy_noise, widths, e, bound, rng);
#endif
#ifdef GRANULAR_AVX2_CANDIDATES
  if (kernel == CandidateKernel::kAvx2)
    return collide_ihs_avx2(gas, chunk, step, lazy_noise, widths, e, bound, rng);
#endif
  (void)kernel;
  StepCollisions out;
  candidate_loop(gas, chunk, 0, chunk.count, step, lazy_noise, widths, bound, out,
                 ihs_collider(e, rng));
  return out;
}

}  // namespace granular::kinetic
