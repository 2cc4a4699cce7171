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
  p.dt = 0.01;  // the step bias is O(dt^2) in the symmetric readout (SymmetricReadout... below)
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
// T (measured: 1.1, 1.3 and 0.7 sigma). The samples' symmetric readout leaves no allowance for
// the step: the plain end-of-step readout had needed 2e-3 relative (its bias is 6e-4 relative at
// dt = 0.01 and e = 0.8; see SymmetricReadoutRemovesTheFirstOrderStepBias). The energy lost in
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
    EXPECT_NEAR(r.temperature.value / Ts, 1.0, 5 * r.temperature.error / Ts) << "e = " << e;
    EXPECT_NEAR(r.energy_loss_rate / r.predicted_loss_rate, 1.0, 0.005) << "e = " << e;
    EXPECT_LT(r.max_momentum, 0.05 * std::sqrt(r.temperature.value))
        << "mean velocity removed at samples";
  }
}

// The step's bias. A molecule has a step's noise before its collisions of that step, so the gas
// at the end of a step sits at the bottom of the sawtooth that heating and cooling draw, lower by
// xi^2 dt (N-1)/N / 2 than the time average: the plain readout's T_s falls linearly with dt. The
// symmetric readout (half a step of noise more, DsmcParams::symmetric_readout) is the state of
// the splitting N(dt/2) C N(dt/2), whose error is O(dt^2). At dt = 0.5 mean free times, 25 times
// the usual bound, the symmetric T_s and a2 agree with dt = 0.01 within 5 sigma; the plain
// readout is lower by the sawtooth's half height (0.0157, 3% of T_s, 20 sigma) within 5 sigma.
// Without the half step in the sample the first check fails; with a whole step, the second.
TEST(Dsmc, SymmetricReadoutRemovesTheFirstOrderStepBias) {
  auto run = [](double dt, bool symmetric) {
    DsmcParams p = quick(0.8, DsmcHeating::kWhiteNoise);
    p.particles = 10000;
    p.time = 1000;
    p.dt = dt;
    p.symmetric_readout = symmetric;
    return std::make_pair(p, run_dsmc(p, {0.8}));
  };
  const auto [fine_p, fine] = run(0.01, true);
  const auto [coarse_p, coarse] = run(0.5, true);
  const auto [plain_p, plain] = run(0.5, false);
  auto sigma = [](const Estimate& a, const Estimate& b) { return std::hypot(a.error, b.error); };
  EXPECT_NEAR(coarse.temperature.value, fine.temperature.value,
              5 * sigma(coarse.temperature, fine.temperature));
  EXPECT_NEAR(coarse.a2.value, fine.a2.value, 5 * sigma(coarse.a2, fine.a2));
  const double half_height = plain_p.xi * plain_p.xi * plain_p.dt * plain.mean_free_time *
                             (plain_p.particles - 1.0) / plain_p.particles / 2;
  EXPECT_NEAR(fine.temperature.value - plain.temperature.value, half_height,
              5 * sigma(fine.temperature, plain.temperature))
      << "half height " << half_height;
}

// Only the kicks' variance matters (THEORY.md, section 4): the MD's uniform kicks, applied to
// every molecule at every step, and Gaussian kicks rescaled to a fixed energy (Montanero-Santos)
// give the lazy Gaussian noise's T_s and a2 within 5 sigma. N = 2000 keeps the 3 N draws per step
// affordable: a2 to about 5e-4, T_s to 0.1%.
TEST(Dsmc, OnlyTheKicksVarianceMatters) {
  auto run = [](DsmcKicks kicks) {
    DsmcParams p = quick(0.8, DsmcHeating::kWhiteNoise);
    p.particles = 2000;
    p.time = 2000;
    p.dt = 0.02;
    p.kicks = kicks;
    return run_dsmc(p, {0.8});
  };
  const auto lazy = run({});
  for (const DsmcKicks kicks : {DsmcKicks{true, false}, DsmcKicks{false, true}}) {
    const auto r = run(kicks);
    const std::string which = kicks.uniform ? "uniform" : "fixed energy";
    EXPECT_NEAR(r.temperature.value, lazy.temperature.value,
                5 * std::hypot(r.temperature.error, lazy.temperature.error))
        << which;
    EXPECT_NEAR(r.a2.value, lazy.a2.value, 5 * std::hypot(r.a2.error, lazy.a2.error)) << which;
  }
}

