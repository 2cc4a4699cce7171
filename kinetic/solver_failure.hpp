// The kinetic layer's numerical failure: exit code 3 in the CLI, never a NaN in the output or a
// crash.
#pragma once

#include <stdexcept>

namespace granular::kinetic {

// A solver that cannot go on: an ODE step too short to advance t, more steps than the limit, a
// T that is not finite, a CVODE failure, a collision's integrator that fails or never reaches
// the shell's edge, a root that was not bracketed.
class SolverFailure : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

}  // namespace granular::kinetic
