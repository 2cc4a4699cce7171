// White-noise heating: kick statistics, the heating rate and the centre-of-mass removal.
#include <gtest/gtest.h>

#include <cmath>

#include "engine.hpp"
#include "heating.hpp"
#include "md_fixtures.hpp"

using namespace granular;

// One kick of sqrt(12 xi^2 dt)(u - 1/2) has variance xi^2 dt per component (THEORY.md, section 1);
// after removing the mean of N kicks, (N-1)/N of it. For M = 3N uniform samples the relative
// standard error of the sample variance is sqrt((mu4/sigma^4 - 1)/M) = sqrt(0.8/M) (mu4 = 9/5
// sigma^4 for a uniform); 5 sigma at N = 100000 is 0.6%.
TEST(Heating, KickVarianceIsXiSquaredDt) {
  const std::size_t n = 100000;
  const double xi = 0.7, dt = 0.001;
  md::Particles p(n);
  md::WhiteNoiseHeating heating(xi, dt, 42);
  heating.apply(p, 1);
  double sum2 = 0;
  for (std::size_t i = 0; i < n; ++i)
    sum2 += p.vx[i] * p.vx[i] + p.vy[i] * p.vy[i] + p.vz[i] * p.vz[i];
  const double variance = sum2 / (3.0 * n);
  const double expected = xi * xi * dt * (n - 1.0) / n;
  EXPECT_NEAR(variance / expected, 1.0, 5 * std::sqrt(0.8 / (3.0 * n)));
  EXPECT_EQ(heating.draws(), 3 * n);
}

// Without a potential, T grows as dT/dt = m xi^2 (N-1)/N. With N = 10 the factor is 0.9, so the
// test tells it from 1: T = sum v^2 / 3N after s steps has mean s xi^2 dt (N-1)/N and relative
// standard deviation sqrt(2/(3(N-1))) per replica (chi-square with 3(N-1) degrees of freedom);
// 4000 replicas give 0.0041, and 5 sigma = 2% is well under the 10% being tested.
TEST(Heating, TemperatureGrowsAtXiSquaredTimesNMinus1OverN) {
  const std::size_t n = 10;
  const int steps = 50, replicas = 4000;
  const double xi = 1.0, dt = 0.01;
  double mean_T = 0;
  for (int r = 0; r < replicas; ++r) {
    md::Particles p(n);
    md::WhiteNoiseHeating heating(xi, dt, 1000 + r);
    double work = 0;
    for (int s = 1; s <= steps; ++s) work += heating.apply(p, s);
    double sum2 = 0;
    for (std::size_t i = 0; i < n; ++i)
      sum2 += p.vx[i] * p.vx[i] + p.vy[i] * p.vy[i] + p.vz[i] * p.vz[i];
    EXPECT_NEAR(work, 0.5 * sum2, 1e-12);  // the reported work is the kinetic energy added
    mean_T += sum2 / (3.0 * n) / replicas;
  }
  const double expected = xi * xi * steps * dt * (n - 1.0) / n;
  EXPECT_NEAR(mean_T / expected, 1.0, 5 * std::sqrt(2.0 / (3.0 * (n - 1))) / std::sqrt(replicas));
}

TEST(Heating, CentreOfMassVelocityIsZeroAfterEveryStep) {
  md::Box box(10.0);
  md::Physics physics;
  physics.mu = 0.1;
  physics.xi = 0.5;
  md::Engine engine(fixtures::random_gas(300, box, 1.02, 1.0, 3), box, physics);
  for (int s = 0; s < 200; ++s) {
    engine.step();
    const md::Particles& p = engine.particles();
    double V[3] = {0, 0, 0};
    for (std::size_t i = 0; i < p.size(); ++i) V[0] += p.vx[i], V[1] += p.vy[i], V[2] += p.vz[i];
    for (double c : V) ASSERT_NEAR(c / p.size(), 0.0, 1e-15) << "step " << s;
  }
}

// The noise of a particle is keyed by its tag and the step, not by its slot in memory. (The mean
// removed afterwards is summed in slot order, so the two agree to rounding, not bitwise; runs
// stay bitwise reproducible because the slot order itself is deterministic.)
TEST(Heating, NoiseFollowsTagsNotMemoryOrder) {
  md::Particles a(50), b(50);  // b: a's particles (all at rest) in reversed slots
  for (std::int32_t k = 0; k < 50; ++k) b.tag[static_cast<std::size_t>(k)] = 49 - k;
  md::WhiteNoiseHeating(0.3, 0.01, 9).apply(a, 5);
  md::WhiteNoiseHeating(0.3, 0.01, 9).apply(b, 5);
  for (std::size_t k = 0; k < 50; ++k) EXPECT_NEAR(a.vx[k], b.vx[49 - k], 1e-16);
}
