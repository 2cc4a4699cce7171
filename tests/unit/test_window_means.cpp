// The validator's time averages: only the rows inside the window count, the seeds share one
// correlation time, and a window too thin for an error is refused by name.
#include <gtest/gtest.h>

#include <cmath>
#include <random>
#include <stdexcept>
#include <string>
#include <vector>

#include "fits.hpp"

using namespace granular::validate;

TEST(WindowMeans, AverageOnlyTheRowsInsideTheWindow) {
  std::vector<double> t, y;
  for (int i = 0; i <= 100; ++i) t.push_back(0.1 * i), y.push_back(i < 50 ? 100.0 : i % 2);
  const auto m = window_means({{&t, &y}}, 5.0, 10.0, "T");  // rows 50 to 100: 25 ones, 26 zeros
  ASSERT_EQ(m.size(), 1u);
  EXPECT_EQ(m[0].samples, 51);
  EXPECT_NEAR(m[0].mean, 25.0 / 51.0, 1e-15);
  // Alternating 0, 1 is anticorrelated: tau is floored at 1/2, the error at that of independent
  // samples, sqrt(var / n).
  const double var = 25.0 / 51.0 * 26.0 / 51.0;
  EXPECT_NEAR(m[0].error, std::sqrt(var / 51.0), 1e-12);
}

// Two seeds of one AR(1) process (tau = 5 samples) get one tau, and each its own variance.
TEST(WindowMeans, SeedsShareOneCorrelationTime) {
  std::mt19937_64 rng(11);
  std::normal_distribution<double> normal;
  const double phi = (2 * 5.0 - 1) / (2 * 5.0 + 1);
  std::vector<double> t, a, b;
  double u = 0, v = 0;
  for (int i = 0; i < 4000; ++i) {
    u = phi * u + std::sqrt(1 - phi * phi) * normal(rng);
    v = phi * v + std::sqrt(1 - phi * phi) * normal(rng);
    t.push_back(i), a.push_back(u), b.push_back(3 * v);  // b: three times the amplitude
  }
  const auto m = window_means({{&t, &a}, {&t, &b}}, 0, 4000, "a2");
  ASSERT_EQ(m.size(), 2u);
  // One tau: the errors' ratio is the amplitudes', up to their sample variances' scatter
  // (relative sd sqrt(2 tau / n) = 5% each at n = 4000, tau = 5; 4 sigma of the ratio, 28%).
  EXPECT_NEAR(m[1].error / m[0].error, 3.0, 3.0 * 0.28);
  // The error itself: sqrt(2 tau / n) = 0.05 for unit variance, tau within about 12% (Sokal's
  // sqrt(2 (2M + 1) / n) over two series, M = 25), so the error within 6% at one sigma.
  EXPECT_NEAR(m[0].error, 0.05, 0.05 * 4 * 0.06);
}

TEST(WindowMeans, RefuseAWindowWithFewerThanEightRows) {
  std::vector<double> t = {0, 1, 2, 3, 4, 5, 6, 7, 8, 9}, y(10, 1.0);
  try {
    window_means({{&t, &y}}, 3.0, 9.0, "T");  // seven rows
    FAIL() << "a window of seven rows was accepted";
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("T has 7 rows with t in [3, 9]"), std::string::npos)
        << e.what();
  }
}
