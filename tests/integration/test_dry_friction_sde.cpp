// The single-grain dry-friction SDE against its exact stationary results (THEORY.md, section 5).
#include <gtest/gtest.h>

#include <cmath>

#include "dry_friction_sde.hpp"

using namespace granular::kinetic;

namespace {

SdeRunSpec quick_run(SdeScheme scheme) {
  SdeRunSpec r;
  r.walkers = 2000;
  r.dt = 0.002;
  r.burn_in = 10;
  r.sample_time = 50;
  r.block = 5;
  r.scheme = scheme;
  return r;
}

// Tolerance: 5 standard errors (over independent walkers or MSD blocks) plus the time-step bias.
// The bias was measured with 4000 walkers x 100 time units (Delta = D = 1): proximal splitting
// gives -2.0% in <v^2> and -1.3% in <|v|> at dt = 0.01, shrinking about linearly with dt; Euler-
// Maruyama +0.6% in <|v|> at dt = 0.01. At dt = 0.002 both stay under 1%, the stated allowance.
void expect_matches(const Estimate& e, double exact, const char* what) {
  EXPECT_NEAR(e.value, exact, 5 * e.error + 0.01 * exact)
      << what << " = " << e.value << " +- " << e.error;
}

double l1_distance(const SdeStatistics& s, const SdeExact& x) {
  double d = 0;
  const double width = s.bin_centres[1] - s.bin_centres[0];
  for (std::size_t k = 0; k < s.density.size(); ++k)
    d += std::abs(s.density[k] - x.density(s.bin_centres[k])) * width;
  return d;
}

}  // namespace

class SdeModel : public ::testing::TestWithParam<std::tuple<int, SdeScheme>> {};

TEST_P(SdeModel, StationaryMomentsDiffusionAndDensityMatchTheExactResults) {
  const auto [dims, scheme] = GetParam();
  const DryFrictionSde model{dims, 1.0, 1.0};
  const auto s = simulate(model, quick_run(scheme));
  const auto x = exact(model);
  expect_matches(s.mean_v2, x.mean_v2, "<|v|^2>");
  expect_matches(s.mean_speed, x.mean_speed, "<|v|>");
  expect_matches(s.diffusion, x.diffusion, "D_x");
  // Histogram of v_x: ~1e5 effective samples (2000 walkers x 50 / correlation time ~1) give
  // ~1% per central bin; bins of 0.2 add (lambda w)^2/24 ~ 0.7% of curvature error. An L1
  // distance of 0.03 allows both; the 1D and 3D densities are 0.5 apart.
  EXPECT_LT(l1_distance(s, x), 0.03);
}

INSTANTIATE_TEST_SUITE_P(Models, SdeModel,
                         ::testing::Combine(::testing::Values(1, 3),
                                            ::testing::Values(SdeScheme::kEulerMaruyama,
                                                              SdeScheme::kProximalSplitting)));

// The 1D sign(v) model and the 3D vector model differ: the 3D per-component variance is
// D^2/Delta^2, twice the 1D variance D^2/(2 Delta^2), and the v_x densities differ at 0
// (lambda/2 against lambda/4). A simulation of one must fail the other's prediction.
TEST(SdeModel, OneAndThreeDimensionsAreDistinguished) {
  const auto run = quick_run(SdeScheme::kProximalSplitting);
  const auto s1 = simulate({1, 1.0, 1.0}, run), s3 = simulate({3, 1.0, 1.0}, run);
  const auto x1 = exact({1, 1.0, 1.0}), x3 = exact({3, 1.0, 1.0});
  EXPECT_GT(std::abs(s3.mean_v2.value / 3 - x1.mean_v2), 20 * s3.mean_v2.error);
  EXPECT_GT(l1_distance(s3, x1), 0.2);
  EXPECT_GT(l1_distance(s1, x3), 0.2);
}

TEST(SdeModel, SameSeedSameResultsAndBadInputRefused) {
  auto run = quick_run(SdeScheme::kEulerMaruyama);
  run.walkers = 50;
  run.sample_time = 10;
  run.block = 1;
  const auto a = simulate({3, 1.0, 1.0}, run), b = simulate({3, 1.0, 1.0}, run);
  EXPECT_EQ(a.mean_v2.value, b.mean_v2.value);
  EXPECT_EQ(a.density, b.density);
  EXPECT_THROW(simulate({2, 1.0, 1.0}, run), std::invalid_argument);
  EXPECT_THROW(simulate({1, 0.0, 1.0}, run), std::invalid_argument);
  EXPECT_THROW(simulate({1, 1.0, -1.0}, run), std::invalid_argument);
}
