// The heating pass's AVX2 form against its portable loop (heating_group.hpp), to the bit: the
// trajectories' bits and the golden rows rest on the two agreeing, on every CPU that runs one or
// the other.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdint>
#include <cstring>
#include <random>
#include <vector>

#include "heating_group.hpp"

namespace granular::md {
namespace {

// The streams of a pass over n particles, with values of the sizes a run meets: velocities of
// order 1 and of either sign, forces up to the shell's (order 1e3 near the core), friction parts
// as large, all with random mantissas so that every rounding shows.
struct Streams {
  std::vector<double> v[3], f[3];
  std::vector<float> ff[3];

  Streams(std::size_t n, std::uint32_t seed) {
    std::mt19937_64 rng(seed);
    std::normal_distribution<double> normal;
    std::uniform_real_distribution<double> decades(-2.0, 3.0);
    for (int c = 0; c < 3; ++c) {
      for (std::size_t i = 0; i < n; ++i) {
        v[c].push_back(normal(rng));
        f[c].push_back(normal(rng) * std::pow(10.0, decades(rng)));
        ff[c].push_back(static_cast<float>(normal(rng) * std::pow(10.0, decades(rng))));
      }
    }
  }
  HeatingStreams view() {
    return {v[0].data(), v[1].data(),  v[2].data(),  f[0].data(), f[1].data(),
            f[2].data(), ff[0].data(), ff[1].data(), ff[2].data()};
  }
  bool same_bits(const Streams& o) const {
    for (int c = 0; c < 3; ++c) {
      if (std::memcmp(v[c].data(), o.v[c].data(), v[c].size() * sizeof(double)) != 0) return false;
      if (std::memcmp(ff[c].data(), o.ff[c].data(), ff[c].size() * sizeof(float)) != 0)
        return false;
    }
    return true;
  }
};

template <bool kHalfKick, bool kBooks>
void expect_forms_agree() {
#if GRANULAR_AVX2_KERNELS
  constexpr std::size_t kTotal = 5 + (kBooks ? 2 : 0);
  const HeatingStep step{0.00025, std::sqrt(12.0 * 0.25 * 0.25 * 0.0005) * 0x1.0p-32};
  std::mt19937 words(7);
  int groups = 0;
  // Every count from a full group down to one lane (the ragged ends), at offsets that leave
  // the loads unaligned, each group twice so that the partials' additions carry over.
  for (std::size_t count = kKickLanes; count >= 1; --count) {
    for (const std::size_t first : {std::size_t{0}, std::size_t{5}, std::size_t{37}}) {
      Streams portable(first + 2 * kKickLanes, static_cast<std::uint32_t>(count * 131 + first));
      Streams avx2 = portable;
      LanePartials<kTotal> sums_portable{}, sums_avx2{};
      for (auto& lanes : sums_portable)
        for (double& x : lanes) x = std::ldexp(static_cast<double>(words() % 1000), -7);
      sums_avx2 = sums_portable;
      for (std::size_t pass = 0; pass < 2; ++pass) {
        KickLanes kicks;
        for (auto& lanes : kicks.word)
          for (std::uint32_t& w : lanes) w = static_cast<std::uint32_t>(words());
        kicks.word[0][0] = 0u, kicks.word[1][0] = 0x80000000u, kicks.word[2][0] = 0xffffffffu;
        const std::size_t at = first + pass * kKickLanes;
        kick_group<kHalfKick, kBooks>(portable.view(), at, 0, count, kicks, step, sums_portable);
        const std::size_t done =
            kick_group_avx2<kHalfKick, kBooks>(avx2.view(), at, count, kicks, step, sums_avx2);
        ASSERT_EQ(done, count / 4 * 4);
        kick_group<kHalfKick, kBooks>(avx2.view(), at, done, count, kicks, step, sums_avx2);
      }
      ASSERT_TRUE(portable.same_bits(avx2)) << "count " << count << ", first " << first;
      ASSERT_EQ(std::memcmp(&sums_portable, &sums_avx2, sizeof(sums_portable)), 0)
          << "count " << count << ", first " << first;
      ++groups;
    }
  }
  EXPECT_EQ(groups, 3 * static_cast<int>(kKickLanes));
#else
  GTEST_SKIP() << "this build has no AVX2 form of the heating pass";
#endif
}

TEST(HeatingGroup, Avx2FormKeepsThePortableBitsForTheNoiseAlone) {
  expect_forms_agree</*kHalfKick=*/false, /*kBooks=*/false>();
}
TEST(HeatingGroup, Avx2FormKeepsThePortableBitsWithTheHalfKick) {
  expect_forms_agree</*kHalfKick=*/true, /*kBooks=*/false>();
}
TEST(HeatingGroup, Avx2FormKeepsThePortableBitsWithTheBooks) {
  expect_forms_agree</*kHalfKick=*/true, /*kBooks=*/true>();
}

// The portable loop itself, on one group of particles, against the rule written out: the half-kick,
// the noise amplitude_lsb (w - 2^31), the sums, and the friction's power before and after, with the
// friction parts zeroed. Held to 1e-12 relative, since GCC may contract the written-out form
// differently; the two forms above are held to the bit.
TEST(HeatingGroup, PortableLoopIsTheRule) {
  Streams s(kKickLanes, 3);
  const Streams before = s;
  const HeatingStep step{0.00025, 0.004 * 0x1.0p-32};
  KickLanes kicks;
  std::mt19937 words(11);
  for (auto& lanes : kicks.word)
    for (std::uint32_t& w : lanes) w = static_cast<std::uint32_t>(words());
  LanePartials<7> sums{};
  kick_group<true, true>(s.view(), 0, 0, kKickLanes, kicks, step, sums);
  for (std::size_t l = 0; l < kKickLanes; ++l) {
    double u[3], power_before = 0, power_after = 0, v2_before = 0, v2_after = 0, magnitude = 0;
    for (int c = 0; c < 3; ++c) {
      const double v = before.v[c][l], f = before.f[c][l], ff = before.ff[c][l];
      power_before += ff * (v + 0.5 * step.h * f);
      u[c] = v + step.h * f;
      v2_before += u[c] * u[c];
      u[c] += step.amplitude_lsb * (static_cast<double>(kicks.word[c][l]) - 2147483648.0);
      v2_after += u[c] * u[c];
      power_after += ff * (u[c] + 0.5 * step.h * f);
      magnitude += std::abs(ff) * (std::abs(v) + std::abs(u[c]) + std::abs(step.h * f));
      EXPECT_NEAR(s.v[c][l], u[c], 1e-12 * (1 + std::abs(u[c])));
      EXPECT_NEAR(sums[1 + c][l], u[c], 1e-12 * (1 + std::abs(u[c])));
      EXPECT_EQ(s.ff[c][l], 0.0f);
    }
    EXPECT_NEAR(sums[0][l], v2_before, 1e-12 * v2_before);
    EXPECT_NEAR(sums[4][l], v2_after, 1e-12 * v2_after);
    EXPECT_NEAR(sums[5][l], power_before, 1e-12 * magnitude);  // the terms' size, not the sum's
    EXPECT_NEAR(sums[6][l], power_after, 1e-12 * magnitude);
  }
}

}  // namespace
}  // namespace granular::md
