// Hard cases of the MD model: the divergent core and friction at vanishing relative velocity.
#include <gtest/gtest.h>

#include <cmath>
#include <string>
#include <utility>
#include <vector>

#include "engine.hpp"
#include "md_fixtures.hpp"

using namespace granular;

namespace {

// Two particles on the x axis at separation r, approaching with relative speed w (head-on) and,
// optionally, sliding past each other along y with relative speed g_t.
md::Particles pair(double r, double w, double g_t = 0.0) {
  md::Particles p(2);
  p.x = {5.0, 5.0 + r};
  p.y = {5.0, 5.0};
  p.z = {5.0, 5.0};
  p.vx = {0.5 * w, -0.5 * w};
  p.vy = {0.5 * g_t, -0.5 * g_t};
  return p;
}

double pair_energy(const md::Engine& e) {
  return 2.0 * (e.kinetic_energy() + e.potential_energy());
}

// Relative velocity component a (0 = x, 1 = y) of tag 0 minus tag 1; the engine may re-order slots.
double relative(const md::Particles& p, int a) {
  const std::size_t i = p.tag[0] == 0 ? 0 : 1, j = 1 - i;
  return a == 0 ? p.vx[i] - p.vx[j] : p.vy[i] - p.vy[j];
}

// The particles in tag order (the engine re-orders slots at each build).
md::Particles in_tag_order(const md::Particles& p) {
  md::Particles sorted(p.size());
  for (std::size_t i = 0; i < p.size(); ++i) {
    const auto t = static_cast<std::size_t>(p.tag[i]);
    sorted.tag[t] = p.tag[i];
    sorted.x[t] = p.x[i], sorted.y[t] = p.y[i], sorted.z[t] = p.z[i];
    sorted.vx[t] = p.vx[i], sorted.vy[t] = p.vy[i], sorted.vz[t] = p.vz[i];
  }
  return sorted;
}

}  // namespace

// A head-on pair reaches closest approach where V(r_c) = (m/4) w^2 (reduced mass m/2). At
// w = 200 that is V = 1e4, r_c - R1 ~ 1e-3, and one step of dt = 0.0005 moves the pair 0.1: it
// lands inside the core. The engine must stop with a message naming the step, the pair, r and
// the remedy, never carry on with an undefined force.
TEST(DivergentCore, AFastHeadOnCollisionStopsWithAClearError) {
  md::Physics physics;
  md::Engine engine(pair(1.09, 200.0), md::Box(10.0), physics);
  try {
    engine.run_steps(100);
    FAIL() << "a pair inside the core went unnoticed";
  } catch (const md::NumericalError& e) {
    const std::string what = e.what();
    EXPECT_NE(what.find("particles 0 and 1"), std::string::npos) << what;
    EXPECT_NE(what.find("inside the hard core"), std::string::npos) << what;
    EXPECT_NE(what.find("reduce [run] dt"), std::string::npos) << what;
    EXPECT_NE(what.find("step 1 "), std::string::npos) << what;
  }
}

