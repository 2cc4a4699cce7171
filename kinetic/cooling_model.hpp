// The reduced temperature model dT/dt = a - k T^{3/2}, a = m xi^2 (THEORY.md, section 3), its
// exact closed form, and the observables derived from a curve T(t): T_s, tau and t_s.
#pragma once

#include <cmath>
#include <optional>
#include <vector>

namespace granular::kinetic {

struct CoolingModel {
  double a = 0.0;  // heating rate m xi^2, >= 0
  double k = 0.0;  // cooling constant, >= 0

  // T^{3/2} of max(T, 0): a solver's trial T < 0 gets a defined derivative, never NaN.
  double rhs(double T) const;
  double jacobian(double T) const;    // d rhs / dT
  double steady_temperature() const;  // (a/k)^{2/3}; +inf for k = 0
  // 1 / (1.5 k sqrt(T_s)), the linear relaxation time at T_s
  double relaxation_time() const;
};

// Throws std::invalid_argument naming the field for a < 0, k < 0, T0 < 0 or a non-finite value.
void check_inputs(const CoolingModel& m, double T0);

// Exact solution (THEORY.md, section 3, derived): with u = sqrt(T), u_s = (a/k)^{1/3},
//   t(T) = [Phi(sqrt T) - Phi(sqrt T0)] / (3 k u_s),
//   Phi(u) = ln[(u^2 + u_s u + u_s^2)/(u - u_s)^2] - 2 sqrt(3) arctan[(2u + u_s)/(sqrt(3) u_s)].
// T(t) inverts it by a bracketed root search in s = ln|u - u_s|, which keeps full relative
// precision both near T_s and near T = 0. Special cases: a = 0 (Haff), k = 0 (linear heating).
class ClosedForm {
 public:
  ClosedForm(CoolingModel model, double T0);
  double temperature(double t) const;
  // Time to reach T (between T0 and T_s, T_s excluded); nullopt if T is never reached.
  std::optional<double> time_to(double T) const;

  // The curve parametrised by s = ln|sqrt(T) - u_s| (only for a > 0, k > 0, T0 != T_s): s runs
  // from s0() at t = 0 to -inf at t = inf, and both t and T are explicit in s.
  bool parametrised() const { return m_.a > 0 && m_.k > 0 && std::isfinite(s0_); }
  double s0() const { return s0_; }
  double time_at(double s) const { return (phi_of_s(s) - phi_of_s(s0_)) / (3.0 * m_.k * us_); }
  double temperature_at(double s) const {
    const double u = us_ + sign_ * std::exp(s);
    return u * u;
  }

 private:
  double phi_of_s(double s) const;  // Phi at u = u_s + sign * e^s
  CoolingModel m_;
  double T0_, u0_, us_ = 0.0;
  double sign_ = 1.0;  // +1 cooling towards T_s from above, -1 heating from below
  double s0_ = 0.0;    // ln|u0 - u_s|
};

struct CurveObservables {
  double steady_temperature;        // T_s
  std::optional<double> tau;        // first time T/T0 = 0.1
  std::optional<double> crossover;  // t_s: time at which |beta| = |d ln T / d ln t| falls to 0.01
};

CurveObservables observables(const CoolingModel& m, double T0);

}  // namespace granular::kinetic
