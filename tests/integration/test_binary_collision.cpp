// The exact binary frictional collision and the cooling constant it implies.
#include <gtest/gtest.h>

#include <cmath>
#include <numbers>

#include <gsl/gsl_errno.h>
#include <gsl/gsl_integration.h>
#include <gsl/gsl_roots.h>

#include "binary_collision.hpp"
#include "enskog.hpp"
#include "gsl_handles.hpp"

using namespace granular::kinetic;

namespace {

double shell(const FrictionalPair& p, double r) {
  if (r >= p.R2) return 0;
  const double q = (p.R2 - r) / (r - p.R1);
  return p.V0 * q * q;
}

// Classical deflection chi = pi - 2 b integral_{r_min}^inf dr / (r^2 sqrt(1 - b^2/r^2 - V/E)),
// E = (m/4) w^2 (reduced mass m/2); the part beyond R2 is arcsin(b/R2). The inner integral has
// an inverse-square-root end point at r_min, which GSL's qags extrapolation handles.
double deflection_integral(const FrictionalPair& p, double w, double b) {
  const double E = 0.25 * w * w;
  auto radicand = [&](double r) { return 1 - b * b / (r * r) - shell(p, r) / E; };
  // r_min: the root of the radicand in (R1, R2), by bisection (the radicand rises with r).
  double lo = p.R1 * (1 + 1e-12), hi = p.R2;
  for (int it = 0; it < 200; ++it) {
    const double mid = 0.5 * (lo + hi);
    (radicand(mid) > 0 ? hi : lo) = mid;
  }
  const double r_min = hi;
  auto f = [&](double r) { return b / (r * r * std::sqrt(std::max(radicand(r), 1e-300))); };
  const IntegrationWorkspaceHandle ws(gsl_integration_workspace_alloc(1000));
  gsl_function fn{[](double x, void* q) { return (*static_cast<decltype(f)*>(q))(x); }, &f};
  double inner = 0, err = 0;
  gsl_integration_qags(&fn, r_min, p.R2, 0, 1e-10, 1000, ws.get(), &inner, &err);
  return std::numbers::pi - 2 * (std::asin(b / p.R2) + inner);
}

}  // namespace

// Without friction the collision is elastic to the integrator's tolerance, angular momentum is
// conserved (the exit impact parameter equals b), and the deflection angle matches the classical
// deflection integral by quadrature.
TEST(BinaryCollision, FrictionlessIsElasticAndMatchesTheDeflectionIntegral) {
  FrictionalPair p;
  p.mu = 0;
  for (double w : {1.0, 3.0})
    for (double b : {0.1, 0.5, 0.9, 1.05}) {
      const auto o = collide_exactly(p, w, b);
      EXPECT_NEAR(o.energy_lost, 0.0, 1e-8 * w * w) << "w = " << w << ", b = " << b;
      const double exit_b = std::abs(o.exit_x * o.exit_gy - o.exit_y * o.exit_gx) / o.exit_speed;
      EXPECT_NEAR(exit_b, b, 1e-8);
      EXPECT_NEAR(o.deflection, deflection_integral(p, w, b), 1e-6) << "w = " << w << ", b = " << b;
    }
}

// Time reversal at mu = 0: restarting from the exit with the velocity reversed retraces the path,
// so a pair that enters at the reversed exit state leaves where the first one came in; in the
// frame of the collision that is: same speed, same impact parameter, same deflection.
TEST(BinaryCollision, FrictionlessCollisionIsTimeReversible) {
  FrictionalPair p;
  p.mu = 0;
  const auto forward = collide_exactly(p, 2.0, 0.7);
  const double exit_b =
      std::abs(forward.exit_x * forward.exit_gy - forward.exit_y * forward.exit_gx) /
      forward.exit_speed;
  const auto back = collide_exactly(p, forward.exit_speed, exit_b);
  EXPECT_NEAR(back.exit_speed, 2.0, 1e-8);
  EXPECT_NEAR(back.deflection, forward.deflection, 1e-8);
  EXPECT_NEAR(back.contact_time, forward.contact_time,
              0.02 * forward.contact_time);  // output grid: 1% of the crossing time
}

