// Conservation laws of the integrator and the energy accounting of friction and heating.
#include <gtest/gtest.h>

#include <cmath>

#include "md_fixtures.hpp"

using namespace granular;

namespace {

std::array<double, 3> momentum(const md::Particles& p) {
  std::array<double, 3> P{};
  for (std::size_t i = 0; i < p.size(); ++i) P[0] += p.vx[i], P[1] += p.vy[i], P[2] += p.vz[i];
  return P;
}

md::Physics physics_with(std::optional<double> mu, std::optional<double> xi, double dt = 0.0005) {
  md::Physics ph;
  ph.mu = mu;
  ph.xi = xi;
  ph.dt = dt;
  return ph;
}

}  // namespace

// Pair forces (conservative and friction) cancel pair by pair, so P stays at its initial zero up
// to rounding: N |v| eps per step, ~1e-13 after 2000 steps; the bound 1e-10 leaves room.
TEST(Conservation, MomentumWithoutHeating) {
  md::Box box;
  md::Particles p = fixtures::relaxed_fluid(2000, 0.3, 1.0, 1.0, 3, box);
  md::Engine engine(std::move(p), box, physics_with(0.1, std::nullopt));
  engine.run_steps(2000);
  for (double c : momentum(engine.particles())) EXPECT_NEAR(c, 0.0, 1e-10);
}

// Velocity Verlet conserves a shadow energy: at dt = 0.0005 and phi = 0.40 (N = 4000, T = 1) the
// measured excursion of E over 20 time units is 2.6e-5 of E = 1.5, with no visible drift. The
// stated bound is |E(t) - E(0)| < 1e-4 E(0) over t = 10, at 4x the measured excursion; a wrong
// force (say a factor 1.01 off -dV/dr) breaks it by orders of magnitude. The same bound holds
// with the adaptive skin (it settles near 0.08 here, rebuilding about every 18 steps): a list
// that missed a pair entering the shell would kick the energy by the shell's work.
TEST(Conservation, EnergyAtPhi040WithoutFrictionOrHeating) {
  md::Box box;
  const md::Particles p = fixtures::relaxed_fluid(4000, 0.40, 1.0, 2.0, 5, box);
  for (const bool adaptive : {false, true}) {
    md::Physics physics = physics_with(std::nullopt, std::nullopt);
    physics.adaptive_skin = adaptive;
    md::Engine engine(p, box, physics);
    const double E0 = fixtures::total_energy(engine);
    double worst = 0;
    for (int k = 0; k < 100; ++k) {
      engine.run_steps(200);
      worst = std::max(worst, std::abs(fixtures::total_energy(engine) - E0));
    }
    EXPECT_LT(worst, 1e-4 * E0) << "energy excursion over t = 10, adaptive skin " << adaptive;
    if (adaptive) {
      EXPECT_LT(engine.neighbor_list().skin(), 0.12) << "the skin did not adapt";
    }
  }
}

// Without dissipation velocity Verlet is time-reversible: run forward, flip v, run the same number
// of steps, and the start returns. Chaos amplifies rounding by ~e^{lambda t}; over 400 steps
// (t = 0.2, a few collisions per particle) the return is good to ~1e-9.
TEST(Conservation, VelocityVerletIsTimeReversible) {
  md::Box box;
  md::Particles p = fixtures::relaxed_fluid(1000, 0.3, 1.0, 1.0, 11, box);
  md::Engine forward(p, box, physics_with(std::nullopt, std::nullopt));
  md::Particles start = forward.particles();
  forward.run_steps(400);
  md::Particles mid = forward.particles();
  for (std::size_t i = 0; i < mid.size(); ++i)
    mid.vx[i] = -mid.vx[i], mid.vy[i] = -mid.vy[i], mid.vz[i] = -mid.vz[i];
  md::Engine back(std::move(mid), box, physics_with(std::nullopt, std::nullopt));
  back.run_steps(400);
  const md::Particles& end = back.particles();
  std::vector<std::size_t> slot(end.size());
  for (std::size_t i = 0; i < end.size(); ++i) slot[end.tag[i]] = i;
  double worst = 0;
  for (std::size_t i = 0; i < start.size(); ++i) {
    const std::size_t j = slot[start.tag[i]];
    const double dx = box.minimum_image(end.x[j] - start.x[i]);
    worst = std::max(worst, std::abs(dx) + std::abs(end.vx[j] + start.vx[i]));
  }
  EXPECT_LT(worst, 1e-7);
}

