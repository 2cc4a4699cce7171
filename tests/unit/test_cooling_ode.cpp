// The reduced temperature model: the closed form checked independently, then every solver
// against the closed form with one shared test body (the hard cases included).
#include <gtest/gtest.h>

#include <cmath>
#include <numbers>

#include "cooling_model.hpp"
#include "temperature_solvers.hpp"

using namespace granular::kinetic;

// Haff's law T = T0 / (1 + (k/2) sqrt(T0) t)^2 (THEORY.md, section 3) is the a -> 0 limit of the
// general closed form; with a = 1e-14 and T >> T_s = 4.6e-10 the two agree to ~(T_s/T)^{3/2}.
TEST(ClosedForm, ReducesToHaffsLawWithoutHeating) {
  const CoolingModel haff{0.0, 0.7}, almost{1e-14, 0.7};
  const ClosedForm exact(haff, 2.0), general(almost, 2.0);
  for (double t : {0.01, 0.1, 1.0, 10.0, 100.0}) {
    const double expected = 2.0 / std::pow(1.0 + 0.35 * std::sqrt(2.0) * t, 2);
    EXPECT_NEAR(exact.temperature(t) / expected, 1.0, 1e-14);
    EXPECT_NEAR(general.temperature(t) / expected, 1.0, 1e-6) << "t = " << t;
  }
}

// The closed form solves the ODE: a centred difference of T(t) matches a - k T^{3/2}, with the
// difference's own error ~ T''' h^2/6 ~ 1e-9 at h = 1e-4; and t(T(t)) = t.
TEST(ClosedForm, SatisfiesTheOdeAndInvertsItsTimeFunction) {
  for (const auto& [model, T0] : std::vector<std::pair<CoolingModel, double>>{
           {{1.0, 1.0}, 0.1}, {{0.1, 2.0}, 5.0}, {{0.5, 1.0}, 0.0}, {{2.0, 0.3}, 1.0}}) {
    const ClosedForm exact(model, T0);
    for (double t : {0.05, 0.3, 1.0, 3.0}) {
      const double h = 1e-4;
      const double numeric = (exact.temperature(t + h) - exact.temperature(t - h)) / (2 * h);
      const double T = exact.temperature(t);
      EXPECT_NEAR(numeric, model.rhs(T), 1e-7 * (1 + std::abs(model.rhs(T)))) << "t = " << t;
      if (std::abs(T - model.steady_temperature()) > 1e-8) {
        EXPECT_NEAR(*exact.time_to(T) / t, 1.0, 1e-9);
      }
      // T never crosses T_s.
      if (T0 < model.steady_temperature()) {
        EXPECT_LT(T, model.steady_temperature());
      } else {
        EXPECT_GT(T, model.steady_temperature());
      }
    }
  }
}

// Deep in the approach to T_s the inversion keeps relative precision in T - T_s.
TEST(ClosedForm, ApproachesTheSteadyStateExponentially) {
  const CoolingModel m{1.0, 1.0};  // T_s = 1, relaxation time 1/1.5
  const ClosedForm exact(m, 4.0);
  // Linearised: T - T_s ~ C exp(-1.5 k sqrt(T_s) t); the ratio over 2 time units is exp(-3).
  // At t = 10, T - T_s ~ 3e-7: rounding of T ~ 1 costs 3e-10 of it, the neglected nonlinearity
  // ~3e-7 relative; hence 1e-5.
  const double d1 = exact.temperature(10.0) - 1.0, d2 = exact.temperature(12.0) - 1.0;
  EXPECT_GT(d1, 0.0);
  EXPECT_NEAR(d2 / d1, std::exp(-3.0), 1e-5 * std::exp(-3.0));
  EXPECT_EQ(exact.temperature(1e6), 1.0);
}

TEST(CoolingModel, InvalidInputIsAClearError) {
  EXPECT_THROW(ClosedForm(CoolingModel{1.0, -1.0}, 1.0), std::invalid_argument);
  EXPECT_THROW(ClosedForm(CoolingModel{-1.0, 1.0}, 1.0), std::invalid_argument);
  EXPECT_THROW(ClosedForm(CoolingModel{1.0, 1.0}, -1.0), std::invalid_argument);
  EXPECT_THROW(ClosedForm(CoolingModel{NAN, 1.0}, 1.0), std::invalid_argument);
  try {
    make_temperature_solver("cvode-bdf", 1e-8)->solve(CoolingModel{0.0, -2.0}, 1.0, {1.0});
    FAIL();
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("cooling constant k = -2"), std::string::npos);
  }
  EXPECT_THROW(make_temperature_solver("rk45", 1e-8), std::invalid_argument);
}

