// ARS-4x32-7's rounds on VAES, four 128-bit blocks per AVX-512 register: the one vector form of
// ars4x32_7_software (ars_software.hpp), shared by the DSMC's random_blocks and the MD's
// kick_lanes. Include only where the target has VAES and AVX-512.
#pragma once

#include <immintrin.h>

#include <cstddef>
#include <cstdint>

#include "ars_software.hpp"

namespace granular {

// Replaces each counter block in `v` by its ARS-4x32-7 block under `key`. The registers' rounds
// interleave: an AES round has a latency of about four cycles, so eight independent registers
// keep the unit busy.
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

}  // namespace granular
