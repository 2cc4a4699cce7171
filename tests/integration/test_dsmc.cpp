// DSMC of inelastic hard spheres against kinetic theory (THEORY.md, section 4).
#include <gtest/gtest.h>

#include <cmath>

#include "dsmc.hpp"
#include "sonine.hpp"

using namespace granular::kinetic;

namespace {

// 20000 particles for 600 mean free times: 6e6 collisions, a2 to ~3e-4 (block errors over 20
// blocks of 30 mean free times, far longer than a2's correlation time of a few collisions).
DsmcParams quick(double e, DsmcHeating heating) {
  DsmcParams p;
  p.particles = 20000;
  p.restitution = e;
  p.heating = heating;
  p.xi = 0.25;
  p.time = 600;
  p.burn_in = 40;
  p.dt = 0.01;  // <= 0.02 mean free times: the step bias on a2 is then ~1.5e-4 (0.04 gives -6e-4)
  return p;
}

}  // namespace

// At e = 1 (no heating) the gas stays in equilibrium: a2, a3 within 5 sigma of 0, and the
// collision frequency equals Enskog's 4 sqrt(pi) n sigma^2 sqrt(T) (chi = 1) within 0.5%
// (6e6 collisions: Poisson error 4e-4 relative).
TEST(Dsmc, ElasticGasIsMaxwellianWithEnskogCollisionFrequency) {
  const auto r = run_dsmc(quick(1.0, DsmcHeating::kNone), {1.0});
  EXPECT_LT(std::abs(r.a2.value), 5 * r.a2.error + 1e-12) << r.a2.value << " +- " << r.a2.error;
  EXPECT_LT(std::abs(r.a3.value), 5 * r.a3.error + 1e-12) << r.a3.value << " +- " << r.a3.error;
  EXPECT_NEAR(r.collision_rate / r.enskog_rate, 1.0, 0.005);
  EXPECT_EQ(r.energy_loss_rate, 0.0);
}

// White-noise steady states against the second Sonine approximation (within 1e-3, the issue's
// bound; our statistical errors are ~3e-4), and a2's sign on both sides of e = 1/sqrt(2): a2 > 0
// at e = 0.5, < 0 at 0.8 and 0.95. The steady temperature obeys T_s = (m xi^2 / k)^{2/3} with the
// dilute k = (1-e^2)/3 4 sqrt(pi) n sigma^2 (1 + 3 a2/16) at the measured a2, within 5 sigma of
// T plus 2e-3 relative for the O(dt) splitting of noise and collisions. The energy lost in
// collisions equals (3/2) zeta T with zeta = (1-e^2)/3 omega (1 + 3 a2/16), within 0.5%.
TEST(Dsmc, WhiteNoiseSteadyStatesMatchSecondSonineTheory) {
  for (double e : {0.5, 0.8, 0.95}) {
    const DsmcParams p = quick(e, DsmcHeating::kWhiteNoise);
    const auto r = run_dsmc(p, {e});
    const auto theory = second_sonine_white_noise(e);
    EXPECT_NEAR(r.a2.value, theory.a2, 1e-3) << "e = " << e;
    EXPECT_NEAR(r.a3.value, theory.a3, 1e-3) << "e = " << e;
    if (e < 1 / std::sqrt(2.0)) {
      EXPECT_GT(r.a2.value, 5 * r.a2.error) << "e = " << e;
    } else {
      EXPECT_LT(r.a2.value, -5 * r.a2.error) << "e = " << e;
    }
    const double k =
        (1 - e * e) / 3.0 * 4 * std::sqrt(M_PI) * p.density * (1 + 3 * r.a2.value / 16);
    const double Ts = std::pow(p.xi * p.xi * (p.particles - 1.0) / p.particles / k, 2.0 / 3.0);
    EXPECT_NEAR(r.temperature.value / Ts, 1.0, 5 * r.temperature.error / Ts + 2e-3) << "e = " << e;
    EXPECT_NEAR(r.energy_loss_rate / r.predicted_loss_rate, 1.0, 0.005) << "e = " << e;
    EXPECT_LT(r.max_momentum, 0.05 * std::sqrt(r.temperature.value))
        << "mean velocity removed at samples";
  }
}