// The pooled VDF of c_x = v_x / sqrt(2T) against the Sonine-corrected Gaussian of the run's own
// a2 and a3. The 3D expansion f = f_MB (1 + a2 S2(c^2) + a3 S3(c^2)) has as its one-component
// marginal phi(c) (1 + a2 L2(c^2) + a3 L3(c^2)) with the Laguerre polynomials of index -1/2,
// L2(x) = x^2/2 - 3x/2 + 3/8 and L3(x) = -x^3/6 + 5x^2/4 - 15x/8 + 5/16 (the generating function
// (1-t)^(-a-1) exp(-xt/(1-t)) loses one half of a per marginalised dimension), phi(c) =
// exp(-c^2)/sqrt(pi). Bins with at least 100 expected counts; Pearson's chi^2 is within 5 sigma
// of its dof (mean dof, sd sqrt(2 dof); the VDF samples are 16 mean free times apart, so the
// counts are close to independent). At e = 0.8 the same counts reject the plain Gaussian by more
// than 5 sigma (expected excess about a2^2 0.375 n = 240), which shows that the histogram
// resolves the non-Gaussian shape; the elastic gas's counts are Gaussian. Measured: chi^2 = 32
// (Sonine, 58 dof), 303 (Gaussian, 58 dof) and 31 (elastic, 54 dof). The chi^2 sit below their
// dof because each sample's scale sqrt(2T) is its own: its second moment is fixed, and the
// counts vary less than independent ones.
double pearson_chi2(const DsmcResult& r, double a2, double a3, int& dof) {
  const double width = r.vdf_centres[1] - r.vdf_centres[0];
  auto marginal = [&](double c) {
    const double x = c * c;
    const double l2 = x * x / 2 - 1.5 * x + 0.375;
    const double l3 = -x * x * x / 6 + 1.25 * x * x - 1.875 * x + 0.3125;
    return std::exp(-x) / std::sqrt(M_PI) * (1 + a2 * l2 + a3 * l3);
  };
  double chi2 = 0;
  dof = 0;
  for (std::size_t k = 0; k < r.vdf_centres.size(); ++k) {
    // Simpson's rule on the bin (the integrand is smooth on this scale).
    const double lo = r.vdf_centres[k] - width / 2, hi = lo + width;
    double integral = 0;
    constexpr int kPieces = 8;
    for (int q = 0; q <= kPieces; ++q) {
      const double w = q == 0 || q == kPieces ? 1 : q % 2 ? 4 : 2;
      integral += w * marginal(lo + (hi - lo) * q / kPieces);
    }
    const double expected = r.vdf_values * integral * (hi - lo) / (3 * kPieces);
    if (expected < 100) continue;
    const double observed = r.vdf_density[k] * r.vdf_values * width;
    chi2 += (observed - expected) * (observed - expected) / expected;
    ++dof;
  }
  return chi2;
}

TEST(Dsmc, VdfIsTheSonineCorrectedGaussianOfItsOwnCoefficients) {
  DsmcParams heated = quick(0.8, DsmcHeating::kWhiteNoise);
  heated.time = 2000;
  const auto r = run_dsmc(heated, {0.8});
  int dof = 0;
  const double sonine = pearson_chi2(r, r.a2.value, r.a3.value, dof);
  EXPECT_LT(sonine, dof + 5 * std::sqrt(2.0 * dof)) << "dof " << dof;
  const double gaussian = pearson_chi2(r, 0, 0, dof);
  EXPECT_GT(gaussian, dof + 5 * std::sqrt(2.0 * dof)) << "dof " << dof;

  const auto elastic = run_dsmc(quick(1.0, DsmcHeating::kNone), {1.0});
  EXPECT_LT(pearson_chi2(elastic, 0, 0, dof), dof + 5 * std::sqrt(2.0 * dof)) << "dof " << dof;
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
