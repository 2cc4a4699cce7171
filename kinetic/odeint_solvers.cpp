// Boost.Odeint adapters (adaptive Dormand-Prince 5(4) and Rosenbrock 4), the closed form as a
// solver, and the solver registry: a plain table of names and factories.
#include <cmath>
#include <cstdio>
#include <functional>
#include <stdexcept>

#include <boost/numeric/odeint.hpp>

#include "temperature_solvers.hpp"

namespace granular::kinetic {

std::unique_ptr<TemperatureSolver> make_cvode_solver(bool bdf, double rtol);

namespace {

namespace ode = boost::numeric::odeint;

// Integrates `system` adaptively from t = 0 through each of the increasing `times`, reading T out
// of the state with `value`; T is clipped at 0 (a solver's overshoot is never reported). The
// loop is odeint's integrate_adaptive with its guards made explicit, since that loop neither
// stops when a step no longer advances t nor sees a NaN (a NaN error estimate passes its
// test): SolverFailure instead. The step carries over from one output time to the next.
template <class Stepper, class System, class State, class Value>
std::vector<double> integrate_over_times(const std::string& name, Stepper stepper, System system,
                                         State y, const std::vector<double>& times, double dt,
                                         Value value) {
  constexpr long kMaxSteps = 10'000'000;  // CVODE's limit too (cvode_solver.cpp)
  std::vector<double> out;
  double t = 0;
  long steps = 0;
  auto fail = [&](const std::string& why) {
    char at[32];
    std::snprintf(at, sizeof at, "%.6g", t);
    throw SolverFailure(name + ": " + why + " at t = " + at +
                        " (the closed form is exact; a stiff case needs cvode-bdf or "
                        "odeint-rosenbrock4)");
  };
  for (double target : times) {
    while (t < target) {
      const bool clamped = dt >= target - t;
      double trial = clamped ? target - t : dt;
      if (stepper.try_step(system, y, t, trial) == ode::success) {
        if (!std::isfinite(value(y))) fail("T is not finite");
        if (clamped) t = target;  // exactly, whatever the rounding of t + (target - t)
        dt = clamped ? std::max(dt, trial) : trial;
      } else {
        dt = trial;
      }
      if (!(dt > 0) || t + dt == t) fail("the step no longer advances t");
      if (++steps > kMaxSteps) fail("more than 1e7 steps");
    }
    out.push_back(std::max(value(y), 0.0));
  }
  return out;
}

class Dopri5Solver final : public TemperatureSolver {
 public:
  explicit Dopri5Solver(double rtol) : rtol_(rtol) {}
  std::string name() const override { return "odeint-dopri5"; }
  std::vector<double> solve(const CoolingModel& m, double T0,
                            const std::vector<double>& times) const override {
    check_inputs(m, T0);
    using State = std::array<double, 1>;
    auto stepper = ode::make_controlled(absolute_tolerance(m, T0, rtol_), rtol_,
                                        ode::runge_kutta_dopri5<State>());
    auto rhs = [&m](const State& x, State& dx, double) { dx[0] = m.rhs(x[0]); };
    return integrate_over_times(name(), stepper, rhs, State{T0}, times, initial_step(m, T0, times),
                                [](const State& x) { return x[0]; });
  }

 private:
  double rtol_;
};

class Rosenbrock4Solver final : public TemperatureSolver {
 public:
  explicit Rosenbrock4Solver(double rtol) : rtol_(rtol) {}
  std::string name() const override { return "odeint-rosenbrock4"; }
  std::vector<double> solve(const CoolingModel& m, double T0,
                            const std::vector<double>& times) const override {
    check_inputs(m, T0);
    using Vector = boost::numeric::ublas::vector<double>;
    using Matrix = boost::numeric::ublas::matrix<double>;
    Vector y(1);
    y(0) = T0;
    auto system = std::make_pair([&m](const Vector& x, Vector& dx, double) { dx(0) = m.rhs(x(0)); },
                                 [&m](const Vector& x, Matrix& J, double, Vector& dfdt) {
                                   J(0, 0) = m.jacobian(x(0));
                                   dfdt(0) = 0.0;
                                 });
    auto stepper =
        ode::make_controlled(absolute_tolerance(m, T0, rtol_), rtol_, ode::rosenbrock4<double>());
    return integrate_over_times(name(), stepper, system, y, times, initial_step(m, T0, times),
                                [](const Vector& x) { return x(0); });
  }

 private:
  double rtol_;
};

class ClosedFormSolver final : public TemperatureSolver {
 public:
  std::string name() const override { return "closed-form"; }
  std::vector<double> solve(const CoolingModel& m, double T0,
                            const std::vector<double>& times) const override {
    const ClosedForm exact(m, T0);
    std::vector<double> out;
    for (double t : times) out.push_back(exact.temperature(t));
    return out;
  }
};

struct Entry {
  const char* name;
  std::function<std::unique_ptr<TemperatureSolver>(double)> make;
};

const std::vector<Entry>& registry() {
  static const std::vector<Entry> table = {
      {"cvode-bdf", [](double r) { return make_cvode_solver(true, r); }},
      {"cvode-adams", [](double r) { return make_cvode_solver(false, r); }},
      {"odeint-dopri5", [](double r) { return std::make_unique<Dopri5Solver>(r); }},
      {"odeint-rosenbrock4", [](double r) { return std::make_unique<Rosenbrock4Solver>(r); }},
      {"closed-form", [](double) { return std::make_unique<ClosedFormSolver>(); }},
  };
  return table;
}

}  // namespace

double absolute_tolerance(const CoolingModel& m, double T0, double rtol) {
  const double Ts = m.steady_temperature();
  const double scale = std::max(T0, std::isfinite(Ts) ? Ts : 0.0);
  return rtol * 1e-30 * (scale > 0 ? scale : 1.0);
}

double initial_step(const CoolingModel& m, double T0, const std::vector<double>& times) {
  double shortest = !times.empty() && times.back() > 0 ? times.back() : 1.0;
  const double rate = std::abs(m.rhs(T0));
  if (T0 > 0 && rate > 0) shortest = std::min(shortest, T0 / rate);
  const double relaxation = m.relaxation_time();
  if (std::isfinite(relaxation) && relaxation > 0) shortest = std::min(shortest, relaxation);
  return 1e-3 * shortest;
}

std::unique_ptr<TemperatureSolver> make_temperature_solver(std::string_view name, double rtol) {
  if (!(rtol > 0 && rtol < 1))
    throw std::invalid_argument("--rtol = " + std::to_string(rtol) + ": must be in (0, 1)");
  for (const auto& e : registry())
    if (name == e.name) return e.make(rtol);
  std::string valid;
  for (const auto& e : registry()) valid += std::string(valid.empty() ? "" : ", ") + e.name;
  throw std::invalid_argument("solver '" + std::string(name) + "' is unknown; valid: " + valid);
}

std::vector<std::string> temperature_solver_names() {
  std::vector<std::string> names;
  for (const auto& e : registry()) names.emplace_back(e.name);
  return names;
}

}  // namespace granular::kinetic
