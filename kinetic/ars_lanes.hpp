// ARS-4x32-7's rounds on many blocks at once, the vector forms of ars4x32_7_software
// (ars_software.hpp) shared by the DSMC's random_blocks and the MD's kick_lanes: on VAES, four
// 128-bit blocks per AVX-512 register or two per AVX2 register; on AES-NI, one block per
// register, the registers' rounds interleaved. Include only where the target has AES-NI.
#pragma once

#include <immintrin.h>

#include <cstddef>
#include <cstdint>

#include "ars_software.hpp"

namespace granular {

// An AES round, the last round and the 64-bit lanes' add on each register width.
inline __m128i aes_round(__m128i v, __m128i key) {
  return _mm_aesenc_si128(v, key);
}
inline __m128i aes_last_round(__m128i v, __m128i key) {
  return _mm_aesenclast_si128(v, key);
}
inline __m128i add_halves(__m128i a, __m128i b) {
  return _mm_add_epi64(a, b);
}
#if defined(__VAES__) && defined(__AVX2__)
inline __m256i aes_round(__m256i v, __m256i key) {
  return _mm256_aesenc_epi128(v, key);
}
inline __m256i aes_last_round(__m256i v, __m256i key) {
  return _mm256_aesenclast_epi128(v, key);
}
inline __m256i add_halves(__m256i a, __m256i b) {
  return _mm256_add_epi64(a, b);
}
#endif
#if defined(__VAES__) && defined(__AVX512F__)
inline __m512i aes_round(__m512i v, __m512i key) {
  return _mm512_aesenc_epi128(v, key);
}
inline __m512i aes_last_round(__m512i v, __m512i key) {
  return _mm512_aesenclast_epi128(v, key);
}
inline __m512i add_halves(__m512i a, __m512i b) {
  return _mm512_add_epi64(a, b);
}
#endif

// Replaces each counter block in `v` by its ARS-4x32-7 block: `round_key` and `weyl` hold the
// key and the Weyl step in every 128-bit lane. The registers' rounds interleave: an AES round
// has a latency of about four cycles, so eight independent registers keep the unit busy (one
// block at a time on AES-NI, seven dependent rounds, had left it idle most of the time: half of
// a heated step's time on a CPU with AES-NI and AVX2 but no AVX-512). The key steps by the Weyl
// constant in each 64-bit half, as in Random123's ARS (add_halves: the intrinsics' unsigned
// add; GCC's + on these signed vector types would overflow).
template <class Register, std::size_t kRegisters>
inline void ars4x32_7_rounds(Register (&v)[kRegisters], Register round_key, Register weyl) {
  auto step = [&] { round_key = add_halves(round_key, weyl); };
  for (auto& r : v) r ^= round_key;
  for (int round = 1; round < 7; ++round) {
    step();
    for (auto& r : v) r = aes_round(r, round_key);
  }
  step();
  for (auto& r : v) r = aes_last_round(r, round_key);
}

// The key's and the Weyl step's 64-bit halves.
inline long long key_low(const Block128& key) {
  return static_cast<long long>(static_cast<std::uint64_t>(key[1]) << 32 | key[0]);
}
inline long long key_high(const Block128& key) {
  return static_cast<long long>(static_cast<std::uint64_t>(key[3]) << 32 | key[2]);
}
inline constexpr auto kWeylLow = static_cast<long long>(kArsWeylLow);
inline constexpr auto kWeylHigh = static_cast<long long>(kArsWeylHigh);

// One block per register (AES-NI).
template <std::size_t kRegisters>
inline void ars4x32_7_aesni(__m128i (&v)[kRegisters], const Block128& key) {
  ars4x32_7_rounds(v, _mm_set_epi64x(key_high(key), key_low(key)),
                   _mm_set_epi64x(kWeylHigh, kWeylLow));
}

#if defined(__VAES__) && defined(__AVX2__)
// Two blocks per register (VAES on AVX2, such as AMD's Zen 3).
template <std::size_t kRegisters>
inline void ars4x32_7_vaes256(__m256i (&v)[kRegisters], const Block128& key) {
  ars4x32_7_rounds(v, _mm256_set_epi64x(key_high(key), key_low(key), key_high(key), key_low(key)),
                   _mm256_set_epi64x(kWeylHigh, kWeylLow, kWeylHigh, kWeylLow));
}
#endif

#if defined(__VAES__) && defined(__AVX512F__)
// Four blocks per register (VAES on AVX-512; set4 repeats a 256-bit pattern twice).
template <std::size_t kRegisters>
inline void ars4x32_7_vaes(__m512i (&v)[kRegisters], const Block128& key) {
  ars4x32_7_rounds(v, _mm512_set4_epi64(key_high(key), key_low(key), key_high(key), key_low(key)),
                   _mm512_set4_epi64(kWeylHigh, kWeylLow, kWeylHigh, kWeylLow));
}
#endif

}  // namespace granular
