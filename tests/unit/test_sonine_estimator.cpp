// The Sonine estimator at the edges: N = 1 and T = 0 are refused; N = 2 and N = 10 are exact.
// The moments averaged over pending Gaussian noise are those of the noisy velocities. The mean
// over runs never claims an error below the runs' own, and covers the truth at the Gaussian rate
// with two seeds.
#include <gtest/gtest.h>

#include <cmath>
#include <random>

#include "estimate.hpp"
#include "sonine.hpp"

using namespace granular::kinetic;

TEST(SonineEstimator, RefusesFewerThanTwoVelocitiesOrZeroTemperature) {
  VelocityMoments one;
  one.add(1.0);
  EXPECT_THROW(one.sonine(), std::invalid_argument);
  VelocityMoments still;
  still.add(0.0), still.add(0.0);
  EXPECT_THROW(still.sonine(), std::invalid_argument);
}

// Two particles relative to their mean have equal speeds, so <c^4> = <c^2>^2 with c^2 = 3/2:
// a2 = (9/4)/(15/4) - 1 = -2/5, a3 = 1 + 3 a2 - (27/8)/(105/8), a4 from <c^8> = 81/16.
TEST(SonineEstimator, IsExactForTwoEqualSpeeds) {
  VelocityMoments m;
  m.add(4.0), m.add(4.0);
  const auto s = m.sonine();
  EXPECT_NEAR(s.a2, -0.4, 1e-15);
  EXPECT_NEAR(s.a3, 1 - 1.2 - 27.0 / 105.0, 1e-15);
  EXPECT_NEAR(s.a4, -1 + 2.4 + 4 * s.a3 + 81.0 / 945.0, 1e-14);
}

// N = 10 against the moment formulas written out directly.
TEST(SonineEstimator, MatchesTheMomentFormulasForTenVelocities) {
  VelocityMoments m;
  double v2 = 0, v4 = 0, v6 = 0;
  for (int i = 1; i <= 10; ++i) {
    const double s2 = 0.3 * i * i;
    m.add(s2), v2 += s2, v4 += s2 * s2, v6 += s2 * s2 * s2;
  }
  v2 /= 10, v4 /= 10, v6 /= 10;
  const auto s = m.sonine();
  EXPECT_NEAR(s.a2, 0.6 * v4 / (v2 * v2) - 1, 1e-13);  // THEORY.md: a2 = (3/5) <v^4>/<v^2>^2 - 1
  const double c6 = v6 / std::pow(2 * v2 / 3, 3);
  EXPECT_NEAR(s.a3, 1 + 3 * s.a2 - c6 / (105.0 / 8), 1e-13);
}

