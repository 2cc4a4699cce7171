// The batched generator against Random123's scalar Philox4x32-10: the same bits on every build
// path (AVX-512 or scalar), the MD kicks unchanged, and normals that are standard normals.
#include <gtest/gtest.h>

#include <cmath>
#include <numbers>

#include "batched_rng.hpp"

namespace granular {
namespace {

TEST(BatchedRng, PhiloxLanesAreRandom123Philox4x32) {
  SequentialRng source(5, Stream::kLatticeVacancies);
  for (int trial = 0; trial < 50; ++trial) {
    const auto key0 = static_cast<std::uint32_t>(source.bits());
    const auto key1 = static_cast<std::uint32_t>(source.bits());
    PhiloxLanes lanes;
    for (auto& word : lanes.word)
      for (auto& w : word) w = static_cast<std::uint32_t>(source.bits());
    const PhiloxLanes input = lanes;
    philox_lanes(key0, key1, lanes);
    for (std::size_t l = 0; l < kPhiloxLanes; ++l) {
      const r123::Philox4x32::ctr_type ctr = {
          {input.word[0][l], input.word[1][l], input.word[2][l], input.word[3][l]}};
      const auto expected = r123::Philox4x32{}(ctr, {{key0, key1}});
      for (int k = 0; k < 4; ++k) ASSERT_EQ(lanes.word[k][l], expected.v[k]) << "lane " << l;
    }
  }
}

TEST(BatchedRng, KickLanesAreTheMdKicks) {
  std::array<std::int32_t, kPhiloxLanes> tags;
  for (std::size_t l = 0; l < kPhiloxLanes; ++l) tags[l] = static_cast<std::int32_t>(977 * l + 3);
  for (const std::uint64_t seed : {1ull, 0x123456789abcdefull})
    for (const std::uint64_t step : {0ull, 7ull, (1ull << 33) + 5}) {
      PhiloxLanes out;
      kick_lanes(seed, step, tags.data(), out);
      for (std::size_t l = 0; l < kPhiloxLanes; ++l) {
        const auto expected = kick_block(seed, step, static_cast<std::uint64_t>(tags[l]));
        for (int k = 0; k < 3; ++k) ASSERT_EQ(out.word[k][l], expected.v[k]);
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

// The normals are Box-Muller of the documented counters: recomputed here with the scalar
// Philox and std::log/cos/sin. libmvec's log, cos and sin are within 4 ulp, so |z| <= 9 agrees
// to 1e-13 absolute.
TEST(BatchedRng, NormalsAreBoxMullerOfTheirCounters) {
  const std::uint64_t seed = 0xfeedbeef12ull;
  BatchedRng rng(seed, Stream::kDsmcNoise);
  for (std::uint64_t block = 0; block < 2 * BatchedRng::kBlock; block += 2 * kPhiloxLanes)
    for (std::size_t slot = 0; slot < 2 * kPhiloxLanes; ++slot) {
      const double z = rng.normal();
      const std::uint64_t counter = block / 2 + slot % kPhiloxLanes;
      const r123::Philox4x32::ctr_type ctr = {{static_cast<std::uint32_t>(counter),
                                               static_cast<std::uint32_t>(counter >> 32), 1,
                                               static_cast<std::uint32_t>(Stream::kDsmcNoise)}};
      const auto w = r123::Philox4x32{}(
          ctr, {{static_cast<std::uint32_t>(seed), static_cast<std::uint32_t>(seed >> 32)}});
      const auto top53 = [](std::uint32_t hi, std::uint32_t lo) {
        return static_cast<double>((static_cast<std::uint64_t>(hi) << 21) | (lo >> 11));
      };
      const double u1 = (top53(w.v[0], w.v[1]) + 0.5) * 0x1.0p-53;
      const double u2 = top53(w.v[2], w.v[3]) * 0x1.0p-53;
      const double radius = std::sqrt(-2.0 * std::log(u1)), angle = 2 * std::numbers::pi * u2;
      const double expected =
          slot < kPhiloxLanes ? radius * std::cos(angle) : radius * std::sin(angle);
      ASSERT_NEAR(z, expected, 1e-13) << "block " << block << " slot " << slot;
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