// Head-on restitution is exact for any repulsive shell: on approach friction adds to the
// repulsion, (m/4) w^2 = (1 + mu) V(r_c); on departure it subtracts, (m/4) w'^2 = (1 - mu) V(r_c);
// hence e^2 = w'^2 / w^2 = (1 - mu)/(1 + mu), whatever V, w and the closest approach. The friction
// ramp below g = 1e-3 w at the turning point costs ~1e-7.
TEST(BinaryCollision, HeadOnRestitutionIsExact) {
  for (double mu : {0.05, 0.1, 0.3})
    for (double w : {0.5, 2.0, 8.0}) {
      FrictionalPair p;
      p.mu = mu;
      const auto o = collide_exactly(p, w, 0.0);
      EXPECT_NEAR(o.exit_speed * o.exit_speed / (w * w), (1 - mu) / (1 + mu), 1e-6)
          << "mu = " << mu << ", w = " << w;
      EXPECT_NEAR(shell(p, o.closest_approach), 0.25 * w * w / (1 + mu),
                  0.01 * 0.25 * w * w);  // output grid resolution
    }
}

// Up to mu -> 1 every collision ends: a pair at rest in the shell feels (1 - mu)|F^n| outward.
// Near the bound the head-on law still holds (e^2 = 0.0050 at mu = 0.99) and oblique pairs leave
// too. At mu >= 1 the head-on pair stops at its turning point for good, so the call is refused
// rather than left to integrate a pair that never leaves (it had run for minutes inside k's
// integrals at mu = 1.5).
TEST(BinaryCollision, CollisionsEndOnlyBelowMuOne) {
  for (double mu : {0.9, 0.99}) {
    FrictionalPair p;
    p.mu = mu;
    for (double w : {0.5, 2.0}) {
      const auto head_on = collide_exactly(p, w, 0.0);
      EXPECT_NEAR(head_on.exit_speed * head_on.exit_speed / (w * w), (1 - mu) / (1 + mu), 1e-6)
          << "mu = " << mu << ", w = " << w;
      for (double b : {0.3, 0.8, 1.05}) {
        const auto o = collide_exactly(p, w, b);
        EXPECT_GT(o.energy_lost, 0.0) << mu << " " << w << " " << b;
        EXPECT_LT(o.energy_lost, 0.25 * w * w) << mu << " " << w << " " << b;  // it leaves moving
      }
    }
  }
  EXPECT_TRUE(collisions_end(0.0) && collisions_end(0.999));
  for (double mu : {1.0, 1.5, -0.1}) {
    EXPECT_FALSE(collisions_end(mu)) << mu;
    FrictionalPair p;
    p.mu = mu;
    EXPECT_THROW(collide_exactly(p, 2.0, 0.0), std::invalid_argument) << mu;
  }
}

// Friction always removes energy, and grazing collisions (b -> R2) fade smoothly to zero loss.
TEST(BinaryCollision, FrictionRemovesEnergyAndGrazingIsSmooth) {
  FrictionalPair p;
  for (double w : {0.3, 1.0, 4.0})
    for (int k = 0; k <= 10; ++k)
      EXPECT_GT(collide_exactly(p, w, 0.1 * k).energy_lost, 0.0) << w << " " << 0.1 * k;
  double previous = collide_exactly(p, 2.0, 1.09).energy_lost;
  for (double gap : {1e-3, 1e-5, 1e-7, 1e-9}) {
    const double loss = collide_exactly(p, 2.0, p.R2 - gap).energy_lost;
    EXPECT_GT(loss, 0.0);
    EXPECT_LT(loss, previous);
    previous = loss;
  }
  EXPECT_THROW(collide_exactly(p, 2.0, 1.1), std::invalid_argument);
  EXPECT_THROW(collide_exactly(p, 0.0, 0.5), std::invalid_argument);
}

// The cooling constant from the exact collision, at phi = 0.10 with Carnahan-Starling chi: it is
// several times the paper's heuristic (mu/3) omega/sqrt(T0), and depends on T only weakly. Its
// value against MD free cooling (k_MD = 0.2605 in the quick campaign; 4% above) is the
// validator's law cooling_constant_vs_binary.
TEST(BinaryCoolingConstant, IsSeveralTimesTheHeuristicAndNearlyIndependentOfT) {
  const FrictionalPair p;
  const double n = 6 * 0.1 / std::numbers::pi, chi = chi_carnahan_starling(0.1);
  const double k1 = binary_cooling_constant(p, n, chi, 1.0),
               k03 = binary_cooling_constant(p, n, chi, 0.3);
  const double heuristic = heuristic_cooling_constant(0.1, n, 1.0, chi);
  EXPECT_GT(k1 / heuristic, 3.0);
  EXPECT_LT(k1 / heuristic, 6.0);
  EXPECT_NEAR(k03 / k1, 1.0, 0.05);
}

