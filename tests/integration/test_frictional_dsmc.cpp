// DSMC of the frictional gas with the true binary collision (from the tabulated map).
#include <gtest/gtest.h>

#include <cmath>
#include <numbers>
#include <stdexcept>

#include "binary_collision.hpp"
#include "collision_map.hpp"
#include "diffusion_fit.hpp"
#include "dsmc.hpp"

using namespace granular::kinetic;

// The map reproduces the exact collision to its interpolation error; 48 x 48 nodes in
// (log w, b) give ~3e-3 on the exit speed at the cell centres, where bilinear error peaks.
TEST(CollisionMap, InterpolatesTheExactCollision) {
  const CollisionMap map(FrictionalPair{});
  EXPECT_LT(map.interpolation_error(100, 5), 1e-2);
  const auto head_on = map.exit_fractions(2.0, 0.0);
  EXPECT_NEAR(head_on[0] * head_on[0] + head_on[1] * head_on[1], 0.9 / 1.1,
              1e-3);  // e^2 = (1-mu)/(1+mu)
}

// The frictional gas in DSMC, heated by white noise at phi = 0.1 (dilute: chi = 1). Candidates
// are accepted with g/g_max over the cross-section pi R2^2, so the encounter rate must equal
// 4 sqrt(pi) n R2^2 sqrt(T) (N-1)/N within 0.5% (5e6 encounters: Poisson error 5e-4); the energy
// lost in collisions must match (3/2) k(T) T^{3/2} with the binary-collision k within 1%
// (interpolation error 3e-3 in exit speed, 6e-3 in energy). Its a2 is the frictional gas's own:
// measured -0.0146 +- 0.0004, below IHS at the paper's e = sqrt(1 - mu) (-0.0097 +- 0.0006),
// so the analogy misses it by many sigma.
TEST(FrictionalDsmc, EncounterRateEnergyLossAndItsOwnSonineCoefficient) {
  const CollisionMap map(FrictionalPair{});
  DsmcParams p;
  p.particles = 20000;
  p.density = 6 * 0.1 / std::numbers::pi;
  p.xi = 0.25;
  p.time = 400;
  p.burn_in = 40;
  const auto r = run_dsmc(p, map);
  EXPECT_NEAR(r.collision_rate / r.enskog_rate, 1.0, 0.005);
  EXPECT_NEAR(r.energy_loss_rate / r.predicted_loss_rate, 1.0, 0.01);
  EXPECT_LT(r.a2.value, -0.005);
  DsmcParams q = p;
  q.restitution = std::sqrt(0.9);
  const auto ihs = run_dsmc(q, InelasticHardSpheres{q.restitution});
  EXPECT_LT(r.a2.value - ihs.a2.value, -5 * std::hypot(r.a2.error, ihs.a2.error));
  EXPECT_LT(r.max_momentum, 0.05 * std::sqrt(r.temperature.value));
}

// The frictional gas's self-diffusion: each molecule's integrated velocity (kicks every step, so
// the velocity holds them all) spreads with the D that the exact collision's momentum transfer
// gives in the first Chapman-Enskog approximation at the gas's own T, chi = 1 for the
// Boltzmann gas. Measured 1.006 and 0.998 (seeds 3 and 4, error 1.1% each), so the first
// approximation is good to 1% here and MD's 10% above it (README, validation) lies beyond the
// Boltzmann gas: Enskog's contact value and correlated collisions. Four standard errors of D.
TEST(FrictionalDsmc, SelfDiffusionIsTheFirstChapmanEnskogApproximation) {
  const FrictionalPair pair;
  const CollisionMap map(pair);
  DsmcParams p;
  p.particles = 20000;
  p.density = 6 * 0.1 / std::numbers::pi;
  p.xi = 0.4;
  p.kicks.uniform = true;
  p.track_displacements = true;
  p.time = 300;
  p.burn_in = 50;
  p.seed = 3;
  const auto r = run_dsmc(p, map);
  ASSERT_GT(r.msd.size(), 100u);
  const auto fit =
      granular::validate::diffusion_from_msd(r.msd_t, r.msd, 0.5 * r.msd_t.back(), p.particles);
  const double D = binary_self_diffusion(pair, p.density, 1.0, r.temperature.value);
  EXPECT_NEAR(fit.D / D, 1.0, 4 * fit.error / D) << fit.D << " +- " << fit.error << " vs " << D;
  // Lazy kicks are not yet in the velocities: such a run is refused by name.
  DsmcParams lazy = p;
  lazy.kicks.uniform = false;
  EXPECT_THROW(run_dsmc(lazy, map), std::invalid_argument);
}
