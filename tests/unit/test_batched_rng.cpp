// The batched generators against Random123 and FIPS-197: the software AES round and ARS-4x32-7
// that every path must reproduce, the MD kicks' lanes, and the serial streams' blocks give the
// same bits on every build path (VAES, AES-NI or software), and the normals are standard normals.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <numbers>
#include <string>
#include <vector>

#include <Random123/ars.h>

#include "batched_rng.hpp"

namespace granular {
namespace {

Block128 from_hex(const char* hex) {  // FIPS-197's byte order: byte 0 first
  Block128 b{};
  for (int i = 0; i < 16; ++i) {
    unsigned byte = 0;
    std::sscanf(hex + 2 * i, "%2x", &byte);
    b[i / 4] |= byte << (8 * (i % 4));
  }
  return b;
}

// FIPS-197, Appendix B: the start of round 1 and its round key give the start of round 2.
TEST(BatchedRng, SoftwareAesRoundIsFips197) {
  static_assert(ars_detail::kSbox[0x00] == 0x63 && ars_detail::kSbox[0x53] == 0xed &&
                ars_detail::kSbox[0xff] == 0x16);
  EXPECT_EQ(aes_round<true>(from_hex("193de3bea0f4e22b9ac68d2ae9f84808"),
                            from_hex("a0fafe1788542cb123a339392a6c7605")),
            from_hex("a49c7ff2689f352b6b5bea43026a5049"));
}

// FIPS-197, Appendix B end to end: AES-128 of its plaintext under its key (the key expansion
// written here), nine full rounds and a last one.
TEST(BatchedRng, SoftwareAesCipherIsFips197) {
  std::array<std::uint8_t, 176> schedule{};  // eleven round keys, byte by byte
  const Block128 key = from_hex("2b7e151628aed2a6abf7158809cf4f3c");
  for (int i = 0; i < 16; ++i) schedule[i] = static_cast<std::uint8_t>(key[i / 4] >> (8 * (i % 4)));
  std::uint8_t rcon = 1;
  for (int i = 16; i < 176; i += 4) {
    std::array<std::uint8_t, 4> t = {schedule[i - 4], schedule[i - 3], schedule[i - 2],
                                     schedule[i - 1]};
    if (i % 16 == 0) {  // RotWord, SubWord, Rcon
      t = {static_cast<std::uint8_t>(ars_detail::kSbox[t[1]] ^ rcon), ars_detail::kSbox[t[2]],
           ars_detail::kSbox[t[3]], ars_detail::kSbox[t[0]]};
      rcon = ars_detail::times_x(rcon);
    }
    for (int b = 0; b < 4; ++b) schedule[i + b] = schedule[i - 16 + b] ^ t[b];
  }
  const auto round_key = [&](int r) {
    Block128 k{};
    for (int i = 0; i < 16; ++i) k[i / 4] |= std::uint32_t{schedule[16 * r + i]} << (8 * (i % 4));
    return k;
  };
  Block128 state = from_hex("3243f6a8885a308d313198a2e0370734");
  for (int w = 0; w < 4; ++w) state[w] ^= round_key(0)[w];
  for (int r = 1; r < 10; ++r) state = aes_round<true>(state, round_key(r));
  EXPECT_EQ(aes_round<false>(state, round_key(10)), from_hex("3925841d02dc09fbdc118597196a0b32"));
}

#if R123_USE_AES_NI
// The software rounds against Random123's ARS-4x32-7 on AES-NI, for random counters and keys;
// and ars4x32_7, whichever path this build takes, against both.
TEST(BatchedRng, SoftwareArsIsRandom123Ars) {
  SequentialRng source(5, Stream::kLatticeVacancies);
  const auto word = [&] { return static_cast<std::uint32_t>(source.bits()); };
  for (int trial = 0; trial < 2000; ++trial) {
    const Block128 counter = {word(), word(), word(), word()},
                   key = {word(), word(), word(), word()};
    const auto expected = r123::ARS4x32{}({{counter[0], counter[1], counter[2], counter[3]}},
                                          {{key[0], key[1], key[2], key[3]}});
    const Block128 software = ars4x32_7_software(counter, key), built = ars4x32_7(counter, key);
    for (int w = 0; w < 4; ++w) {
      ASSERT_EQ(software[w], expected.v[w]) << "trial " << trial;
      ASSERT_EQ(built[w], expected.v[w]) << "trial " << trial;
    }
  }
}
#endif

TEST(BatchedRng, KickLanesAreTheMdKicks) {
  std::array<std::int32_t, kKickLanes> tags;
  for (std::size_t l = 0; l < kKickLanes; ++l) tags[l] = static_cast<std::int32_t>(977 * l + 3);
  for (const std::uint64_t seed : {1ull, 0x123456789abcdefull})
    for (const std::uint64_t step : {0ull, 7ull, (1ull << 33) + 5}) {
      KickLanes out;
      kick_lanes(seed, step, tags.data(), out);
      for (std::size_t l = 0; l < kKickLanes; ++l) {
        const Block128 expected = ars4x32_7_software(
            kick_counter(step, static_cast<std::uint64_t>(tags[l])), kick_key(seed));
        ASSERT_EQ(kick_block(seed, step, static_cast<std::uint64_t>(tags[l])), expected);
        for (int k = 0; k < 3; ++k) ASSERT_EQ(out.word[k][l], expected[k]) << "lane " << l;
      }
    }
}

// The heating draws its kicks as centred_unit32(w), which must be to_unit32(w) - 0.5 to the bit
// (the trajectories' bits rest on it): at the ends and the middle of the range, where the sign
// flips, and on 2^20 words, one for each value of the top 20 bits.
TEST(BatchedRng, CentredUniformIsTheUniformLessAHalf) {
  for (const std::uint32_t w : {0u, 1u, 0x7fffffffu, 0x80000000u, 0x80000001u, 0xffffffffu})
    ASSERT_EQ(centred_unit32(w), to_unit32(w) - 0.5) << w;
  for (std::uint32_t k = 0; k < (1u << 20); ++k) {
    const std::uint32_t w =
        (k << 12) | ((k * 2654435761u) >> 20);  // every top 20 bits, low 12 mixed
    ASSERT_EQ(centred_unit32(w), to_unit32(w) - 0.5) << w;
  }
  EXPECT_EQ(centred_unit32(0u), -0.5);
  EXPECT_LT(centred_unit32(0xffffffffu), 0.5);
}

// The heating folds centred_unit32's 2^-32 into its amplitude (WhiteNoiseHeating::amplitude_lsb_)
// and must still kick to the bit as a u centred_unit32(w) would: scaling by a power of two is
// exact, so both products are the same real number, rounded once, whether or not the addition
// is fused. Amplitudes sqrt(12 xi^2 dt) from xi = 1e-3 to 10 at dt = 5e-4 and velocities of
// either sign and several scales.
TEST(BatchedRng, KickWithTheScaleFoldedIntoTheAmplitudeKeepsItsBits) {
  std::uint32_t w = 12345u;
  for (const double xi : {1e-3, 0.1, 0.25, 0.6, 1.0, 3.7, 10.0}) {
    const double a = std::sqrt(12.0 * xi * xi * 5e-4), a_lsb = a * 0x1.0p-32;
    for (int k = 0; k < 20000; ++k) {
      w = w * 1664525u + 1013904223u;
      const double u = (static_cast<double>(w >> 8) - 8388608.0) * std::ldexp(1.0, k % 9 - 24);
      const double scaled = centred_steps32(w ^ 0x5bd1e995u), unit = scaled * 0x1.0p-32;
      ASSERT_EQ(centred_unit32(w ^ 0x5bd1e995u), unit);
      ASSERT_EQ(std::fma(a_lsb, scaled, u), std::fma(a, unit, u)) << xi << " " << w;
      volatile double p_lsb = a_lsb * scaled, p_unit = a * unit;  // rounded, then added
      ASSERT_EQ(u + p_lsb, u + p_unit) << xi << " " << w;
    }
  }
}

TEST(BatchedRng, StreamsAreReproducibleAndDistinct) {
  BatchedRng a(9, Stream::kDsmcNoise), b(9, Stream::kDsmcNoise), c(9, Stream::kDsmcCollisions);
  int same_as_other_stream = 0;
  for (int i = 0; i < 5000; ++i) {
    const std::uint64_t x = a.bits();
    ASSERT_EQ(x, b.bits());
    same_as_other_stream += x == c.bits();
    ASSERT_EQ(a.normal(), b.normal());
  }
  EXPECT_EQ(same_as_other_stream, 0);
}

#if R123_USE_AES_NI
// The serial streams' blocks are Random123's ARS-4x32-7 of the documented counter and key, on
// the VAES path as on the AES-NI path.
TEST(BatchedRng, BlocksAreRandom123Ars) {
  const BlockStream key = {0x89abcdefu, 0x01234567u, 11};
  for (const std::uint64_t first : {0ull, 96ull, (1ull << 40) + 32}) {
    std::array<std::uint32_t, 4 * kBlocksPerCall> out;
    random_blocks(key, 2, first, out.data());
    for (std::size_t b = 0; b < kBlocksPerCall; ++b) {
      const std::uint64_t index = first + b;
      const r123::ARS4x32::ctr_type ctr = {
          {static_cast<std::uint32_t>(index), static_cast<std::uint32_t>(index >> 32), 2, 0}};
      const auto expected = r123::ARS4x32{}(ctr, {{key.seed_low, key.seed_high, key.stream, 0}});
      for (int w = 0; w < 4; ++w) ASSERT_EQ(out[4 * b + w], expected.v[w]) << "block " << b;
    }
  }
  EXPECT_NE(std::string(random_blocks_engine()).find("ARS"), std::string::npos);
}
#endif

// The normals and disc points are the polar method on the documented tries, recomputed here from
// random_blocks. A refill's tries come in groups of sixteen: x from word 32 g + l, y from the
// word sixteen after, in single precision (so the disc points are exact here); each group of
// normals gives its accepted x-normals, then its y-normals. Single-precision rounding (libmvec's
// logf within 4 ulp, estimates refined to about 1 ulp) bounds the normals' difference by 1e-6 |z|.
TEST(BatchedRng, NormalsAndDiscsArePolarOfTheirBlocks) {
  const std::uint64_t seed = 0xfeedbeef12ull;
  const BlockStream key = {static_cast<std::uint32_t>(seed), static_cast<std::uint32_t>(seed >> 32),
                           static_cast<std::uint32_t>(Stream::kDsmcNoise)};
  BatchedRng rng(seed, Stream::kDsmcNoise);
  constexpr std::size_t kCalls = 2 * BatchedRng::kTries / (4 * kBlocksPerCall);
  std::size_t normals = 0, discs = 0;
  for (const std::uint32_t kind : {1u, 2u})
    for (std::uint64_t refill = 0; refill < 3; ++refill) {
      std::vector<std::uint32_t> words(2 * BatchedRng::kTries);
      for (std::size_t c = 0; c < kCalls; ++c)
        random_blocks(key, kind, (refill * kCalls + c) * kBlocksPerCall,
                      words.data() + 4 * kBlocksPerCall * c);
      for (std::size_t g = 0; g < BatchedRng::kTries / 16; ++g) {
        std::vector<double> xs, ys;
        for (std::size_t l = 0; l < 16; ++l) {
          const float x =
              static_cast<float>(static_cast<std::int32_t>(words[32 * g + l])) * 0x1.0p-31f;
          const float y =
              static_cast<float>(static_cast<std::int32_t>(words[32 * g + 16 + l])) * 0x1.0p-31f;
          const float s = std::fma(x, x, y * y);
          if (!(s > 0 && s < 1)) continue;
          if (kind == 2) {
            const auto d = rng.disc();
            ASSERT_EQ(d.x, x);
            ASSERT_EQ(d.y, y);
            const double sd = std::fma(double{x}, double{x}, double{y} * y);
            ASSERT_EQ(d.s, sd);
            ASSERT_EQ(d.root, 2 * std::sqrt(std::max(1 - sd, 0.0)));
            // Marsaglia's point on the sphere is of unit length to double rounding.
            const double ux = d.root * x, uy = d.root * y, uz = 1 - 2 * d.s;
            ASSERT_NEAR(ux * ux + uy * uy + uz * uz, 1.0, 1e-15);
            ++discs;
            continue;
          }
          const double f = std::sqrt(-2.0 * std::log(static_cast<double>(s)) / s);
          xs.push_back(x * f), ys.push_back(y * f);
        }
        for (const auto* zs : {&xs, &ys})
          for (const double z : *zs) {
            ASSERT_NEAR(rng.normal(), z, 1e-6 * std::abs(z) + 1e-12) << "group " << g;
            ++normals;
          }
      }
    }
  // Acceptance pi/4: 3 refills x 128 tries give about 302 discs and 603 normals.
  EXPECT_GT(discs, 250u);
  EXPECT_GT(normals, 500u);
}

// The bulk draws are the sequential draws: from a part-used buffer on, across refills, and for
// the normals also where whole refills go straight into the output.
TEST(BatchedRng, BulkDrawsAreTheSequentialDraws) {
  BatchedRng bulk(21, Stream::kDsmcNoise), one(21, Stream::kDsmcNoise);
  for (int k = 0; k < 3; ++k) ASSERT_EQ(bulk.normal(), one.normal());
  std::vector<double> z(2000);
  bulk.normals(z.data(), z.size());
  for (const double v : z) ASSERT_EQ(v, one.normal());
  std::vector<std::uint64_t> w(1500);
  bulk.words(w.data(), 7);
  bulk.words(w.data() + 7, w.size() - 7);
  for (const std::uint64_t v : w) ASSERT_EQ(v, one.bits());
  std::vector<double> x(300), y(300), s(300), root(300);
  bulk.discs(x.data(), y.data(), s.data(), root.data(), x.size());
  for (std::size_t k = 0; k < x.size(); ++k) {
    const auto d = one.disc();
    ASSERT_EQ(x[k], d.x);
    ASSERT_EQ(y[k], d.y);
    ASSERT_EQ(s[k], d.s);
    ASSERT_EQ(root[k], d.root);
  }
}

// Moments of 4e6 normals. Standard errors (n = 4e6): mean 1/sqrt(n) = 5.0e-4; variance
// sqrt(2/n) = 7.1e-4; fourth moment sqrt((105 - 9)/n) = 4.9e-3. The tail |z| > 4 has
// probability 6.334e-5: 253 expected, Poisson sd 15.9. Tolerances are 5 sigma.
TEST(BatchedRng, NormalsHaveStandardMomentsAndTails) {
  BatchedRng rng(3, Stream::kDsmcNoise);
  constexpr int n = 4000000;
  double s1 = 0, s2 = 0, s4 = 0;
  int tail = 0;
  for (int i = 0; i < n; ++i) {
    const double z = rng.normal();
    s1 += z, s2 += z * z, s4 += z * z * z * z;
    tail += std::abs(z) > 4.0;
  }
  EXPECT_NEAR(s1 / n, 0.0, 5 * 5.0e-4);
  EXPECT_NEAR(s2 / n, 1.0, 5 * 7.1e-4);
  EXPECT_NEAR(s4 / n, 3.0, 5 * 4.9e-3);
  EXPECT_NEAR(tail, 253.4, 5 * 15.9);
}

}  // namespace
}  // namespace granular
