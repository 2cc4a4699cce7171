// The Sonine estimator at the edges: N = 1 and T = 0 are refused; N = 2 and N = 10 are exact.
#include <gtest/gtest.h>

#include <cmath>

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