// A case: model, T0, output times, and how far the relative error may exceed rtol.
struct OdeCase {
  const char* label;
  CoolingModel model;
  double T0;
  std::vector<double> times;
};

std::vector<double> log_times(double from, double to, int n) {
  std::vector<double> t;
  for (int i = 0; i < n; ++i) t.push_back(from * std::pow(to / from, i / (n - 1.0)));
  return t;
}

const std::vector<OdeCase>& cases() {
  static const std::vector<OdeCase> c = {
      {"heating", {1.0, 1.0}, 0.1, log_times(0.01, 20, 12)},
      {"cooling_to_Ts", {0.1, 2.0}, 5.0, log_times(0.01, 50, 12)},
      {"haff", {0.0, 1.0}, 1.0, log_times(0.01, 1e3, 12)},
      // xi = 0 up to t = 1e8: T falls by 16 orders of magnitude.
      {"haff_to_1e8", {0.0, 1.0}, 1.0, log_times(1.0, 1e8, 17)},
      {"heating_from_rest", {0.5, 1.0}, 0.0, log_times(0.01, 20, 12)},
      {"T0_far_above_Ts", {1e-4, 1.0}, 100.0, log_times(0.01, 1e4, 15)},
      {"stiff_k_1e6", {1.0, 1e6}, 1.0, log_times(1e-6, 1.0, 12)},
  };
  return c;
}

class EverySolver : public ::testing::TestWithParam<std::tuple<std::string, double>> {};

// Each solver matches the closed form at every output time to a relative error bounded by a
// multiple of rtol: global error of an adaptive method accumulates local errors, so the bound is
// 200 rtol (measured: at most 20 rtol, cvode-bdf, across these cases), plus 1e-13 for rounding.
TEST_P(EverySolver, AgreesWithTheClosedFormOnEveryCase) {
  const auto& [name, rtol] = GetParam();
  const auto solver = make_temperature_solver(name, rtol);
  for (const OdeCase& c : cases()) {
    const ClosedForm exact(c.model, c.T0);
    const auto T = solver->solve(c.model, c.T0, c.times);
    ASSERT_EQ(T.size(), c.times.size());
    for (std::size_t i = 0; i < T.size(); ++i) {
      const double e = exact.temperature(c.times[i]);
      ASSERT_TRUE(std::isfinite(T[i]) && T[i] >= 0) << c.label;
      EXPECT_NEAR(T[i] / e, 1.0, 200 * rtol + 1e-13)
          << name << " " << c.label << " t = " << c.times[i] << " T = " << T[i] << " exact " << e;
    }
  }
}

INSTANTIATE_TEST_SUITE_P(
    Solvers, EverySolver,
    ::testing::Combine(::testing::Values("cvode-bdf", "cvode-adams", "odeint-dopri5",
                                         "odeint-rosenbrock4", "closed-form"),
                       ::testing::Values(1e-6, 1e-9)),
    [](const auto& info) {
      std::string s = std::get<0>(info.param) + "_rtol" +
                      std::to_string(static_cast<int>(-std::log10(std::get<1>(info.param))));
      for (char& ch : s)
        if (ch == '-') ch = '_';
      return s;
    });

TEST(Observables, SteadyStateTauAndCrossover) {
  // Haff: tau where T/T0 = 0.1: (sqrt(10) - 1) 2 / (k sqrt(T0)); no crossover (beta -> 2).
  const auto haff = observables({0.0, 0.5}, 1.0);
  EXPECT_NEAR(*haff.tau, (std::sqrt(10.0) - 1.0) * 2.0 / 0.5, 1e-9);
  EXPECT_FALSE(haff.crossover);
  // Heated: T_s = (a/k)^{2/3}; t_s scales as xi^{-2/3}: doubling xi (a x4) at T0 >> T_s divides
  // t_s by 4^{1/3} in the scaling regime.
  const auto o1 = observables({1e-4, 1.0}, 1.0), o2 = observables({4e-4, 1.0}, 1.0);
  EXPECT_NEAR(o1.steady_temperature, std::pow(1e-4, 2.0 / 3.0), 1e-15);
  ASSERT_TRUE(o1.crossover && o2.crossover);
  EXPECT_NEAR(*o1.crossover / *o2.crossover, std::cbrt(4.0), 0.05 * std::cbrt(4.0));
}

