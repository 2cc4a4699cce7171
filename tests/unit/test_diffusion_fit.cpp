// The validator's D from a mean-square displacement: its error must be the spread of D over
// independent runs, which the fit's residuals (rows from one time origin, nearly on a line)
// understate several times. Runs here are synthetic walkers with the MD's sampling: rows every
// 0.5 time units to t = 60, the fit over the second half, as in the quick campaign.
#include <gtest/gtest.h>

#include <cmath>
#include <random>
#include <stdexcept>
#include <string>
#include <vector>

#include "diffusion_fit.hpp"
#include "fits.hpp"

using namespace granular::validate;

namespace {

constexpr double kEvery = 0.5, kEnd = 60.0, kFrom = 30.0;
constexpr int kParticles = 100, kRuns = 400;

struct Spread {
  double mean_D = 0, spread = 0, mean_error = 0, mean_residual_error = 0;
};

// Runs kRuns walkers' ensembles; `advance(x, v, rng, normal)` moves one coordinate (position x,
// velocity v) by kEvery; v starts with spread `v_spread`.
template <class Advance>
Spread spread_over_runs(std::uint64_t seed, Advance advance, double v_spread) {
  std::mt19937_64 rng(seed);
  std::normal_distribution<double> normal;
  const int rows = static_cast<int>(kEnd / kEvery) + 1;
  std::vector<double> t(rows);
  for (int r = 0; r < rows; ++r) t[r] = r * kEvery;
  std::vector<double> Ds;
  Spread s;
  for (int run = 0; run < kRuns; ++run) {
    std::vector<double> msd(rows, 0.0);
    for (int p = 0; p < kParticles; ++p)
      for (int axis = 0; axis < 3; ++axis) {
        double x = 0, v = v_spread * normal(rng);
        for (int r = 1; r < rows; ++r) {
          advance(x, v, rng, normal);
          msd[r] += x * x / kParticles;
        }
      }
    const DiffusionFit f = diffusion_from_msd(t, msd, kFrom, kParticles);
    std::vector<double> wt, wm;
    for (int r = 0; r < rows; ++r)
      if (t[r] >= kFrom) wt.push_back(t[r]), wm.push_back(msd[r]);
    s.mean_residual_error += fit_line(wt, wm).slope_error / 6.0 / kRuns;
    Ds.push_back(f.D), s.mean_D += f.D / kRuns, s.mean_error += f.error / kRuns;
  }
  for (double D : Ds) s.spread += (D - s.mean_D) * (D - s.mean_D) / (kRuns - 1);
  s.spread = std::sqrt(s.spread);
  return s;
}

// The spread of kRuns estimates is itself uncertain by 1/sqrt(2 (kRuns - 1)) = 3.5%; the
// mean error of the estimates scatters far less. Four of those: +-14%.
constexpr double kRatioBand = 4.0 / std::sqrt(2.0 * (kRuns - 1));

}  // namespace

// Brownian walkers, D = 0.5: the model the error formula assumes, so it must hold within the
// spread's own uncertainty, and D itself within four of its standard errors.
TEST(DiffusionFit, ErrorIsTheSpreadOverRunsForGaussianWalkers) {
  const double D = 0.5;
  auto step = [&](double& x, double&, std::mt19937_64& rng, std::normal_distribution<double>& g) {
    x += std::sqrt(2 * D * kEvery) * g(rng);
  };
  const Spread s = spread_over_runs(7, step, 0.0);
  EXPECT_NEAR(s.mean_D, D, 4 * s.spread / std::sqrt(kRuns));
  EXPECT_NEAR(s.mean_error / s.spread, 1.0, kRatioBand)
      << "error " << s.mean_error << ", spread " << s.spread;
  // What the fit's own residuals would have claimed: several times too small.
  EXPECT_LT(s.mean_residual_error, 0.5 * s.spread) << s.mean_residual_error;
}

// Walkers whose velocity persists (Ornstein-Uhlenbeck, tau = 1, <v^2> = 0.5 per axis, so
// D = <v^2> tau = 0.5), advanced by the exact transition of (x, v) over each sampling interval:
// ballistic below tau, as a gas particle between collisions. The formula's O(tau / s) neglect
// (its header) is a few per cent at s >= 30, inside the band.
TEST(DiffusionFit, ErrorHoldsForPersistentVelocities) {
  const double tau = 1.0, var_v = 0.5, g = 1.0 / tau;
  const double e1 = std::exp(-g * kEvery), e2 = e1 * e1;
  const double var_vv = var_v * (1 - e2);
  const double var_xx = var_v / (g * g) * (2 * g * kEvery - 3 + 4 * e1 - e2);
  const double cov_xv = var_v / g * (1 - e1) * (1 - e1);
  // The noise of (x, v) over one interval by Cholesky: v first, then x's conditional part.
  const double a = std::sqrt(var_vv), b = cov_xv / a, c = std::sqrt(var_xx - b * b);
  auto step = [&](double& x, double& v, std::mt19937_64& rng,
                  std::normal_distribution<double>& normal) {
    const double n1 = normal(rng), n2 = normal(rng);
    x += v * tau * (1 - e1) + b * n1 + c * n2;
    v = v * e1 + a * n1;
  };
  const Spread s = spread_over_runs(8, step, std::sqrt(var_v));
  // D over [30, 60] of an OU walker: the slope of 2 D (t - tau (1 - e^{-t/tau})) is 2 D up to
  // e^{-30}.
  EXPECT_NEAR(s.mean_D, var_v * tau, 4 * s.spread / std::sqrt(kRuns));
  EXPECT_NEAR(s.mean_error / s.spread, 1.0, kRatioBand)
      << "error " << s.mean_error << ", spread " << s.spread;
}

TEST(DiffusionFit, RefusesAWindowOfFewerThanThreeRows) {
  const std::vector<double> t{0, 1, 2, 3}, msd{0, 1, 2, 3};
  try {
    diffusion_from_msd(t, msd, 2.5, 100);
    FAIL() << "accepted one row";
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("1 rows with t >= 2.5"), std::string::npos) << e.what();
  }
  EXPECT_THROW(diffusion_from_msd(t, msd, 0, 0), std::invalid_argument);
  EXPECT_NEAR(diffusion_from_msd(t, msd, 0, 100).D, 1.0 / 6.0, 1e-15);
}
