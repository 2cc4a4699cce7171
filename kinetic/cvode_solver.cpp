// CVODE (SUNDIALS 6.4) adapter: BDF with a dense Newton solve, or Adams with fixed-point
// iteration. Every SUNDIALS handle has a move-only owner and every return flag is checked.
#include <cmath>
#include <cstdlib>
#include <memory>
#include <stdexcept>
#include <string>

#include <cvode/cvode.h>
#include <nvector/nvector_serial.h>
#include <sundials/sundials_context.h>
#include <sunlinsol/sunlinsol_dense.h>
#include <sunmatrix/sunmatrix_dense.h>
#include <sunnonlinsol/sunnonlinsol_fixedpoint.h>

#include "temperature_solvers.hpp"

namespace granular::kinetic {
namespace {

void check(int flag, const char* call) {
  if (flag >= 0) return;
  // CVODE returns the flag's name in memory of its own, to be freed.
  const std::unique_ptr<char, decltype(&std::free)> flag_name(CVodeGetReturnFlagName(flag),
                                                              &std::free);
  throw SolverFailure(std::string("CVODE: ") + call + " failed with flag " + std::to_string(flag) +
                      " (" + (flag_name ? flag_name.get() : "?") + ")");
}

template <class T, void (*Free)(T)>
class Owner {
 public:
  explicit Owner(T h = nullptr) : h_(h) {}
  ~Owner() { reset(); }
  Owner(Owner&& o) noexcept : h_(o.h_) { o.h_ = nullptr; }
  Owner& operator=(Owner&& o) noexcept {
    if (this != &o) reset(), h_ = o.h_, o.h_ = nullptr;
    return *this;
  }
  Owner(const Owner&) = delete;
  Owner& operator=(const Owner&) = delete;
  T get() const { return h_; }
  void reset() {
    if (h_) Free(h_);
    h_ = nullptr;
  }

 private:
  T h_;
};

void free_context(SUNContext c) {
  SUNContext_Free(&c);
}
void free_cvode(void* m) {
  CVodeFree(&m);
}
void free_linear_solver(SUNLinearSolver s) {
  SUNLinSolFree(s);
}
void free_nonlinear_solver(SUNNonlinearSolver s) {
  SUNNonlinSolFree(s);
}

using Context = Owner<SUNContext, free_context>;
using Vector = Owner<N_Vector, N_VDestroy>;
using Matrix = Owner<SUNMatrix, SUNMatDestroy>;
using LinearSolver = Owner<SUNLinearSolver, free_linear_solver>;
using NonlinearSolver = Owner<SUNNonlinearSolver, free_nonlinear_solver>;
using Memory = Owner<void*, free_cvode>;

int rhs(realtype, N_Vector y, N_Vector ydot, void* data) {
  NV_Ith_S(ydot, 0) = static_cast<const CoolingModel*>(data)->rhs(NV_Ith_S(y, 0));
  return 0;
}

int jacobian(realtype, N_Vector y, N_Vector, SUNMatrix J, void* data, N_Vector, N_Vector,
             N_Vector) {
  SM_ELEMENT_D(J, 0, 0) = static_cast<const CoolingModel*>(data)->jacobian(NV_Ith_S(y, 0));
  return 0;
}

class CvodeSolver final : public TemperatureSolver {
 public:
  CvodeSolver(bool bdf, double rtol) : bdf_(bdf), rtol_(rtol) {}
  std::string name() const override { return bdf_ ? "cvode-bdf" : "cvode-adams"; }

  std::vector<double> solve(const CoolingModel& model, double T0,
                            const std::vector<double>& times) const override {
    check_inputs(model, T0);
    SUNContext raw_context = nullptr;
    check(SUNContext_Create(nullptr, &raw_context), "SUNContext_Create");
    Context context(raw_context);
    Vector y(N_VNew_Serial(1, context.get()));
    if (!y.get()) throw SolverFailure("CVODE: N_VNew_Serial failed");
    NV_Ith_S(y.get(), 0) = T0;
    Memory cvode(CVodeCreate(bdf_ ? CV_BDF : CV_ADAMS, context.get()));
    if (!cvode.get()) throw SolverFailure("CVODE: CVodeCreate failed");
    check(CVodeInit(cvode.get(), rhs, 0.0, y.get()), "CVodeInit");
    check(CVodeSStolerances(cvode.get(), rtol_, absolute_tolerance(model, T0, rtol_)),
          "CVodeSStolerances");
    check(CVodeSetUserData(cvode.get(), const_cast<CoolingModel*>(&model)), "CVodeSetUserData");
    // The default limit of 500 steps per output interval is far too low for a decade-spanning
    // cooling curve at tight tolerance.
    check(CVodeSetMaxNumSteps(cvode.get(), 10'000'000), "CVodeSetMaxNumSteps");
    // CVODE's own first step failed where the model's times are far from one (initial_step). A
    // first step from those times can still be too long where T0 = 0, at whose T^{3/2} the
    // error estimate is largest: CVODE's default of 7 failed error tests per step (and 10
    // failed convergences), each cutting the step by at most ten, then cannot shrink it enough.
    check(CVodeSetInitStep(cvode.get(), initial_step(model, T0, times)), "CVodeSetInitStep");
    check(CVodeSetMaxErrTestFails(cvode.get(), 100), "CVodeSetMaxErrTestFails");
    check(CVodeSetMaxConvFails(cvode.get(), 100), "CVodeSetMaxConvFails");
    Matrix matrix;
    LinearSolver linear;
    NonlinearSolver fixed_point;
    if (bdf_) {
      matrix = Matrix(SUNDenseMatrix(1, 1, context.get()));
      linear = LinearSolver(SUNLinSol_Dense(y.get(), matrix.get(), context.get()));
      if (!matrix.get() || !linear.get())
        throw SolverFailure("CVODE: dense solver allocation failed");
      check(CVodeSetLinearSolver(cvode.get(), linear.get(), matrix.get()), "CVodeSetLinearSolver");
      check(CVodeSetJacFn(cvode.get(), jacobian), "CVodeSetJacFn");
    } else {
      fixed_point = NonlinearSolver(SUNNonlinSol_FixedPoint(y.get(), 0, context.get()));
      if (!fixed_point.get()) throw SolverFailure("CVODE: fixed-point solver allocation failed");
      check(CVodeSetNonlinearSolver(cvode.get(), fixed_point.get()), "CVodeSetNonlinearSolver");
    }
    std::vector<double> out;
    out.reserve(times.size());
    for (double t : times) {
      if (t <= 0.0) {
        out.push_back(T0);
        continue;
      }
      realtype reached = 0;
      check(CVode(cvode.get(), t, y.get(), &reached, CV_NORMAL), "CVode");
      out.push_back(std::max(NV_Ith_S(y.get(), 0), 0.0));
    }
    return out;
  }

 private:
  bool bdf_;
  double rtol_;
};

}  // namespace

std::unique_ptr<TemperatureSolver> make_cvode_solver(bool bdf, double rtol) {
  return std::make_unique<CvodeSolver>(bdf, rtol);
}

}  // namespace granular::kinetic
