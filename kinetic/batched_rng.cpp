#include "batched_rng.hpp"

#include <cmath>
#include <numbers>

#if defined(__AVX512F__) && defined(__AVX512DQ__)
#include <immintrin.h>
// GCC 12.2 warns of its own _mm512_undefined_* placeholders where these intrinsics are inlined
// (GCC PR 105593, a false positive). The warning is judged at the call sites, so it is off for
// this file's AVX-512 code, which has no uninitialised values of its own.
#pragma GCC diagnostic ignored "-Wuninitialized"
#define GRANULAR_AVX512_RNG 1
// glibc's libmvec (part of libc6; libm.so pulls it in as needed): the 8-lane variants gcc calls
// under -ffast-math, called directly so that the rest of this file keeps IEEE semantics. Their
// error is within 4 ulp.
extern "C" __m512d _ZGVeN8v_log(__m512d);
extern "C" __m512d _ZGVeN8v_sin(__m512d);
extern "C" __m512d _ZGVeN8v_cos(__m512d);
#endif

namespace granular {
namespace {

// Philox4x32 constants (Salmon et al. 2011), as in Random123.
constexpr std::uint32_t kMultiplier0 = 0xD2511F53u, kMultiplier1 = 0xCD9E8D57u;
constexpr std::uint32_t kWeyl0 = 0x9E3779B9u, kWeyl1 = 0xBB67AE85u;

// The top 53 bits of the 64-bit word (hi, lo).
inline std::uint64_t top53(std::uint32_t hi, std::uint32_t lo) {
  return (static_cast<std::uint64_t>(hi) << 21) | (lo >> 11);
}

std::uint32_t stream_word(Stream s) {
  return static_cast<std::uint32_t>(s);
}

}  // namespace

#ifdef GRANULAR_AVX512_RNG
void philox_lanes(std::uint32_t key0, std::uint32_t key1, PhiloxLanes& lanes) {
  // One 32-bit word per 64-bit lane, so that _mm512_mul_epu32 gives the full 64-bit products.
  // The ten rounds are a serial chain of multiplies; kGroups independent chains interleaved keep
  // the multiplier busy (one chain alone runs at a third of its throughput).
  constexpr std::size_t kGroups = kPhiloxLanes / 8;
  const __m512i low = _mm512_set1_epi64(0xffffffffll);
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
      c[1][g] = _mm512_and_si512(p1, low);
      c[3][g] = _mm512_and_si512(p0, low);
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
    : key0_(static_cast<std::uint32_t>(seed)),
      key1_(static_cast<std::uint32_t>(seed >> 32)),
      stream_(stream_word(stream)) {}

namespace {
// Counters (block index low, high, kind, stream) for kPhiloxLanes consecutive blocks.
enum class Kind : std::uint32_t { kWords = 0, kNormals = 1 };
void set_counters(PhiloxLanes& lanes, std::uint64_t first, Kind kind, std::uint32_t stream) {
  for (std::size_t l = 0; l < kPhiloxLanes; ++l) {
    const std::uint64_t index = first + l;
    lanes.word[0][l] = static_cast<std::uint32_t>(index);
    lanes.word[1][l] = static_cast<std::uint32_t>(index >> 32);
    lanes.word[2][l] = static_cast<std::uint32_t>(kind);
    lanes.word[3][l] = stream;
  }
}
}  // namespace

void BatchedRng::refill_words() {
  PhiloxLanes lanes;
  // Each counter gives two 64-bit words.
  for (std::size_t out = 0; out < kBlock; out += 2 * kPhiloxLanes) {
    set_counters(lanes, word_blocks_, Kind::kWords, stream_);
    word_blocks_ += kPhiloxLanes;
    philox_lanes(key0_, key1_, lanes);
    for (std::size_t l = 0; l < kPhiloxLanes; ++l) {
      words_[out + 2 * l] = static_cast<std::uint64_t>(lanes.word[0][l]) << 32 | lanes.word[1][l];
      words_[out + 2 * l + 1] =
          static_cast<std::uint64_t>(lanes.word[2][l]) << 32 | lanes.word[3][l];
    }
  }
  next_word_ = 0;
}

void BatchedRng::refill_normals() {
  PhiloxLanes lanes;
  constexpr double kUnit = 0x1.0p-53;
  // Each counter gives one Box-Muller pair: u1 in (0, 1) from words 0-1, u2 in [0, 1) from 2-3;
  // lane l's pair lands at out + l and out + kPhiloxLanes + l.
  for (std::size_t out = 0; out < kBlock; out += 2 * kPhiloxLanes) {
    set_counters(lanes, normal_blocks_, Kind::kNormals, stream_);
    normal_blocks_ += kPhiloxLanes;
    philox_lanes(key0_, key1_, lanes);
    alignas(64) std::array<double, kPhiloxLanes> u1, u2;
    for (std::size_t l = 0; l < kPhiloxLanes; ++l) {
      u1[l] = (static_cast<double>(top53(lanes.word[0][l], lanes.word[1][l])) + 0.5) * kUnit;
      u2[l] = static_cast<double>(top53(lanes.word[2][l], lanes.word[3][l])) * kUnit;
    }
#ifdef GRANULAR_AVX512_RNG
    for (std::size_t g = 0; g < kPhiloxLanes; g += 8) {
      const __m512d radius =
          _mm512_sqrt_pd(_mm512_mul_pd(_mm512_set1_pd(-2.0), _ZGVeN8v_log(_mm512_load_pd(&u1[g]))));
      const __m512d angle =
          _mm512_mul_pd(_mm512_set1_pd(2.0 * std::numbers::pi), _mm512_load_pd(&u2[g]));
      _mm512_store_pd(&normals_[out + g], _mm512_mul_pd(radius, _ZGVeN8v_cos(angle)));
      _mm512_store_pd(&normals_[out + kPhiloxLanes + g],
                      _mm512_mul_pd(radius, _ZGVeN8v_sin(angle)));
    }
#else
    for (std::size_t l = 0; l < kPhiloxLanes; ++l) {
      const double radius = std::sqrt(-2.0 * std::log(u1[l]));
      const double angle = 2.0 * std::numbers::pi * u2[l];
      normals_[out + l] = radius * std::cos(angle);
      normals_[out + kPhiloxLanes + l] = radius * std::sin(angle);
    }
#endif
  }
  next_normal_ = 0;
}

}  // namespace granular