// Without friction the momentum-transfer cross-section is the transport cross-section
// integral 2 pi b (1 - cos chi) db of the classical deflection, by quadrature.
TEST(MomentumTransfer, FrictionlessIsTheTransportCrossSection) {
  FrictionalPair p;
  p.mu = 0;
  const double w = 2.0;
  auto integrand = [&](double b) {
    return 2 * std::numbers::pi * b * (1 - std::cos(deflection_integral(p, w, b)));
  };
  const IntegrationWorkspaceHandle ws(gsl_integration_workspace_alloc(1000));
  gsl_function fn{[](double x, void* q) { return (*static_cast<decltype(integrand)*>(q))(x); },
                  &integrand};
  double transport = 0, err = 0;
  // The nested quadrature's own rounding stops qags's extrapolation short of 1e-8; its estimate
  // `err` is checked instead of the status.
  gsl_set_error_handler_off();
  gsl_integration_qags(&fn, 0.0, p.R2 * (1 - 1e-9), 0, 1e-8, 1000, ws.get(), &transport, &err);
  ASSERT_LT(err, 1e-6 * transport);
  EXPECT_NEAR(momentum_transfer_cross_section(p, w) / transport, 1.0, 1e-5);
}

// A stiff shell (V0 = 1e4: the turning point lies within 1e-3 of R2 at T = 1) is a hard sphere
// of diameter R2, whose transport cross-section is pi R2^2 and whose first Chapman-Enskog self-
// diffusion coefficient is Enskog's 3 / (8 n chi sigma^2) sqrt(T / pi). The turning point's
// 0.1% inside R2 raises D by about 0.2%.
TEST(BinarySelfDiffusion, StiffShellIsEnskogsHardSphere) {
  const FrictionalPair stiff{1e4, 1.0, 1.1, 0.0};
  const double sigma2 = stiff.R2 * stiff.R2;
  EXPECT_NEAR(momentum_transfer_cross_section(stiff, 2.0) / (std::numbers::pi * sigma2), 0.998,
              0.002);
  const double n = 6 * 0.1 / std::numbers::pi, chi = chi_carnahan_starling(0.1), T = 1.0;
  const double enskog = 3.0 / (8.0 * n * chi * sigma2) * std::sqrt(T / std::numbers::pi);
  const double D = binary_self_diffusion(stiff, n, chi, T);
  EXPECT_GT(D / enskog, 1.0);
  EXPECT_LT(D / enskog, 1.006);
}

// At low T the shell is nearly hard: with s = r - R1 = w / (1 + q), w = R2 - R1, and a = V0 / T,
// d - R1 = w integral_0^inf 2 a q e^{-a q^2} / (1 + q) dq (by parts), and expanding 1 / (1 + q)
// gives the asymptotic series w sum_k (-1)^k Gamma(1 + k/2) a^{-k/2}. At a = 1000, six terms
// leave an error of about the seventh, 6e-9 w; the quadrature must match them to 1e-8 w. At higher
// T the diameter falls monotonically towards R1, and stays inside (R1, R2).
TEST(BarkerHendersonDiameter, MatchesTheLowTemperatureSeriesAndShrinksWithT) {
  const FrictionalPair pair{10.0, 1.0, 1.1, 0.1};
  const double w = pair.R2 - pair.R1, a = pair.V0 / 0.01;
  double series = 0;
  for (int k = 0; k < 6; ++k)
    series += std::pow(-1.0, k) * std::tgamma(1 + 0.5 * k) * std::pow(a, -0.5 * k);
  EXPECT_NEAR(barker_henderson_diameter(pair, 0.01), pair.R1 + w * series, 1e-8 * w);
  double last = pair.R2;
  for (double T : {0.1, 0.3, 1.0, 3.0, 10.0, 100.0}) {
    const double d = barker_henderson_diameter(pair, T);
    EXPECT_LT(d, last) << "T = " << T;
    EXPECT_GT(d, pair.R1) << "T = " << T;
    last = d;
  }
  // The paper's shell at T = 0.3: a midpoint rule on 4e5 intervals gives 1.0870997.
  EXPECT_NEAR(barker_henderson_diameter(pair, 0.3), 1.0870997, 1e-6);
  EXPECT_THROW(barker_henderson_diameter(pair, 0.0), std::invalid_argument);
}
