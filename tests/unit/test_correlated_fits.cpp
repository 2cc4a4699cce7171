// The cooling fits' errors where the rows of one run are correlated, as MD's thermo rows are
// (T is written every 0.1 time units, and relaxes over about a collision time): the fits' own
// covariance takes the residuals for independent and understates the error, by sqrt(2 tau)
// for residuals of tau rows. Synthetic runs here are an exact law plus AR(1) noise; each fit's
// widened error must come near the spread of its value over many such runs: unwidened, both
// fits gave 0.21 of it here.
//
// Near, not equal: tau estimated from one short run's residuals runs low (the mean-subtracted
// autocovariances, and the slow part of the noise that the fit's two parameters absorb). On
// AR(1) series of tau = 10 rows, correlated_mean's tau averaged 6.5 at 166 rows (16.6 tau) and
// 9.4 at 600 rows; the widened errors came to 0.63 and 0.85 of the spreads (seeds 4 and 3).
// Each test asserts its ratio within four of the spread's own uncertainty of that value at
// the low end, and of 1 at the high end. So the seeds' spread, the other half of the
// validator's rule (kinetic::mean_over_runs), still matters for runs of a few correlation times.
#include <gtest/gtest.h>

#include <cmath>
#include <random>
#include <vector>

#include "cooling_fit.hpp"
#include "estimate.hpp"
#include "fits.hpp"

namespace {

constexpr int kRuns = 400;
// The spread of kRuns values is uncertain by 1/sqrt(2 (kRuns - 1)) = 3.5%; four of those.
constexpr double kRatioBand = 4.0 / std::sqrt(2.0 * (kRuns - 1));

struct Spread {
  double mean = 0, spread = 0, mean_error = 0;
};

template <class Fit>
Spread spread_over_runs(std::uint64_t seed, double tau_rows, double noise, Fit fit) {
  std::mt19937_64 rng(seed);
  std::normal_distribution<double> normal;
  const double phi = std::exp(-1.0 / tau_rows);
  std::vector<double> values;
  Spread s;
  for (int run = 0; run < kRuns; ++run) {
    std::vector<double> e(600);
    double u = noise * normal(rng);
    for (double& x : e) x = u, u = phi * u + noise * std::sqrt(1 - phi * phi) * normal(rng);
    const auto [value, error] = fit(e);
    values.push_back(value), s.mean += value / kRuns, s.mean_error += error / kRuns;
  }
  for (double v : values) s.spread += (v - s.mean) * (v - s.mean) / (kRuns - 1);
  s.spread = std::sqrt(s.spread);
  return s;
}

// The runs' mean within four standard errors of `truth`, and the widened error's ratio to the
// spread within the band about `expected_ratio` below and 1 above.
void expect_error_near_spread(const Spread& s, double truth, double expected_ratio) {
  EXPECT_NEAR(s.mean, truth, 4 * s.spread / std::sqrt(kRuns));
  EXPECT_GT(s.mean_error / s.spread, expected_ratio - kRatioBand)
      << s.mean_error << " vs " << s.spread;
  EXPECT_LT(s.mean_error / s.spread, 1.0 + kRatioBand) << s.mean_error << " vs " << s.spread;
}

}  // namespace

// Haff's law T/T0 = (1 + t/t0)^-2, t0 = 5, rows every 0.1 to t = 60, times e^noise: ln T's
// noise of 2% relaxing over 10 rows (a collision time), about N = 2000's.
TEST(CorrelatedFits, HaffExponentErrorIsItsSpread) {
  auto fit = [](const std::vector<double>& noise) {
    std::vector<double> t, ratio;
    for (std::size_t i = 0; i < noise.size(); ++i) {
      t.push_back(0.1 * (i + 1));
      ratio.push_back(std::pow(1 + t.back() / 5.0, -2.0) * std::exp(noise[i]));
    }
    const auto h = granular::validate::fit_haff(t, ratio);
    return std::pair{h.alpha, h.alpha_error};
  };
  expect_error_near_spread(spread_over_runs(3, 10.0, 0.02, fit), 2.0, 0.85);
}

// T^(-1/2) = T0^(-1/2) + (k/2) t with k = 0.26, T0 = 1, fitted over T/T0 in [0.1, 1]: the
// first 166 rows.
TEST(CorrelatedFits, CoolingConstantErrorIsItsSpread) {
  auto fit = [](const std::vector<double>& noise) {
    std::vector<double> t, T;
    for (std::size_t i = 0; i < noise.size(); ++i) {
      t.push_back(0.1 * i);
      T.push_back(std::pow(1 + 0.13 * t.back(), -2.0) * std::exp(noise[i]));
    }
    const auto f = granular::kinetic::fit_cooling_constant(t, T);
    return std::pair{f.k, f.k_error};
  };
  expect_error_near_spread(spread_over_runs(4, 10.0, 0.02, fit), 0.26, 0.63);
}