// noisy_moments(|w|^2, s) against 1e6 draws of |w + Z|^{2k}, Z ~ N(0, s I_3), k = 1..4. The
// tolerance is 5 standard errors of each sample mean (its sample standard deviation / 1e3).
// With s = 0 it is add() exactly.
TEST(SonineEstimator, PendingNoiseEntersAsItsExactAverage) {
  const double w[3] = {0.7, -0.3, 1.1}, s = 0.25;
  const double w2 = w[0] * w[0] + w[1] * w[1] + w[2] * w[2];
  const NoisyMoments expected = noisy_moments(w2, s);
  const double exact[4] = {expected.m2, expected.m4, expected.m6, expected.m8};
  std::mt19937_64 gen(7);
  std::normal_distribution<double> z(0.0, std::sqrt(s));
  constexpr int kDraws = 1000000;
  double sum[4] = {}, sum_sq[4] = {};
  for (int d = 0; d < kDraws; ++d) {
    double r2 = 0;
    for (const double c : w) {
      const double v = c + z(gen);
      r2 += v * v;
    }
    double power = 1;
    for (int k = 0; k < 4; ++k) {
      power *= r2;
      sum[k] += power, sum_sq[k] += power * power;
    }
  }
  for (int k = 0; k < 4; ++k) {
    const double mean = sum[k] / kDraws;
    const double error = std::sqrt((sum_sq[k] / kDraws - mean * mean) / kDraws);
    EXPECT_NEAR(exact[k], mean, 5 * error) << "<|v|^" << 2 * (k + 1) << ">";
  }
  // Every coefficient, against the non-central chi-square's moments in closed form:
  // E|w + Z|^{2k} = sum_j C(k, j) |w|^{2(k-j)} (2s)^j Gamma(3/2 + k) / Gamma(3/2 + k - j).
  for (const double w2_case : {0.0, 0.3, 1.79, 12.0})
    for (const double s_case : {0.01, 0.25, 1.0, 4.0}) {
      const NoisyMoments m = noisy_moments(w2_case, s_case);
      const double got[4] = {m.m2, m.m4, m.m6, m.m8};
      for (int k = 1; k <= 4; ++k) {
        double want = 0, binomial = 1;
        for (int j = 0; j <= k; ++j) {
          want += binomial * std::pow(w2_case, k - j) * std::pow(2 * s_case, j) *
                  std::tgamma(1.5 + k) / std::tgamma(1.5 + k - j);
          binomial = binomial * (k - j) / (j + 1);
        }
        EXPECT_NEAR(got[k - 1], want, 1e-12 * want)
            << "k " << k << " w2 " << w2_case << " s " << s_case;
      }
    }
  VelocityMoments plain;
  plain.add(w2);
  const NoisyMoments quiet = noisy_moments(w2, 0.0);
  EXPECT_EQ(plain.v4, quiet.m4);
  EXPECT_EQ(plain.v8, quiet.m8);
}

// Two seeds that agree by chance must not claim an error below the runs' own; seeds that
// disagree must carry their spread; one run carries its own error.
TEST(MeanOverRuns, TakesTheLargerOfTheSpreadAndThePooledRunErrors) {
  const Estimate close = mean_over_runs({1.0, 1.0001}, {0.01, 0.02});
  EXPECT_DOUBLE_EQ(close.value, 1.00005);
  EXPECT_DOUBLE_EQ(close.error, std::sqrt(0.01 * 0.01 + 0.02 * 0.02) / 2);
  const Estimate apart = mean_over_runs({0.0, 1.0}, {0.01, 0.01});
  EXPECT_DOUBLE_EQ(apart.error, 0.5);
  const Estimate one = mean_over_runs({3.0}, {0.2});
  EXPECT_DOUBLE_EQ(one.value, 3.0);
  EXPECT_DOUBLE_EQ(one.error, 0.2);
  EXPECT_THROW(mean_over_runs({1.0, 2.0}, {0.1}), std::invalid_argument);
}

// Coverage over many two-seed ensembles of Gaussian runs (each run's error known exactly, as a
// long run's block error nearly is): the mean lies within 2 errors of the truth in at least
// 95.4% of ensembles with the pooled floor (at least the Gaussian 2-sigma coverage, since the
// floor alone is the exact error), but in only about 70% with the spread alone (Student's t with
// one degree of freedom: P(|t| < 2) = 0.705). 20000 ensembles: binomial sd 0.0015, so the
// bounds 0.945 and 0.75 are 6 and 30 sd away from the expected values.
TEST(MeanOverRuns, TwoSeedsCoverTheTruthAtTheGaussianRate) {
  std::mt19937_64 rng(17);
  std::normal_distribution<double> run(0.0, 1.0);
  int covered = 0, covered_by_spread = 0;
  constexpr int kEnsembles = 20000;
  for (int k = 0; k < kEnsembles; ++k) {
    const std::vector<double> values{run(rng), run(rng)};
    const Estimate e = mean_over_runs(values, {1.0, 1.0});
    covered += std::abs(e.value) < 2 * e.error;
    covered_by_spread += std::abs(e.value) < 2 * mean_and_error(values).error;
  }
  EXPECT_GT(covered / static_cast<double>(kEnsembles), 0.945);
  EXPECT_LT(covered_by_spread / static_cast<double>(kEnsembles), 0.75);
}
