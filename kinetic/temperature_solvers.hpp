// One right-hand side (CoolingModel::rhs), several solvers behind one interface, so that the same
// test body runs against each and against the closed form.
#pragma once

#include <memory>
#include <string>
#include <string_view>
#include <vector>

#include "cooling_model.hpp"
#include "solver_failure.hpp"

namespace granular::kinetic {

class TemperatureSolver {
 public:
  virtual ~TemperatureSolver() = default;
  // T at each of the increasing `times` (>= 0), starting from T(0) = T0.
  virtual std::vector<double> solve(const CoolingModel& model, double T0,
                                    const std::vector<double>& times) const = 0;
  virtual std::string name() const = 0;
};

// Names: cvode-bdf, cvode-adams, odeint-dopri5, odeint-rosenbrock4, closed-form.
// `rtol` is the relative tolerance; the absolute tolerance is rtol * 1e-30 * max(T0, T_s), so
// that relative accuracy holds while T falls by 16 orders of magnitude (Haff cooling to 1e8).
std::unique_ptr<TemperatureSolver> make_temperature_solver(std::string_view name, double rtol);
std::vector<std::string> temperature_solver_names();

double absolute_tolerance(const CoolingModel& model, double T0, double rtol);

// A first trial step: a thousandth of the shortest of the span to integrate (to the last of
// `times`; 1 without any), the time in which T0 changes by its own size (T0 / |dT/dt|) and the
// relaxation time at T_s. A fixed first step
// had been 1e-7 where those times were 1e-299 (T0 = 1e-300, k = 1e300): the solvers then
// stepped below the resolution of t and never finished.
double initial_step(const CoolingModel& model, double T0, const std::vector<double>& times);

}  // namespace granular::kinetic