// Why the validator reports crossover_time_vs_ode as inconclusive below |ln(T_s/T0)| = 0.27: a
// relaxation by D = ln(T_s/T0) has a largest log-slope |d ln T / d ln t| of about |D| / e (exact
// for a linear relaxation, ln T - ln T_s = -D e^{-t/tau}), so below 0.27 the slope never rises
// past ten times the crossover level 0.01 and the MD crossover is set by noise. Checked on the
// closed form of the reduced model for the medium campaign's k = 0.2613, T0 = 1 and its xi.
TEST(Observables, LargestLogSlopeIsAboutTheDropOverE) {
  const double k = 0.2613, T0 = 1.0;
  for (const double xi : {0.15, 0.25, 0.4, 0.6, 0.9}) {
    const CoolingModel m{xi * xi, k};
    const ClosedForm c(m, T0);
    double peak = 0;
    for (double lt = std::log(1e-3); lt < std::log(1e3); lt += 0.01) {
      const double t = std::exp(lt), h = 1e-4;
      const double slope =
          (std::log(c.temperature(t * std::exp(h))) - std::log(c.temperature(t * std::exp(-h)))) /
          (2 * h);
      peak = std::max(peak, std::abs(slope));
    }
    const double drop = std::abs(std::log(m.steady_temperature() / T0));
    // The nonlinear relaxation moves the peak from the linear |D|/e by 0.94x (heated from
    // below, xi = 0.9) to 1.04x (cooled, xi = 0.15); 10% covers both.
    EXPECT_NEAR(peak * std::numbers::e / drop, 1.0, 0.1) << "xi = " << xi;
    EXPECT_EQ(peak < 0.1, drop < 0.27) << "xi = " << xi << ": peak " << peak << ", |D| " << drop;
  }
}

// T -> 0 at a stiffness far beyond the cases above: T0 = 1e-300 heating to T_s = 1.6e-201 with
// a relaxation time of 1e-199 (k = 1e300), output at t = 0.1 and 40, as `predict` asks for such
// a scene. With a fixed first step of 1e-7, odeint-rosenbrock4 stepped below the resolution of
// t and never returned, odeint-dopri5 returned NaN (a NaN error estimate passes odeint's test)
// and CVODE's own first step failed with CV_CONV_FAILURE. Now the first step follows the
// model's time scales (initial_step): the stiff solvers agree with the closed form (the bound
// of AgreesWithTheClosedFormOnEveryCase), and the explicit one, which would need about 1e201
// steps, stops at its 1e7 with a SolverFailure that names it (about a second).
TEST(StiffestCase, StiffSolversFinishAndTheExplicitOneFailsCleanly) {
  const CoolingModel m{0.0625, 1e300};
  const double T0 = 1e-300, rtol = 1e-8;
  const std::vector<double> times = {0.0, 0.1, 40.0};
  const ClosedForm exact(m, T0);
  for (const char* name : {"cvode-bdf", "odeint-rosenbrock4"}) {
    const auto T = make_temperature_solver(name, rtol)->solve(m, T0, times);
    ASSERT_EQ(T.size(), times.size());
    for (std::size_t i = 0; i < T.size(); ++i)
      EXPECT_NEAR(T[i] / exact.temperature(times[i]), 1.0, 200 * rtol + 1e-13)
          << name << " t = " << times[i];
  }
  try {
    make_temperature_solver("odeint-dopri5", rtol)->solve(m, T0, times);
    FAIL() << "odeint-dopri5 returned";
  } catch (const SolverFailure& e) {
    EXPECT_NE(std::string(e.what()).find("odeint-dopri5: more than 1e7 steps"), std::string::npos)
        << e.what();
  }
}
