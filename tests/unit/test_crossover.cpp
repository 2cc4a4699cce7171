// The crossover estimator of the validator and the noise gauge that decides whether it can be
// trusted (validate/fits.hpp).
#include <gtest/gtest.h>

#include <cmath>
#include <random>
#include <vector>

#include "fits.hpp"

using namespace granular;

namespace {

// A linear relaxation from T0 to Ts on the rows t (evenly spaced), times exp(noise), the noise
// an Ornstein-Uhlenbeck process of standard deviation sigma and correlation time 2: the
// temperature of a finite MD system fluctuates by sqrt(2 / 3N) (0.018 at N = 2000) and relaxes on
// the time 1 / (1.5 k sqrt(T_s)), about 2 here. sigma = 0: the exact curve.
std::vector<double> relaxation(const std::vector<double>& t, double T0, double Ts, double tau,
                               double sigma, std::uint64_t seed) {
  std::mt19937_64 rng(seed);
  std::normal_distribution<double> normal;
  const double keep = std::exp(-(t[1] - t[0]) / 2.0);
  double noise = sigma * normal(rng);
  std::vector<double> T;
  for (double x : t) {
    T.push_back((Ts + (T0 - Ts) * std::exp(-x / tau)) * std::exp(noise));
    noise = keep * noise + sigma * std::sqrt(1 - keep * keep) * normal(rng);
  }
  return T;
}

std::vector<double> rows(double dt, double t_end) {
  std::vector<double> t;
  for (double x = 0; x <= t_end; x += dt) t.push_back(x);
  return t;
}

}  // namespace

// Two curves whose ln T differ by a ln t have betas that differ by a: the standard error of their
// mean is a / 2 in every bin (to 1%: the moving average of a ln t is a ln t only where the bins'
// centres are evenly spaced in ln t, and the first bins hold one row each).
TEST(CrossoverNoise, IsTheStandardErrorOfTheSeedMeanBeta) {
  const std::vector<double> t = rows(0.1, 60.0);
  const std::vector<double> T1 = relaxation(t, 1.0, 1.8, 4.0, 0.0, 1);
  std::vector<double> T2 = T1;
  const double a = 0.004;
  for (std::size_t i = 0; i < t.size(); ++i) T2[i] *= std::exp(a * std::log(std::max(t[i], 1e-9)));
  const auto c1 = validate::log_slope_curve(t, T1), c2 = validate::log_slope_curve(t, T2);
  EXPECT_NEAR(validate::log_slope_noise({c1, c2}, 5.0, 20.0), a / 2, 0.01 * a / 2);
  EXPECT_EQ(validate::log_slope_noise({c1, c1}, 5.0, 20.0), 0.0);
  EXPECT_TRUE(std::isnan(validate::log_slope_noise({c1}, 5.0, 20.0)));
}

// Why the validator does not judge a crossing whose beta noise exceeds the level: the first dip
// below the level is then set by the noise. Fluctuations of N = 2000's size (1.8%) give beta
// noise of several times the level, and over 20 pairs of seeds the crossing lands anywhere from
// a third of the exact one to past it (more than a quarter of the pairs off by over 30%, where
// the validator allows 30%); a tenth of them (N = 200000) give noise below the level, and every
// pair is then within the 30% (up to 17% off here).
TEST(CrossoverNoise, NoiseAboveTheLevelSetsTheCrossing) {
  const std::vector<double> t = rows(0.1, 60.0);
  const double exact = validate::crossover_time(t, relaxation(t, 1.0, 1.8, 4.0, 0.0, 0));
  ASSERT_GT(exact, 0);
  for (const double sigma : {0.018, 0.0018}) {
    int far = 0, noisy = 0;
    const int pairs = 20;
    for (int k = 0; k < pairs; ++k) {
      std::vector<std::vector<double>> T;
      for (std::uint64_t seed : {2 * k + 1, 2 * k + 2})
        T.push_back(relaxation(t, 1.0, 1.8, 4.0, sigma, static_cast<std::uint64_t>(seed)));
      const double ts = validate::crossover_time(t, validate::average_curves({&T[0], &T[1]}));
      const double noise = validate::log_slope_noise(
          {validate::log_slope_curve(t, T[0]), validate::log_slope_curve(t, T[1])}, 0.5 * ts,
          2.0 * ts);
      far += std::abs(ts / exact - 1.0) > 0.3;
      noisy += noise > validate::kCrossoverLevel;
      if (sigma < 0.01) {
        EXPECT_NEAR(ts / exact, 1.0, 0.3) << "pair " << k << ": outside the validator's allowance";
      }
    }
    if (sigma > 0.01) {
      EXPECT_EQ(noisy, pairs) << "the gauge must flag every noise-set pair";
      EXPECT_GT(far, pairs / 4);
    } else {
      EXPECT_EQ(noisy, 0);
    }
  }
}

// A crossing time is a bin's time: relaxations slower by up to 20%, in 41 steps, cross at a few
// distinct times only, neighbours a bin apart (10^(1/60), 3.9%), which is the spacing that
// crossover_resolution turns into the least error of t_s. Before that floor two seeds crossing
// in one bin gave t_s an interval of zero width.
TEST(CrossoverResolution, CrossingsLieOnTheLogBins) {
  const auto t = rows(0.1, 60.0);
  std::vector<double> distinct;
  for (int k = 0; k <= 40; ++k) {
    const double ts =
        validate::crossover_time(t, relaxation(t, 1.0, 0.3, 3.0 * (1 + 0.005 * k), 0.0, 1));
    ASSERT_GT(ts, 0);
    if (distinct.empty() || ts != distinct.back()) distinct.push_back(ts);
  }
  ASSERT_GE(distinct.size(), 3u);
  ASSERT_LE(distinct.size(), 8u);  // log10(1.2) * 60 = 4.75 bins, plus the ends
  const double bin = std::pow(10.0, 1.0 / validate::kLogBinsPerDecade);
  // A bin's time is the mean of ln t over its rows (0.1 apart, about 10 per bin here): within a
  // few rows' spacing of the bin's centre.
  for (std::size_t i = 1; i < distinct.size(); ++i)
    EXPECT_NEAR(distinct[i] / distinct[i - 1], bin, 0.01) << distinct[i - 1] << " " << distinct[i];
  EXPECT_NEAR(validate::crossover_resolution(distinct[0]),
              distinct[0] * (bin - 1) / std::sqrt(12.0), 1e-12);
}
