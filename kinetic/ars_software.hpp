// ARS-4x32-7 (Salmon et al. 2011, Random123's ars.h) in portable C++: the AES round written out
// byte by byte. It is the reference the AES-NI and VAES paths are tested against, and the path of
// a target without AES, so that every build draws the same bits. It is about fifty times slower
// than one AES instruction per round, which only such a target pays.
#pragma once

#include <array>
#include <cstdint>

namespace granular {

// 128 bits as four words; word 0 holds bytes 0 to 3, least significant first.
using Block128 = std::array<std::uint32_t, 4>;

// ARS's 128-bit Weyl step of the key, in two 64-bit halves (Random123's ars.h).
inline constexpr std::uint64_t kArsWeylLow = 0x9E3779B97F4A7C15ull;
inline constexpr std::uint64_t kArsWeylHigh = 0xBB67AE8584CAA73Bull;

namespace ars_detail {

constexpr std::uint8_t times_x(std::uint8_t a) {  // a * x in GF(2^8) mod x^8 + x^4 + x^3 + x + 1
  return static_cast<std::uint8_t>((a << 1) ^ ((a & 0x80u) ? 0x1bu : 0u));
}
// FIPS-197's S-box: the inverse in GF(2^8) (0 to 0), through powers of the generator x + 1,
// then the affine map.
constexpr std::array<std::uint8_t, 256> make_sbox() {
  std::array<std::uint8_t, 256> power{}, log{};
  std::uint8_t g = 1;
  for (int k = 0; k < 255; ++k) {
    power[k] = g, log[g] = static_cast<std::uint8_t>(k);
    g = static_cast<std::uint8_t>(g ^ times_x(g));  // g * (x + 1)
  }
  std::array<std::uint8_t, 256> box{};
  for (int v = 0; v < 256; ++v) {
    const int inverse = v == 0 ? 0 : power[(255 - log[v]) % 255];
    int out = 0x63;
    for (int bit = 0; bit < 8; ++bit) {
      const int parity = (inverse >> bit) ^ (inverse >> ((bit + 4) % 8)) ^
                         (inverse >> ((bit + 5) % 8)) ^ (inverse >> ((bit + 6) % 8)) ^
                         (inverse >> ((bit + 7) % 8));
      out ^= (parity & 1) << bit;
    }
    box[v] = static_cast<std::uint8_t>(out);
  }
  return box;
}
inline constexpr std::array<std::uint8_t, 256> kSbox = make_sbox();

using State = std::array<std::uint8_t, 16>;  // byte r + 4 c: row r of column c, as AES-NI holds it

constexpr State to_bytes(const Block128& b) {
  State s{};
  for (int i = 0; i < 16; ++i) s[i] = static_cast<std::uint8_t>(b[i / 4] >> (8 * (i % 4)));
  return s;
}
constexpr Block128 to_words(const State& s) {
  Block128 b{};
  for (int i = 0; i < 16; ++i) b[i / 4] |= static_cast<std::uint32_t>(s[i]) << (8 * (i % 4));
  return b;
}

}  // namespace ars_detail

// One AES encryption round, as AESENC (kMixColumns) or AESENCLAST computes it: SubBytes,
// ShiftRows, MixColumns unless last, then the round key xored in.
template <bool kMixColumns>
constexpr Block128 aes_round(const Block128& in, const Block128& round_key) {
  using namespace ars_detail;
  const State s = to_bytes(in);
  State shifted{};
  for (int c = 0; c < 4; ++c)
    for (int r = 0; r < 4; ++r) shifted[r + 4 * c] = kSbox[s[r + 4 * ((c + r) % 4)]];
  State out = shifted;
  if constexpr (kMixColumns)
    for (int c = 0; c < 4; ++c) {
      const std::uint8_t* a = &shifted[4 * c];
      const std::uint8_t all = a[0] ^ a[1] ^ a[2] ^ a[3];
      // b_r = 2 a_r + 3 a_{r+1} + a_{r+2} + a_{r+3} = a_r + all + 2 (a_r + a_{r+1})
      for (int r = 0; r < 4; ++r)
        out[r + 4 * c] = static_cast<std::uint8_t>(a[r] ^ all ^ times_x(a[r] ^ a[(r + 1) % 4]));
    }
  Block128 result = to_words(out);
  for (int w = 0; w < 4; ++w) result[w] ^= round_key[w];
  return result;
}

// ARS-4x32-7 of `counter` under `key`: the counter xored with the key, six AES rounds and a last
// one, the key stepped before each by the 128-bit Weyl constant in two 64-bit halves.
constexpr Block128 ars4x32_7_software(const Block128& counter, const Block128& key) {
  std::uint64_t key_low = static_cast<std::uint64_t>(key[1]) << 32 | key[0];
  std::uint64_t key_high = static_cast<std::uint64_t>(key[3]) << 32 | key[2];
  const auto round_key = [&] {
    key_low += kArsWeylLow, key_high += kArsWeylHigh;
    return Block128{static_cast<std::uint32_t>(key_low), static_cast<std::uint32_t>(key_low >> 32),
                    static_cast<std::uint32_t>(key_high),
                    static_cast<std::uint32_t>(key_high >> 32)};
  };
  Block128 v{};
  for (int w = 0; w < 4; ++w) v[w] = counter[w] ^ key[w];
  for (int round = 1; round < 7; ++round) v = aes_round<true>(v, round_key());
  return aes_round<false>(v, round_key());
}

}  // namespace granular
