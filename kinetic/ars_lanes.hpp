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

// Replaces each counter block in `v` by its ARS-4x32-7 block under `key`. The registers' rounds
// interleave: an AES round has a latency of about four cycles, so eight independent registers
// keep the unit busy.
#if defined(__VAES__) && defined(__AVX512F__)
template <std::size_t kRegisters>
inline void ars4x32_7_vaes(__m512i (&v)[kRegisters], const Block128& key) {
  const auto key_low = static_cast<long long>(static_cast<std::uint64_t>(key[1]) << 32 | key[0]);
  const auto key_high = static_cast<long long>(static_cast<std::uint64_t>(key[3]) << 32 | key[2]);
  const auto weyl_low = static_cast<long long>(kArsWeylLow);
  const auto weyl_high = static_cast<long long>(kArsWeylHigh);
  // The 128-bit key and Weyl step in every lane (set4 repeats a 256-bit pattern twice).
  const __m512i weyl = _mm512_set4_epi64(weyl_high, weyl_low, weyl_high, weyl_low);
  __m512i round_key = _mm512_set4_epi64(key_high, key_low, key_high, key_low);
  for (auto& r : v) r = _mm512_xor_si512(r, round_key);
  for (int round = 1; round < 7; ++round) {
    round_key = _mm512_add_epi64(round_key, weyl);
    for (auto& r : v) r = _mm512_aesenc_epi128(r, round_key);
  }
  round_key = _mm512_add_epi64(round_key, weyl);
  for (auto& r : v) r = _mm512_aesenclast_epi128(r, round_key);
}
#endif

#if defined(__VAES__) && defined(__AVX2__)
// The same rounds on 256-bit VAES (CPUs with VAES but not AVX-512, such as AMD's Zen 3), two
// blocks per register.
template <std::size_t kRegisters>
inline void ars4x32_7_vaes256(__m256i (&v)[kRegisters], const Block128& key) {
  const auto key_low = static_cast<long long>(static_cast<std::uint64_t>(key[1]) << 32 | key[0]);
  const auto key_high = static_cast<long long>(static_cast<std::uint64_t>(key[3]) << 32 | key[2]);
  const __m256i weyl =
      _mm256_set_epi64x(static_cast<long long>(kArsWeylHigh), static_cast<long long>(kArsWeylLow),
                        static_cast<long long>(kArsWeylHigh), static_cast<long long>(kArsWeylLow));
  __m256i round_key = _mm256_set_epi64x(key_high, key_low, key_high, key_low);
  for (auto& r : v) r = _mm256_xor_si256(r, round_key);
  for (int round = 1; round < 7; ++round) {
    round_key = _mm256_add_epi64(round_key, weyl);
    for (auto& r : v) r = _mm256_aesenc_epi128(r, round_key);
  }
  round_key = _mm256_add_epi64(round_key, weyl);
  for (auto& r : v) r = _mm256_aesenclast_epi128(r, round_key);
}
#endif

// The same rounds on AES-NI, one block per register, as Random123's ARS4x32 runs them on one
// block. A block's seven rounds are a chain of dependent instructions (about four cycles
// each), so one block at a time left the AES unit idle most of the time; kRegisters
// independent chains keep it busy (the white-noise pass on one block at a time spent half of a
// heated step's time in its rounds, on a CPU with AES-NI and AVX2 but no AVX-512).
template <std::size_t kRegisters>
inline void ars4x32_7_aesni(__m128i (&v)[kRegisters], const Block128& key) {
  const __m128i weyl =
      _mm_set_epi64x(static_cast<long long>(kArsWeylHigh), static_cast<long long>(kArsWeylLow));
  __m128i round_key = _mm_set_epi32(static_cast<int>(key[3]), static_cast<int>(key[2]),
                                    static_cast<int>(key[1]), static_cast<int>(key[0]));
  for (auto& r : v) r = _mm_xor_si128(r, round_key);
  for (int round = 1; round < 7; ++round) {
    round_key = _mm_add_epi64(round_key, weyl);
    for (auto& r : v) r = _mm_aesenc_si128(r, round_key);
  }
  round_key = _mm_add_epi64(round_key, weyl);
  for (auto& r : v) r = _mm_aesenclast_si128(r, round_key);
}

}  // namespace granular
