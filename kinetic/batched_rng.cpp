#include "batched_rng.hpp"

#include <cmath>

#if defined(__AVX512F__) && defined(__AVX512DQ__)
#include <immintrin.h>
// GCC 12.2 warns of its own _mm512_undefined_* placeholders where these intrinsics are inlined
// (GCC PR 105593, a false positive). The warnings are judged at the call sites, so they are off for
// this file's AVX-512 code, which has no uninitialised values of its own.
#pragma GCC diagnostic ignored "-Wuninitialized"
#pragma GCC diagnostic ignored "-Wmaybe-uninitialized"
#define GRANULAR_AVX512_RNG 1
// glibc's libmvec (part of libc6; libm.so pulls it in as needed): the 16-lane logf gcc calls
// under -ffast-math, called directly so that the rest of this file keeps IEEE semantics. Its
// error is within 4 ulp.
extern "C" __m512 _ZGVeN16v_logf(__m512);
#endif

namespace granular {
namespace {

// Philox4x32 constants (Salmon et al. 2011), as in Random123.
constexpr std::uint32_t kMultiplier0 = 0xD2511F53u, kMultiplier1 = 0xCD9E8D57u;
constexpr std::uint32_t kWeyl0 = 0x9E3779B9u, kWeyl1 = 0xBB67AE85u;

std::uint32_t stream_word(Stream s) {
  return static_cast<std::uint32_t>(s);
}

}  // namespace

#ifdef GRANULAR_AVX512_RNG
void philox_lanes(std::uint32_t key0, std::uint32_t key1, PhiloxLanes& lanes) {
  // One 32-bit word per 64-bit lane, so that _mm512_mul_epu32 gives the full 64-bit products.
  // The ten rounds are a serial chain of multiplies; kGroups independent chains interleaved keep
  // the multiplier busy (one chain alone runs at a third of its throughput). Each word lives in
  // its lane's low half, and the high half is left as it falls: the multiply reads only the low
  // halves, the xors are bitwise, and the final narrowing keeps the low halves, so masking the
  // products' low words (a quarter of a round's operations) would change no bit.
  constexpr std::size_t kGroups = kPhiloxLanes / 8;
  const __m512i m0 = _mm512_set1_epi64(kMultiplier0), m1 = _mm512_set1_epi64(kMultiplier1);
  __m512i c[4][kGroups];
  for (int k = 0; k < 4; ++k)
    for (std::size_t g = 0; g < kGroups; ++g)
      c[k][g] = _mm512_cvtepu32_epi64(
          _mm256_load_si256(reinterpret_cast<const __m256i*>(&lanes.word[k][8 * g])));
  for (int round = 0; round < 10; ++round) {
    const __m512i k0 = _mm512_set1_epi64(key0), k1 = _mm512_set1_epi64(key1);
    for (std::size_t g = 0; g < kGroups; ++g) {
      const __m512i p0 = _mm512_mul_epu32(c[0][g], m0), p1 = _mm512_mul_epu32(c[2][g], m1);
      const __m512i n0 = _mm512_xor_si512(_mm512_xor_si512(_mm512_srli_epi64(p1, 32), c[1][g]), k0);
      const __m512i n2 = _mm512_xor_si512(_mm512_xor_si512(_mm512_srli_epi64(p0, 32), c[3][g]), k1);
      c[1][g] = p1;
      c[3][g] = p0;
      c[0][g] = n0;
      c[2][g] = n2;
    }
    key0 += kWeyl0;
    key1 += kWeyl1;
  }
  for (int k = 0; k < 4; ++k)
    for (std::size_t g = 0; g < kGroups; ++g)
      _mm256_store_si256(reinterpret_cast<__m256i*>(&lanes.word[k][8 * g]),
                         _mm512_cvtepi64_epi32(c[k][g]));
}
#else
void philox_lanes(std::uint32_t key0, std::uint32_t key1, PhiloxLanes& lanes) {
  const r123::Philox4x32::key_type key = {{key0, key1}};
  for (std::size_t l = 0; l < kPhiloxLanes; ++l) {
    const r123::Philox4x32::ctr_type in = {
        {lanes.word[0][l], lanes.word[1][l], lanes.word[2][l], lanes.word[3][l]}};
    const auto out = r123::Philox4x32{}(in, key);
    for (int k = 0; k < 4; ++k) lanes.word[k][l] = out.v[k];
  }
}
#endif

void kick_lanes(std::uint64_t seed, std::uint64_t step, const std::int32_t* tags,
                PhiloxLanes& out) {
  for (std::size_t l = 0; l < kPhiloxLanes; ++l) {
    const auto counter = kick_counter(step, static_cast<std::uint64_t>(tags[l]));
    for (int k = 0; k < 4; ++k) out.word[k][l] = counter.v[k];
  }
  const auto key = kick_key(seed);
  philox_lanes(key.v[0], key.v[1], out);
}

BatchedRng::BatchedRng(std::uint64_t seed, Stream stream)
    : key_{static_cast<std::uint32_t>(seed), static_cast<std::uint32_t>(seed >> 32),
           stream_word(stream)} {}

namespace {

// The block kinds of one stream (the counter's third word).
enum Kind : std::uint32_t { kWordBlocks = 0, kNormalBlocks = 1, kDiscBlocks = 2 };

// One refill's disc tries: kTries points (x, y) in [-1, 1)^2 from 32-bit words, try t taking x
// from word 16 (t / 8) + t % 8 and y from the word eight after it (groups of eight tries, one
// AVX-512 register each).
struct DiscTries {
  alignas(64) std::array<std::uint32_t, 2 * BatchedRng::kTries> word;
};
void draw_tries(const BlockStream& key, Kind kind, std::uint64_t refill, DiscTries& tries) {
  constexpr std::size_t kCalls = 2 * BatchedRng::kTries / (4 * kBlocksPerCall);
  for (std::size_t c = 0; c < kCalls; ++c)
    random_blocks(key, kind, (refill * kCalls + c) * kBlocksPerCall,
                  tries.word.data() + 4 * kBlocksPerCall * c);
}
constexpr float kCoordinate = 0x1.0p-31f;  // int32 -> [-1, 1), exact in single precision

}  // namespace

void BatchedRng::refill_normals() {
  normals_end_ = polar_normals(normals_.data());
  next_normal_ = 0;
}

void BatchedRng::refill_words() {
  constexpr std::size_t kCalls = 2 * kWords / (4 * kBlocksPerCall);
  alignas(64) std::array<std::uint32_t, 4 * kBlocksPerCall> block;
  for (std::size_t c = 0; c < kCalls; ++c) {
    random_blocks(key_, kWordBlocks, (word_refills_ * kCalls + c) * kBlocksPerCall, block.data());
    for (std::size_t w = 0; w < 2 * kBlocksPerCall; ++w)
      words_[2 * kBlocksPerCall * c + w] =
          static_cast<std::uint64_t>(block[2 * w]) << 32 | block[2 * w + 1];
  }
  ++word_refills_;
  next_word_ = 0;
}

#ifdef GRANULAR_AVX512_RNG
namespace {
// The sixteen tries of group g in single precision: x from words 32 g to 32 g + 15, y from the
// sixteen after them; s = fma(x, x, y y), accepted where 0 < s < 1.
struct PolarTries {
  __m512 x, y, s;
  __mmask16 inside;
};
PolarTries polar_tries(const DiscTries& tries, std::size_t g) {
  const auto* w = reinterpret_cast<const __m512i*>(tries.word.data() + 32 * g);
  const __m512 scale = _mm512_set1_ps(kCoordinate);
  PolarTries t;
  t.x = _mm512_mul_ps(_mm512_cvtepi32_ps(_mm512_load_si512(w)), scale);
  t.y = _mm512_mul_ps(_mm512_cvtepi32_ps(_mm512_load_si512(w + 1)), scale);
  t.s = _mm512_fmadd_ps(t.x, t.x, _mm512_mul_ps(t.y, t.y));
  t.inside = _mm512_cmp_ps_mask(t.s, _mm512_set1_ps(1.0f), _CMP_LT_OQ) &
             _mm512_cmp_ps_mask(t.s, _mm512_setzero_ps(), _CMP_GT_OQ);
  return t;
}

// sqrt(-2 ln s / s) by one Newton iteration on each of the 14-bit estimates of 1/s and
// 1/sqrt(q), which gives single precision; unlike a division and a square root, one after the
// other, they pipeline.
__m512 polar_factor(__m512 s, __m512 log_s) {
  __m512 inv = _mm512_rcp14_ps(s);
  inv = _mm512_fmadd_ps(inv, _mm512_fnmadd_ps(s, inv, _mm512_set1_ps(1.0f)), inv);
  const __m512 q = _mm512_mul_ps(_mm512_mul_ps(_mm512_set1_ps(-2.0f), log_s), inv);
  __m512 r = _mm512_rsqrt14_ps(q);  // r <- r (3 - q r^2) / 2
  r = _mm512_mul_ps(_mm512_mul_ps(_mm512_set1_ps(0.5f), r),
                    _mm512_fnmadd_ps(_mm512_mul_ps(q, r), r, _mm512_set1_ps(3.0f)));
  return _mm512_mul_ps(q, r);
}

// The accepted lanes of sixteen floats, packed and widened to doubles in two whole registers
// (a compress straight to memory is microcoded on AMD's Zen 4 and several times slower). Group
// g writes at most to index 32 (g + 1) of the normals and 16 (g + 1) of the discs.
void store_compressed(double* out, __mmask16 keep, __m512 v) {
  const __m512 packed = _mm512_maskz_compress_ps(keep, v);
  _mm512_storeu_pd(out, _mm512_cvtps_pd(_mm512_castps512_ps256(packed)));
  _mm512_storeu_pd(out + 8, _mm512_cvtps_pd(_mm512_extractf32x8_ps(packed, 1)));
}
}  // namespace

std::size_t BatchedRng::polar_normals(double* out) {
  DiscTries tries;
  draw_tries(key_, kNormalBlocks, normal_refills_++, tries);
  // The logarithms first: with the library calls out of the second loop, its groups are
  // straight-line code that the core overlaps.
  constexpr std::size_t kGroups = kTries / 16;
  alignas(64) std::array<float, kTries> log_s;
  for (std::size_t g = 0; g < kGroups; ++g)
    _mm512_store_ps(&log_s[16 * g], _ZGVeN16v_logf(polar_tries(tries, g).s));
  std::size_t n = 0;
  for (std::size_t g = 0; g < kGroups; ++g) {
    const PolarTries t = polar_tries(tries, g);
    const __m512 f = polar_factor(t.s, _mm512_load_ps(&log_s[16 * g]));
    const auto accepted = static_cast<std::size_t>(__builtin_popcount(t.inside));
    store_compressed(out + n, t.inside, _mm512_mul_ps(t.x, f));
    store_compressed(out + n + accepted, t.inside, _mm512_mul_ps(t.y, f));
    n += 2 * accepted;
  }
  return n;
}

namespace {
// A group's accepted points, appended at x, y; returns how many.
std::size_t append_inside(const PolarTries& t, double* x, double* y) {
  store_compressed(x, t.inside, t.x);
  store_compressed(y, t.inside, t.y);
  return static_cast<std::size_t>(__builtin_popcount(t.inside));
}

// s and root of the points [0, n) from their coordinates, as disc_radii below, eight at a time
// (the arrays are readable to the next multiple of eight).
void disc_radii(const double* x, const double* y, double* s, double* root, std::size_t n) {
  for (std::size_t k = 0; k < n; k += 8) {
    const __m512d px = _mm512_load_pd(x + k), py = _mm512_load_pd(y + k);
    const __m512d sk = _mm512_fmadd_pd(px, px, _mm512_mul_pd(py, py));
    const __m512d rest = _mm512_max_pd(_mm512_sub_pd(_mm512_set1_pd(1.0), sk), _mm512_setzero_pd());
    _mm512_store_pd(s + k, sk);
    _mm512_store_pd(root + k, _mm512_mul_pd(_mm512_set1_pd(2.0), _mm512_sqrt_pd(rest)));
  }
}
}  // namespace
#else
namespace {
// The scalar form of the same tries, in the same order and with the same rounding.
struct PolarTries {
  std::array<float, 16> x, y, s;
  std::array<bool, 16> inside;
};
PolarTries polar_tries(const DiscTries& tries, std::size_t g) {
  PolarTries t;
  for (std::size_t l = 0; l < 16; ++l) {
    t.x[l] = static_cast<float>(static_cast<std::int32_t>(tries.word[32 * g + l])) * kCoordinate;
    t.y[l] =
        static_cast<float>(static_cast<std::int32_t>(tries.word[32 * g + 16 + l])) * kCoordinate;
    t.s[l] = std::fma(t.x[l], t.x[l], t.y[l] * t.y[l]);
    t.inside[l] = t.s[l] < 1.0f && t.s[l] > 0.0f;
  }
  return t;
}
}  // namespace

std::size_t BatchedRng::polar_normals(double* out) {
  DiscTries tries;
  draw_tries(key_, kNormalBlocks, normal_refills_++, tries);
  std::size_t n = 0;
  for (std::size_t g = 0; g < kTries / 16; ++g) {
    const PolarTries t = polar_tries(tries, g);
    std::array<float, 16> f;
    for (std::size_t l = 0; l < 16; ++l)
      f[l] = t.inside[l] ? std::sqrt(-2.0f * std::log(t.s[l]) / t.s[l]) : 0.0f;
    for (std::size_t l = 0; l < 16; ++l)
      if (t.inside[l]) out[n++] = t.x[l] * f[l];
    for (std::size_t l = 0; l < 16; ++l)
      if (t.inside[l]) out[n++] = t.y[l] * f[l];
  }
  return n;
}

namespace {
std::size_t append_inside(const PolarTries& t, double* x, double* y) {
  std::size_t n = 0;
  for (std::size_t l = 0; l < 16; ++l)
    if (t.inside[l]) x[n] = t.x[l], y[n] = t.y[l], ++n;
  return n;
}

// s = x^2 + y^2 in double precision from the single-precision coordinates, and
// root = 2 sqrt(1 - s), held at 0 where s rounds to 1 (the float test s < 1 admits that).
void disc_radii(const double* x, const double* y, double* s, double* root, std::size_t n) {
  for (std::size_t k = 0; k < n; ++k) {
    s[k] = std::fma(x[k], x[k], y[k] * y[k]);
    root[k] = 2.0 * std::sqrt(std::max(1.0 - s[k], 0.0));
  }
}
}  // namespace
#endif

void BatchedRng::refill_discs() {
  DiscTries tries;
  draw_tries(key_, kDiscBlocks, disc_refills_++, tries);
  std::size_t n = 0;
  for (std::size_t g = 0; g < kTries / 16; ++g)
    n += append_inside(polar_tries(tries, g), &disc_x_[n], &disc_y_[n]);
  disc_radii(disc_x_.data(), disc_y_.data(), disc_s_.data(), disc_root_.data(), n);
  next_disc_ = 0;
  discs_end_ = n;
}

}  // namespace granular
