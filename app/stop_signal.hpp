// SIGINT and SIGTERM as a request to stop: `run` checkpoints and exits 130, `campaign` passes it
// on to its runs and starts no more.
#pragma once

#include <atomic>

namespace granular::app {

// Installs the handlers (once) and returns the flag they set.
const std::atomic<bool>& stop_on_signals();

}  // namespace granular::app