// A binary collision conserves momentum exactly and loses (1-e^2)/4 (n.g)^2 of energy.
TEST(Dsmc, CollisionsConserveMomentumAndLoseTheStatedEnergy) {
  for (std::uint64_t seed = 1; seed < 200; ++seed) {
    std::array<double, 3> vi = {0.3 * seed, -1.0, 0.5}, vj = {-0.2, 0.4 * std::sin(seed), 1.5};
    const auto pi = vi, pj = vj;
    const double before = 0.5 * (vi[0] * vi[0] + vi[1] * vi[1] + vi[2] * vi[2] + vj[0] * vj[0] +
                                 vj[1] * vj[1] + vj[2] * vj[2]);
    const double lost = collide_pair({0.7}, vi, vj, seed);
    for (int a = 0; a < 3; ++a) EXPECT_NEAR(vi[a] + vj[a], pi[a] + pj[a], 1e-12);
    const double after = 0.5 * (vi[0] * vi[0] + vi[1] * vi[1] + vi[2] * vi[2] + vj[0] * vj[0] +
                                vj[1] * vj[1] + vj[2] * vj[2]);
    EXPECT_NEAR(before - after, lost, 1e-12);
    EXPECT_GE(lost, 0.0);
  }
}

// Hard cases: e -> 0 runs to the end without NaN; N = 10 works; a g_max far too low is raised
// when faster pairs appear, and the collision rate still matches Enskog (the early
// under-counting is confined to the burn-in).
TEST(Dsmc, HardCasesStayFiniteAndBounded) {
  DsmcParams p = quick(0.05, DsmcHeating::kWhiteNoise);
  p.particles = 5000;
  p.time = 200;
  const auto r = run_dsmc(p, {0.05});
  EXPECT_TRUE(std::isfinite(r.a2.value) && std::isfinite(r.temperature.value));
  EXPECT_GT(r.a2.value, 0.05);  // strongly non-Gaussian at e -> 0 (first Sonine: 0.066)

  DsmcParams tiny = quick(0.8, DsmcHeating::kWhiteNoise);
  tiny.particles = 10;
  tiny.time = 2000;
  const auto t = run_dsmc(tiny, {0.8});
  EXPECT_TRUE(std::isfinite(t.a2.value));
  EXPECT_GT(t.collisions, 0);

  DsmcParams low = quick(1.0, DsmcHeating::kNone);
  low.initial_g_max = 0.05;
  const auto l = run_dsmc(low, {1.0});
  EXPECT_GT(l.g_max_updates, 0);
  EXPECT_GT(l.g_max, 4.0 * std::sqrt(2.0));
  EXPECT_NEAR(l.collision_rate / l.enskog_rate, 1.0, 0.01);

  DsmcParams bad = quick(0.8, DsmcHeating::kWhiteNoise);
  bad.restitution = 1.5;
  EXPECT_THROW(run_dsmc(bad, {1.5}), std::invalid_argument);
}

// Free cooling is held between 0.9 T0 and T0 by rescaling whenever the tracked energy falls
// below 0.9 E0. Each rescaling must start from the gas's own energy: from the running sum alone,
// the sum's rounding error is multiplied by about 1.1 at every rescaling, and within 400 mean
// free times (about 380 rescalings at e = 0.8) the temperature had left the band, down to 0.02.
TEST(Dsmc, FreeCoolingStaysInItsTemperatureBand) {
  DsmcParams p = quick(0.8, DsmcHeating::kNone);
  p.particles = 2000;
  p.time = 400;
  p.sample_every = 2;
  const auto r = run_dsmc(p, {0.8});
  for (const auto& sample : r.series) {
    EXPECT_GE(sample[1], 0.9 * p.temperature * (1 - 1e-9)) << "t = " << sample[0];
    EXPECT_LE(sample[1], p.temperature * (1 + 1e-9)) << "t = " << sample[0];
  }
}

// First and second Sonine theory: the published van Noije-Ernst values and the sign change at
// e = 1/sqrt(2) (checks the +30 in the denominator; the -30 typo gives different numbers).
TEST(SonineTheory, FirstAndSecondApproximations) {
  EXPECT_NEAR(a2_first_sonine_white_noise(1 / std::sqrt(2.0)), 0.0, 1e-15);
  EXPECT_NEAR(a2_first_sonine_white_noise(0.5), 16 * 0.5 * 0.5 / (241 - 88.5 + 30 * 0.25 * 0.5),
              1e-15);
  EXPECT_NEAR(a2_first_sonine_cooling(0.5), 16 * 0.5 * 0.5 / (81 - 8.5 + 30 * 0.25 * 0.5), 1e-15);
  EXPECT_EQ(second_sonine_white_noise(1.0).a2, 0.0);
  EXPECT_GT(second_sonine_white_noise(0.5).a2, 0.0);
  EXPECT_LT(second_sonine_white_noise(0.9).a2, 0.0);
}
