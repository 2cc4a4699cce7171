// The correlated mean's error bar against the truth: on AR(1) series, whose integrated
// autocorrelation time is known exactly, the estimated errors match the spread of the means of
// independent series, also where the series is only 30 correlation times long (the heated MD
// temperature's averaging window in `bench accuracy`), where 20 block averages understate it.
#include <gtest/gtest.h>

#include <cmath>
#include <random>
#include <vector>

#include "estimate.hpp"

using namespace granular::kinetic;

namespace {

// x_{i+1} = phi x_i + sqrt(1 - phi^2) e_i, started stationary: unit variance, autocorrelation
// phi^t, integrated time tau = 1/2 + phi / (1 - phi) = (1 + phi) / (2 (1 - phi)).
std::vector<double> ar1(double tau, std::size_t n, std::mt19937_64& rng) {
  const double phi = (2 * tau - 1) / (2 * tau + 1);
  std::normal_distribution<double> normal;
  std::vector<double> x(n);
  double v = normal(rng);
  for (auto& xi : x) xi = v = phi * v + std::sqrt(1 - phi * phi) * normal(rng);
  return x;
}

// Over `runs` independent series: the spread of their means (the true standard error), and the
// rms of the estimated errors, of this estimator and of 20 block averages; and the mean tau.
struct Calibration {
  double spread = 0, rms_error = 0, rms_block_error = 0, mean_tau = 0;
  int windows_missed = 0;
};
Calibration calibrate(double tau, std::size_t n, int runs, std::uint64_t seed) {
  std::mt19937_64 rng(seed);
  std::vector<double> means;
  Calibration c;
  for (int r = 0; r < runs; ++r) {
    const auto x = ar1(tau, n, rng);
    const CorrelatedMean m = correlated_mean(x);
    means.push_back(m.value);
    c.rms_error += m.error * m.error / runs;
    c.rms_block_error += std::pow(block_average(x, 20).error, 2) / runs;
    c.mean_tau += m.tau / runs;
    c.windows_missed += !m.window_found;
  }
  c.spread = mean_and_error(means).error * std::sqrt(static_cast<double>(runs));
  c.rms_error = std::sqrt(c.rms_error), c.rms_block_error = std::sqrt(c.rms_block_error);
  return c;
}

// The spread of 300 means has a relative standard deviation of 1/sqrt(2 * 299) = 4.1%; four of
// them bound the ratio of the estimated error to the spread.
constexpr int kRuns = 300;
constexpr double kRatioTolerance = 4 * 0.041;

}  // namespace

TEST(CorrelatedMean, ErrorMatchesTheSpreadOfIndependentSeries) {
  const Calibration c = calibrate(20.0, 2400, kRuns, 1);  // 120 correlation times each
  EXPECT_NEAR(c.rms_error / c.spread, 1.0, kRatioTolerance);
  // tau itself: each series' estimate has a relative sd of about sqrt(2 (2M + 1) / n) = 0.3
  // (Sokal; M = 5 tau), so the mean of 300 is within 4 * 0.3 / sqrt(300) = 7% of the truth, less
  // the window's truncation of the tail (phi^M, e^-5 of tau).
  EXPECT_NEAR(c.mean_tau, 20.0, 0.07 * 20.0);
  EXPECT_LE(c.windows_missed, kRuns / 100);
}

// 30 correlation times: the estimate's bias is about -8% there (mean-subtracted autocovariances
// run low by var(mean) per lag; 0.93 over 3000 series), within the tolerance. 20 blocks of 1.5
// tau each give about 0.70 of the truth (within-block correlation shrinks their spread), 0.76 of
// this estimate: both errors come from the same series, so their ratio does not carry the
// spread's noise, and 0.85 separates it from an estimate as good as this one.
TEST(CorrelatedMean, ShortSeriesStillGiveAnHonestError) {
  const Calibration c = calibrate(20.0, 600, kRuns, 2);
  EXPECT_NEAR(c.rms_error / c.spread, 0.93, kRatioTolerance);
  EXPECT_LT(c.rms_block_error / c.rms_error, 0.85);
}

TEST(CorrelatedMean, UncorrelatedSamplesGiveTheirStandardError) {
  std::mt19937_64 rng(3);
  std::normal_distribution<double> normal(5.0, 2.0);
  std::vector<double> x(40000);
  for (auto& xi : x) xi = normal(rng);
  const CorrelatedMean m = correlated_mean(x);
  EXPECT_TRUE(m.window_found);
  // tau's sd at M ~ 3 lags: sqrt(2 * 7 / 40000) = 0.019; the floor keeps it >= 1/2.
  EXPECT_NEAR(m.tau, 0.5, 4 * 0.019);
  EXPECT_NEAR(m.error, 2.0 / std::sqrt(40000.0), 2.0 / std::sqrt(40000.0) * 0.08);
  EXPECT_NEAR(m.value, 5.0, 4 * 2.0 / std::sqrt(40000.0));
}

TEST(CorrelatedMean, FlagsASeriesTooShortForItsCorrelationTime) {
  std::mt19937_64 rng(4);
  const CorrelatedMean m = correlated_mean(ar1(2000.0, 1000, rng));  // 0.5 correlation times
  EXPECT_FALSE(m.window_found);
  const CorrelatedMean constant = correlated_mean(std::vector<double>(10, 3.0));
  EXPECT_EQ(constant.value, 3.0);
  EXPECT_EQ(constant.error, 0.0);
  EXPECT_THROW(correlated_mean(std::vector<double>(7, 1.0)), std::invalid_argument);
}

// Five series of 30 correlation times share one tau: the pooled estimate scatters about
// 1/sqrt(5) = 0.45 as much as one series' own (0.6 bounds that with room for the scatter of
// 200 repetitions' standard deviations, 5% each). Its errors are 0.85 of the spread of the
// means: pooling takes away the upward scatter of single estimates that offsets part of the
// mean-subtracted autocovariances' bias in a single series' rms error (about -2 tau / n per lag,
// -27% on tau over a window of 5 tau at 30 tau; 0.852 over these 1000 series).
TEST(CorrelatedMean, PoolingSeriesOfOneCorrelationTimeSteadiesItsEstimate) {
  std::mt19937_64 rng(5);
  constexpr int kPools = 200, kSeries = 5;
  std::vector<double> single_tau, pooled_tau, means;
  double rms_error = 0;
  for (int r = 0; r < kPools; ++r) {
    std::vector<std::vector<double>> pool;
    for (int k = 0; k < kSeries; ++k) pool.push_back(ar1(20.0, 600, rng));
    const auto pooled = correlated_means(pool);
    single_tau.push_back(correlated_mean(pool.front()).tau);
    pooled_tau.push_back(pooled.front().tau);
    for (const auto& m : pooled) means.push_back(m.value), rms_error += m.error * m.error;
  }
  rms_error = std::sqrt(rms_error / static_cast<double>(means.size()));
  auto sd = [](const std::vector<double>& v) {
    return mean_and_error(v).error * std::sqrt(static_cast<double>(v.size()));
  };
  EXPECT_LT(sd(pooled_tau) / sd(single_tau), 0.6);
  // 1000 means: the spread's relative sd is 1/sqrt(2 * 999) = 2.2%.
  EXPECT_NEAR(rms_error / sd(means), 0.85, 4 * 0.022);
  EXPECT_THROW(correlated_means({}), std::invalid_argument);
}
