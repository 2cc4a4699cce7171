#include "cooling_model.hpp"

#include <cmath>
#include <limits>
#include <numbers>
#include <stdexcept>
#include <string>

#include <gsl/gsl_errno.h>
#include <gsl/gsl_roots.h>

#include "gsl_handles.hpp"
#include "solver_failure.hpp"

namespace granular::kinetic {
namespace {

const double kSqrt3 = std::sqrt(3.0);

// Brent's method on f over [lo, hi] with f(lo), f(hi) of opposite sign, to absolute tolerance
// `tol` in x.
template <class F>
double bracketed_root(F f, double lo, double hi, double tol) {
  report_gsl_errors_as_status();
  const RootSolverHandle solver(gsl_root_fsolver_alloc(gsl_root_fsolver_brent));
  if (!solver) throw std::bad_alloc();
  gsl_function fn{[](double x, void* p) { return (*static_cast<F*>(p))(x); }, &f};
  if (gsl_root_fsolver_set(solver.get(), &fn, lo, hi) != GSL_SUCCESS)
    throw SolverFailure("closed form: root not bracketed");
  double x = 0.5 * (lo + hi);
  for (int it = 0; it < 200; ++it) {
    gsl_root_fsolver_iterate(solver.get());
    x = gsl_root_fsolver_root(solver.get());
    if (gsl_root_test_interval(gsl_root_fsolver_x_lower(solver.get()),
                               gsl_root_fsolver_x_upper(solver.get()), tol, 0) == GSL_SUCCESS)
      break;
  }
  return x;
}

void require(bool ok, const std::string& what) {
  if (!ok) throw std::invalid_argument(what);
}

}  // namespace

double CoolingModel::rhs(double T) const {
  const double t = std::max(T, 0.0);
  return a - k * t * std::sqrt(t);
}

double CoolingModel::jacobian(double T) const {
  return -1.5 * k * std::sqrt(std::max(T, 0.0));
}

double CoolingModel::steady_temperature() const {
  if (k == 0.0) return std::numeric_limits<double>::infinity();
  return std::pow(a / k, 2.0 / 3.0);
}

double CoolingModel::relaxation_time() const {
  return 1.0 / (1.5 * k * std::sqrt(steady_temperature()));
}

void check_inputs(const CoolingModel& m, double T0) {
  require(std::isfinite(m.a) && m.a >= 0,
          "heating rate a = m xi^2 = " + std::to_string(m.a) + ": must be a finite number >= 0");
  require(std::isfinite(m.k) && m.k >= 0,
          "cooling constant k = " + std::to_string(m.k) + ": must be a finite number >= 0");
  require(std::isfinite(T0) && T0 >= 0,
          "initial temperature T0 = " + std::to_string(T0) + ": must be a finite number >= 0");
}

ClosedForm::ClosedForm(CoolingModel model, double T0) : m_(model), T0_(T0), u0_(std::sqrt(T0)) {
  check_inputs(model, T0);
  if (m_.a > 0 && m_.k > 0) {
    us_ = std::cbrt(m_.a / m_.k);
    sign_ = u0_ >= us_ ? 1.0 : -1.0;
    s0_ = std::log(std::abs(u0_ - us_));  // -inf when T0 = T_s exactly
  }
}

double ClosedForm::phi_of_s(double s) const {
  const double u = us_ + sign_ * std::exp(s);
  return std::log(u * u + us_ * u + us_ * us_) - 2.0 * s -
         2.0 * kSqrt3 * std::atan((2.0 * u + us_) / (kSqrt3 * us_));
}

double ClosedForm::temperature(double t) const {
  if (t <= 0) return T0_;
  if (m_.k == 0.0) return T0_ + m_.a * t;
  if (m_.a == 0.0) {  // Haff's law
    const double d = 1.0 + 0.5 * m_.k * u0_ * t;
    return T0_ / (d * d);
  }
  if (!std::isfinite(s0_)) return T0_;  // started at T_s
  // Solve Phi(s) - Phi(s0) = 3 k u_s t for s <= s0; the left side decreases in s (Phi ~ -2 s
  // near u_s), from 0 at s0 to +inf as s -> -inf.
  const double target = 3.0 * m_.k * us_ * t;
  const double phi0 = phi_of_s(s0_);
  auto f = [&](double s) { return phi_of_s(s) - phi0 - target; };
  double lo = s0_ - 0.5 * target - 1.0;
  while (f(lo) < 0) {
    lo -= 0.5 * target + 20.0;
    if (lo < -700) return m_.steady_temperature();  // |u - u_s| underflows: T = T_s
  }
  const double s = bracketed_root(f, lo, s0_, 1e-15 * std::max(1.0, std::abs(lo)));
  const double u = us_ + sign_ * std::exp(s);
  return u * u;
}

std::optional<double> ClosedForm::time_to(double T) const {
  const double u = std::sqrt(T);
  if (m_.k == 0.0) return T >= T0_ && m_.a > 0 ? std::optional((T - T0_) / m_.a) : std::nullopt;
  if (m_.a == 0.0) {
    if (T > T0_ || T <= 0) return std::nullopt;
    return (u0_ / u - 1.0) * 2.0 / (m_.k * u0_);
  }
  const bool between = sign_ > 0 ? (T <= T0_ && u > us_) : (T >= T0_ && u < us_);
  if (!between) return std::nullopt;
  return (phi_of_s(std::log(std::abs(u - us_))) - phi_of_s(s0_)) / (3.0 * m_.k * us_);
}

CurveObservables observables(const CoolingModel& m, double T0) {
  CurveObservables o{m.steady_temperature(), std::nullopt, std::nullopt};
  const ClosedForm exact(m, T0);
  o.tau = exact.time_to(0.1 * T0);
  if (!exact.parametrised()) return o;  // Haff (beta -> 2), linear heating, or T0 = T_s
  // |beta| = t |dT/dt| / T rises from 0 (or starts at 1 when heating from T0 = 0) and decays to
  // 0 as T -> T_s. In s = ln|u - u_s| both t and T are explicit, so scan s downwards in steps of
  // 1/4 (|u - u_s| shrinks by e^{1/4}), then refine the first fall below 0.01 after the peak.
  auto beta = [&](double s) {
    const double T = exact.temperature_at(s);
    return std::abs(exact.time_at(s) * m.rhs(T) / T);
  };
  double previous = exact.s0(), peak = 0;
  const double s_end = exact.s0() - 200.0;  // |u - u_s| shrunk by e^200: T = T_s in doubles
  for (double s = previous - 0.25; s > s_end; s -= 0.25) {
    const double b = beta(s);
    peak = std::max(peak, b);
    if (peak > 0.01 && b < 0.01) {
      const double root =
          bracketed_root([&](double x) { return beta(x) - 0.01; }, s, previous, 1e-12);
      o.crossover = exact.time_at(root);
      break;
    }
    previous = s;
  }
  return o;
}

}  // namespace granular::kinetic