// The same collision met by a pair of steps swept as one (swept_pair.cpp), at the pair's first
// step (from r = 1.19: 1.09 after step 1, 0.99 after step 2) and at its second (from 1.29). The
// second step has by then kicked and drifted on from the first; the error must still name the
// first step's state, word for word as the separate passes and the single sweeps do, and leave
// that state behind: the pair undoes the second step's drift and kick to rounding. A third
// particle at rest beside particle 0, in its shell (r = 1.05 to 1.061 over the three steps),
// makes the kick's undo visible: without it particle 2's vy is off by 2 h |f_y| = 0.259
// (measured), and without the drift's undo r reads 0.890027 for 0.990014. The undo recomputes
// the first step's forces from positions restored to rounding (x - dt v, |x| ~ 5): here every
// coordinate and velocity came back to the bit, and the tolerance 1e-9 allows the rounding
// (~1e-13 of |f| ~ 800 times 2 h) with room, far below 0.259. A wide skin (0.5), so that the
// speed bound lets the pair run at w = 200.
TEST(DivergentCore, APairOfSweptStepsReportsTheStepThatMetTheCore) {
  using Sweeping = md::Engine::SweptSteps;
  using Pairing = md::Engine::PairedSteps;
  md::Physics physics;
  physics.skin = 0.5;
  for (const auto& [r0, step] : {std::pair{1.19, 2}, std::pair{1.29, 3}}) {
    const md::Particles head_on = pair(r0, 200.0);
    md::Particles start(3);  // the head-on pair, and the spectator at rest
    start.x = {head_on.x[0], head_on.x[1], 5.0};
    start.y = {head_on.y[0], head_on.y[1], 6.05};
    start.z = {head_on.z[0], head_on.z[1], 5.0};
    start.vx = {head_on.vx[0], head_on.vx[1], 0.0};
    std::vector<std::string> messages;
    std::vector<md::Particles> left;  // the state each engine leaves, in tag order
    for (const auto& [sweeping, pairing] : {std::pair{Sweeping::kNever, Pairing::kNever},
                                            std::pair{Sweeping::kAlways, Pairing::kNever},
                                            std::pair{Sweeping::kAlways, Pairing::kAlways}}) {
      md::Engine engine(start, md::Box(10.0), physics);
      engine.set_swept_steps(sweeping);
      engine.set_paired_steps(pairing);
      try {
        engine.run_steps(100);
        ADD_FAILURE() << "a pair inside the core went unnoticed, from r = " << r0;
      } catch (const md::NumericalError& e) {
        messages.push_back(e.what());
      }
      EXPECT_EQ(engine.paired_steps(), pairing == Pairing::kAlways ? 2 : 0) << r0;
      left.push_back(in_tag_order(engine.particles()));
    }
    ASSERT_EQ(messages.size(), 3u);
    EXPECT_NE(messages[0].find("step " + std::to_string(step) + " "), std::string::npos)
        << messages[0];
    EXPECT_NE(messages[0].find("particles 0 and 1"), std::string::npos) << messages[0];
    EXPECT_EQ(messages[1], messages[0]);
    EXPECT_EQ(messages[2], messages[0]);
    EXPECT_GT(std::abs(left[0].vy[2]), 0.1) << "the spectator must feel the shell's force";
    for (std::size_t k = 1; k < left.size(); ++k)
      for (std::size_t i = 0; i < 3; ++i) {
        const auto where = ::testing::Message() << "r0 " << r0 << ", engine " << k << ", tag " << i;
        EXPECT_NEAR(left[k].x[i], left[0].x[i], 1e-9) << where;
        EXPECT_NEAR(left[k].y[i], left[0].y[i], 1e-9) << where;
        EXPECT_NEAR(left[k].vx[i], left[0].vx[i], 1e-9) << where;
        EXPECT_NEAR(left[k].vy[i], left[0].vy[i], 1e-9) << where;
      }
  }
}

// The same collision at thermal speeds (T = 1: w ~ 2, V(r_c) = 1 at r_c = 1.076; and w = 4)
// bounces cleanly. One passage through the steep shell leaves a velocity-Verlet energy error:
// measured 2.0e-4 of E at w = 2 and dt = 0.0005. Its convergence is erratic from one halving of
// dt to the next (2x to 6x), because dF/dr jumps at R2 (V ~ (R2 - r)^2 there) and the error of
// each collision depends on where the steps fall relative to that crossing; over a factor 16 in
// dt it falls by ~120 (order ~1.7). The test asserts > 40 (order > 1.3) and < 1e-3 at dt = 5e-4.
// (Across many collisions these errors average out: see Conservation.EnergyAtPhi040...)
TEST(DivergentCore, ThermalCollisionsBounceWithConvergingEnergyError) {
  for (double w : {2.0, 4.0}) {
    double error[2];
    for (int k = 0; k < 2; ++k) {
      md::Physics physics;
      physics.dt = k == 0 ? 0.0005 : 0.0005 / 16;
      md::Engine engine(pair(1.1, w), md::Box(10.0), physics);
      const double E0 = pair_energy(engine);
      engine.run_steps(std::llround(0.4 / physics.dt));
      EXPECT_LT(relative(engine.particles(), 0), 0.0) << "the pair separates after the bounce";
      error[k] = std::abs(pair_energy(engine) - E0) / E0;
    }
    EXPECT_LT(error[0], 1e-3) << "w = " << w;
    EXPECT_LT(error[1], error[0] / 40.0) << "w = " << w;
  }
}

// The cap on the friction coefficient (contact_laws.hpp) guarantees that one step of friction
// alone changes the relative velocity by -2 c dt g with 0 <= 2 c dt <= 1: it can shrink g to
// zero but never reverse it, whatever |g| and |F^n|.
TEST(FrictionAtRest, OneStepOfFrictionNeverReversesTheRelativeVelocity) {
  const md::SolidFriction law{0.1, 0.0005};
  for (double normal : {1e-3, 1.0, 1e3, 1e8})
    for (double g : {0.0, 1e-300, 1e-12, 1e-6, 1e-3, 1.0, 1e3}) {
      const double c = law.coefficient(normal, g);
      ASSERT_TRUE(std::isfinite(c));
      EXPECT_GE(c, 0.0);
      EXPECT_LE(2.0 * c * law.dt, 1.0 + 1e-15) << "F = " << normal << ", g = " << g;
      if (g > 2 * law.mu * normal * law.dt) {
        EXPECT_DOUBLE_EQ(c * g, law.mu * normal);  // the paper's law, uncapped
      }
    }
}

