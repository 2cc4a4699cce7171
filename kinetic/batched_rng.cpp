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
#endif
#if defined(__AES__)
#include "ars_lanes.hpp"
#endif
#if !defined(GRANULAR_AVX512_RNG) && defined(__AVX2__) && defined(__FMA__)
#include <immintrin.h>
// glibc's libmvec: the 8-lane AVX2 logf (within 4 ulp).
extern "C" __m256 _ZGVdN8v_logf(__m256);
#endif
#if defined(GRANULAR_AVX512_RNG)
// glibc's libmvec (part of libc6; libm.so pulls it in as needed): the 16-lane logf gcc calls
// under -ffast-math, called directly so that the rest of this file keeps IEEE semantics. Its
// error is within 4 ulp.
extern "C" __m512 _ZGVeN16v_logf(__m512);
#endif

namespace granular {
namespace {

std::uint32_t stream_word(Stream s) {
  return static_cast<std::uint32_t>(s);
}

}  // namespace

#if defined(GRANULAR_AVX512_RNG) && defined(__VAES__)
void kick_lanes(std::uint64_t seed, std::uint64_t step, const std::int32_t* tags, KickLanes& out) {
  // Eight particles per pair of registers, four blocks in each: the even particles' counters in
  // one, the odd ones' in the other (unpacking the step against the tags), and one two-source
  // permute per output register puts the words back in particle order.
  constexpr std::size_t kGroups = kKickLanes / 8;
  const __m512i steps = _mm512_set1_epi64(static_cast<long long>(step));
  __m512i v[2 * kGroups];
  for (std::size_t g = 0; g < kGroups; ++g) {
    // kick_counter's tag words: the tag widened as static_cast<std::uint64_t> widens an int32.
    const __m512i wide_tags =
        _mm512_cvtepi32_epi64(_mm256_loadu_si256(reinterpret_cast<const __m256i*>(tags + 8 * g)));
    v[2 * g] = _mm512_unpacklo_epi64(steps, wide_tags);
    v[2 * g + 1] = _mm512_unpackhi_epi64(steps, wide_tags);
  }
  ars4x32_7_vaes(v, kick_key(seed));
  // Word w of particle p sits at 4 (p / 2) + w of the even register (p even) or of the odd one
  // (index 16 on): words 0 and 1 of particles 0 to 7 into one register, words 2 and 3 into
  // another.
  const __m512i words01 =
      _mm512_setr_epi32(0, 16, 4, 20, 8, 24, 12, 28, 1, 17, 5, 21, 9, 25, 13, 29);
  const __m512i words2x =
      _mm512_setr_epi32(2, 18, 6, 22, 10, 26, 14, 30, 3, 19, 7, 23, 11, 27, 15, 31);
  for (std::size_t g = 0; g < kGroups; ++g) {
    const __m512i w01 = _mm512_permutex2var_epi32(v[2 * g], words01, v[2 * g + 1]);
    const __m512i w2 = _mm512_permutex2var_epi32(v[2 * g], words2x, v[2 * g + 1]);
    _mm256_store_si256(reinterpret_cast<__m256i*>(&out.word[0][8 * g]),
                       _mm512_castsi512_si256(w01));
    _mm256_store_si256(reinterpret_cast<__m256i*>(&out.word[1][8 * g]),
                       _mm512_extracti64x4_epi64(w01, 1));
    _mm256_store_si256(reinterpret_cast<__m256i*>(&out.word[2][8 * g]), _mm512_castsi512_si256(w2));
  }
}
#elif defined(__VAES__) && defined(__AVX2__)
void kick_lanes(std::uint64_t seed, std::uint64_t step, const std::int32_t* tags, KickLanes& out) {
  // Four particles per pair of registers: particles 0 and 2 in one (an in-lane unpack of the
  // step against the tags), 1 and 3 in the other; two unpacks and two permutes after the rounds
  // put the words in particle order. Sixteen blocks in flight.
  constexpr std::size_t kGroups = 4;
  const __m256i steps = _mm256_set1_epi64x(static_cast<long long>(step));
  const Block128 key = kick_key(seed);
  for (std::size_t first = 0; first < kKickLanes; first += 4 * kGroups) {
    __m256i v[2 * kGroups];
    for (std::size_t g = 0; g < kGroups; ++g) {
      // kick_counter's tag words: the tag widened as static_cast<std::uint64_t> widens an int32.
      const __m256i wide_tags = _mm256_cvtepi32_epi64(
          _mm_loadu_si128(reinterpret_cast<const __m128i*>(tags + first + 4 * g)));
      v[2 * g] = _mm256_unpacklo_epi64(steps, wide_tags);
      v[2 * g + 1] = _mm256_unpackhi_epi64(steps, wide_tags);
    }
    ars4x32_7_vaes256(v, key);
    for (std::size_t g = 0; g < kGroups; ++g) {
      // Per 128-bit lane: words 0 and 1 (low), 2 and 3 (high) of particles 0, 1 | 2, 3.
      const __m256i low = _mm256_unpacklo_epi32(v[2 * g], v[2 * g + 1]);
      const __m256i high = _mm256_unpackhi_epi32(v[2 * g], v[2 * g + 1]);
      const __m256i w01 = _mm256_permute4x64_epi64(low, 0xd8);  // word 0 of the four | word 1
      const __m256i w23 = _mm256_permute4x64_epi64(high, 0xd8);
      const std::size_t l = first + 4 * g;
      _mm_store_si128(reinterpret_cast<__m128i*>(&out.word[0][l]), _mm256_castsi256_si128(w01));
      _mm_store_si128(reinterpret_cast<__m128i*>(&out.word[1][l]),
                      _mm256_extracti128_si256(w01, 1));
      _mm_store_si128(reinterpret_cast<__m128i*>(&out.word[2][l]), _mm256_castsi256_si128(w23));
    }
  }
}
#elif defined(__AES__)
void kick_lanes(std::uint64_t seed, std::uint64_t step, const std::int32_t* tags, KickLanes& out) {
  // Eight blocks in flight, one per register; a 4x4 transpose of each four blocks then puts
  // their first three words in particle order.
  constexpr std::size_t kInFlight = 8;
  static_assert(kKickLanes % kInFlight == 0);
  const Block128 key = kick_key(seed);
  for (std::size_t g = 0; g < kKickLanes; g += kInFlight) {
    __m128i v[kInFlight];
    for (std::size_t b = 0; b < kInFlight; ++b) {
      const Block128 c = kick_counter(step, static_cast<std::uint64_t>(tags[g + b]));
      v[b] = _mm_set_epi32(static_cast<int>(c[3]), static_cast<int>(c[2]), static_cast<int>(c[1]),
                           static_cast<int>(c[0]));
    }
    ars4x32_7_aesni(v, key);
    for (std::size_t q = 0; q < kInFlight; q += 4) {
      __m128 w0 = _mm_castsi128_ps(v[q]), w1 = _mm_castsi128_ps(v[q + 1]);
      __m128 w2 = _mm_castsi128_ps(v[q + 2]), w3 = _mm_castsi128_ps(v[q + 3]);
      _MM_TRANSPOSE4_PS(w0, w1, w2, w3);  // w_k: word k of the four blocks
      _mm_store_ps(reinterpret_cast<float*>(&out.word[0][g + q]), w0);
      _mm_store_ps(reinterpret_cast<float*>(&out.word[1][g + q]), w1);
      _mm_store_ps(reinterpret_cast<float*>(&out.word[2][g + q]), w2);
    }
  }
}
#else
void kick_lanes(std::uint64_t seed, std::uint64_t step, const std::int32_t* tags, KickLanes& out) {
  for (std::size_t l = 0; l < kKickLanes; ++l) {
    const Block128 block = kick_block(seed, step, static_cast<std::uint64_t>(tags[l]));
    for (int k = 0; k < 3; ++k) out.word[k][l] = block[k];
  }
}
#endif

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

#if defined(__AVX2__) && defined(__FMA__)
// The AVX2 form: the tries' transform eight lanes at a time, with glibc's 8-lane logf (within 4
// ulp of std::log's float result) and IEEE division and square root, the scalar form's
// operations otherwise. The scalar form, one std::log at a time with its branches, took half a
// DSMC run's samples on a CPU with AVX2 but no AVX-512.
std::size_t BatchedRng::polar_normals(double* out) {
  DiscTries tries;
  draw_tries(key_, kNormalBlocks, normal_refills_++, tries);
  // The try's coordinates and s in eight lanes: half h of group g.
  auto coordinates = [&](std::size_t g, std::size_t h, __m256& x, __m256& y) {
    const __m256 scale = _mm256_set1_ps(kCoordinate);
    const auto* w = reinterpret_cast<const __m256i*>(tries.word.data() + 32 * g + 8 * h);
    x = _mm256_mul_ps(_mm256_cvtepi32_ps(_mm256_load_si256(w)), scale);
    y = _mm256_mul_ps(_mm256_cvtepi32_ps(_mm256_load_si256(w + 2)), scale);
    return _mm256_fmadd_ps(x, x, _mm256_mul_ps(y, y));
  };
  // The logarithms first: with the library calls out of the second loop, its groups are
  // straight-line code that the core overlaps.
  constexpr std::size_t kGroups = kTries / 16;
  alignas(32) std::array<float, kTries> log_s;
  for (std::size_t g = 0; g < kGroups; ++g)
    for (std::size_t h = 0; h < 2; ++h) {
      __m256 x, y;
      _mm256_store_ps(&log_s[16 * g + 8 * h], _ZGVdN8v_logf(coordinates(g, h, x, y)));
    }
  std::size_t n = 0;
  for (std::size_t g = 0; g < kGroups; ++g) {
    alignas(32) std::array<float, 16> nx, ny;
    unsigned inside = 0;
    for (std::size_t h = 0; h < 2; ++h) {
      __m256 x, y;
      const __m256 s = coordinates(g, h, x, y);
      const __m256 f = _mm256_sqrt_ps(_mm256_div_ps(
          _mm256_mul_ps(_mm256_set1_ps(-2.0f), _mm256_load_ps(&log_s[16 * g + 8 * h])), s));
      _mm256_store_ps(&nx[8 * h], _mm256_mul_ps(x, f));
      _mm256_store_ps(&ny[8 * h], _mm256_mul_ps(y, f));
      const __m256 accepted = _mm256_and_ps(_mm256_cmp_ps(s, _mm256_set1_ps(1.0f), _CMP_LT_OQ),
                                            _mm256_cmp_ps(s, _mm256_setzero_ps(), _CMP_GT_OQ));
      inside |= static_cast<unsigned>(_mm256_movemask_ps(accepted)) << (8 * h);
    }
    // Appended without branches: every lane is written, and only the accepted ones advance.
    for (std::size_t l = 0; l < 16; ++l) out[n] = nx[l], n += (inside >> l) & 1u;
    for (std::size_t l = 0; l < 16; ++l) out[n] = ny[l], n += (inside >> l) & 1u;
  }
  return n;
}
#else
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
#endif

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