// Friction never adds energy: with mu > 0 and no heating, E_kin + E_pot sampled every 0.05 never
// rises by more than the conservative integration excursion (the previous test's 1e-4 E).
TEST(Friction, NeverAddsEnergy) {
  md::Box box;
  md::Particles p = fixtures::relaxed_fluid(2000, 0.3, 1.0, 1.0, 13, box);
  md::Engine engine(std::move(p), box, physics_with(0.1, std::nullopt));
  double previous = fixtures::total_energy(engine);
  const double E0 = previous;
  for (int k = 0; k < 100; ++k) {
    engine.run_steps(100);
    const double E = fixtures::total_energy(engine);
    EXPECT_LE(E, previous + 1e-4 * E0) << "sample " << k;
    previous = std::min(previous, E);
  }
  EXPECT_LT(previous, 0.7 * E0) << "friction should have cooled the gas";
  EXPECT_GT(engine.friction_work(), 0.0);
}

// E(t) - E(0) = W_heating - W_friction. The heating work is exact (kinetic energy added by the
// kicks and the mean removal), and friction's work is booked exactly for each kick
// (engine.cpp, add_friction_power), so the residual is the conservative integration error of
// velocity Verlet, O(dt^2): measured -3.3e-4 at dt = 0.0005 and -8.2e-5 at dt = 0.00025 over
// t = 10 with W_friction = 1.8 (N = 2000, phi = 0.1, mu = 0.1, xi = 0.25). Bound: 1e-3
// W_friction at dt = 0.0005, and at least 3x smaller at dt/2 (second order). Booking the power
// at the half-step velocity instead (a first-order error) gave 5e-3 and 2.3e-3, and fails both.
TEST(EnergyBalance, ClosesToSecondOrderInDt) {
  md::Box box;
  const md::Particles start = fixtures::relaxed_fluid(2000, 0.10, 1.0, 1.0, 17, box);
  double residual[2];
  for (int k = 0; k < 2; ++k) {
    const double dt = 0.0005 / (1 << k);
    md::Engine engine(start, box, physics_with(0.1, 0.25, dt));
    const double E0 = fixtures::total_energy(engine);
    engine.run_steps(std::llround(10.0 / dt));
    residual[k] =
        fixtures::total_energy(engine) - E0 - (engine.heating_work() - engine.friction_work());
    EXPECT_LT(std::abs(residual[k]), 1e-3 * engine.friction_work()) << "dt = " << dt;
    EXPECT_GT(engine.friction_work(), 0.5);
  }
  EXPECT_LT(std::abs(residual[1]), std::abs(residual[0]) / 3.0);
}

// The first kick's friction work is booked ahead, when the engine is built, and each later one
// in the pass of the kick before it (engine.cpp). After one step the residual is one step's
// integration error: measured 2.7e-7 (per particle) against a step's friction work of 2.2e-4
// (the same set-up, dt = 0.0005). Leaving out one half-kick's work would leave half of that,
// 1e-4; the bound 1% of a step's work lies between, 40x above the measured residual.
TEST(EnergyBalance, HoldsFromTheFirstStep) {
  md::Box box;
  const md::Particles start = fixtures::relaxed_fluid(2000, 0.10, 1.0, 1.0, 17, box);
  for (const std::int64_t steps : {1, 2, 10}) {
    md::Engine engine(start, box, physics_with(0.1, 0.25, 0.0005));
    const double E0 = fixtures::total_energy(engine);
    engine.run_steps(steps);
    const double residual =
        fixtures::total_energy(engine) - E0 - (engine.heating_work() - engine.friction_work());
    const double per_step = engine.friction_work() / static_cast<double>(steps);
    EXPECT_GT(per_step, 1e-5) << "too little friction to test anything";
    EXPECT_LT(std::abs(residual), 1e-2 * per_step) << steps << " steps";
  }
}