// A pair in the shell with a tiny tangential relative speed: friction must slow the sliding
// without chattering (the tangential relative velocity never changes sign), never add energy,
// and never produce NaN. Without the cap of contact_laws.hpp, the friction impulse mu|F^n| dt
// would overshoot g_t = 1e-8 by orders of magnitude. (The friction acts along the full relative
// velocity, which the radial repulsion soon dominates; so g_t decays but the pair separates before
// it reaches zero: that is the model, not a defect.)
//
// "Never adds energy" is tested where it is exact: the friction work W_f, booked exactly in each
// kick, never decreases; and E stays below E(0) plus the excursion that velocity Verlet shows on
// the frictionless twin of the same collision (E itself is not monotone even at mu = 0: the
// integrator's energy error is O(dt^2) and fluctuates within a collision).
TEST(FrictionAtRest, VanishingRelativeVelocityComesToRestWithoutChatter) {
  md::Physics physics;
  physics.mu = 0.1;
  // Slow head-on approach (w = 0.05) keeps the pair in the shell for many steps.
  const md::Particles start = pair(1.095, 0.05, 1e-8);
  md::Engine twin(start, md::Box(10.0), md::Physics{});
  const double E0 = pair_energy(twin);
  double excursion = 0;
  for (int s = 0; s < 4000; ++s) {
    twin.step();
    excursion = std::max(excursion, pair_energy(twin) - E0);
  }
  md::Engine engine(start, md::Box(10.0), physics);
  double previous_work = 0;
  int in_contact_steps = 0;
  for (int s = 0; s < 4000; ++s) {
    engine.step();
    const md::Particles& p = engine.particles();
    const double g_t = relative(p, 1);
    ASSERT_TRUE(std::isfinite(g_t) && std::isfinite(p.vx[0]) && std::isfinite(p.vx[1]));
    ASSERT_GE(g_t, 0.0) << "tangential sliding reversed (chatter) at step " << s;
    ASSERT_LE(g_t, 1e-8);
    const double work = engine.friction_work();
    ASSERT_GE(work, previous_work - 1e-18) << "friction gave energy back at step " << s;
    previous_work = work;
    ASSERT_LE(pair_energy(engine), E0 + excursion + 1e-15) << "step " << s;
    in_contact_steps += std::abs(engine.box().minimum_image(p.x[1] - p.x[0])) < 1.1;
  }
  EXPECT_GT(in_contact_steps, 30);
  EXPECT_GT(engine.friction_work(), 0.0);
  EXPECT_LT(relative(engine.particles(), 1), 0.5e-8) << "friction should have slowed the sliding";
}

// Exactly zero relative velocity inside the shell: the friction force is defined as zero.
TEST(FrictionAtRest, ZeroRelativeVelocityGivesZeroFrictionForce) {
  md::Physics physics;
  physics.mu = 0.1;
  md::Engine engine(pair(1.05, 0.0), md::Box(10.0), physics);
  const md::Particles& p = engine.particles();
  EXPECT_EQ(p.ffx[0], 0.0);
  EXPECT_EQ(p.ffy[0], 0.0);
  EXPECT_FALSE(std::isnan(p.fx[0]));
  EXPECT_GT(std::abs(p.fx[0]), 0.0);
}

// Extreme heating, xi from 1e-3 to 10. At dt = 0.0005 a run is clear of the core up to T ~ 20
// (granular bench core: head-on w_max = 46.7, T_safe = w_max^2 / (4 ln(100 C))). xi = 10 heats at
// dT/dt = 100 and passes that within a fraction of a time unit: the run must then stop with the
// clear core error, never continue with NaN. xi = 1e-3 must simply run.
TEST(ExtremeHeating, NoBlowUpFromXi1eMinus3ToXi10) {
  for (double xi : {1e-3, 1.0, 10.0}) {
    md::Box box(9.0);
    md::Physics physics;
    physics.mu = 0.1;
    physics.xi = xi;
    md::Engine engine(fixtures::random_gas(300, box, 1.05, 1.0, 5), box, physics);
    try {
      engine.run_steps(4000);  // t = 2
      const double T = 2.0 * engine.kinetic_energy() / 3.0;
      EXPECT_TRUE(std::isfinite(T)) << "xi = " << xi;
      EXPECT_LT(T, 1000.0);
    } catch (const md::NumericalError& e) {
      EXPECT_EQ(xi, 10.0) << "only the extreme case may stop: " << e.what();
      EXPECT_NE(std::string(e.what()).find("reduce [run] dt"), std::string::npos);
    }
  }
}
