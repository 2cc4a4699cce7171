// Move-only owners for the GSL objects the project allocates: each frees its object with the
// matching gsl_*_free when it goes out of scope.
#pragma once

#include <memory>

#include <gsl/gsl_errno.h>
#include <gsl/gsl_integration.h>
#include <gsl/gsl_matrix.h>
#include <gsl/gsl_multifit_nlinear.h>
#include <gsl/gsl_odeiv2.h>
#include <gsl/gsl_roots.h>

namespace granular::kinetic {

template <auto Free>
struct GslFree {
  template <class T>
  void operator()(T* p) const {
    Free(p);
  }
};

using RootSolverHandle = std::unique_ptr<gsl_root_fsolver, GslFree<gsl_root_fsolver_free>>;
using OdeDriverHandle = std::unique_ptr<gsl_odeiv2_driver, GslFree<gsl_odeiv2_driver_free>>;
using IntegrationWorkspaceHandle =
    std::unique_ptr<gsl_integration_workspace, GslFree<gsl_integration_workspace_free>>;
using NonlinearFitHandle =
    std::unique_ptr<gsl_multifit_nlinear_workspace, GslFree<gsl_multifit_nlinear_free>>;
using MatrixHandle = std::unique_ptr<gsl_matrix, GslFree<gsl_matrix_free>>;

// GSL's default error handler aborts the process; the project's callers read the status codes
// instead. The handler is one global, so it is switched off once (a function-local static's
// initialisation is thread-safe): switched at every call, the validator's exact-collision
// integrals, which run on several threads at once, would race on it.
inline void report_gsl_errors_as_status() {
  [[maybe_unused]] static const bool switched_off = (gsl_set_error_handler_off(), true);
}

}  // namespace granular::kinetic
