// The documented exit codes of `granular` (README, "Exit codes").
#pragma once

namespace granular::app {

enum ExitCode : int {
  kOk = 0,
  kValidationFailed = 1,  // `validate`: some law failed
  kBadInput = 2,          // usage, scene or input-file error: nothing was written
  kNumerical = 3,         // could not go on (core overlap, NaN, an ODE solver, a collision)
  kIo = 4,                // a file could not be read or written
  kOutOfMemory = 5,       // a run too large refused, or an allocation failed: checkpoint intact
  kInterrupted = 130,     // SIGINT/SIGTERM: a checkpoint was written, resume with --resume
};

}  // namespace granular::app
