// SIGINT and SIGTERM as a request to stop: `run` checkpoints and exits 130, `campaign` passes it
// on to its runs and starts no more.
#pragma once

#include <atomic>

namespace granular::app {

// Installs the handlers and returns the flag they set.
const std::atomic<bool>& stop_on_signals();
// The default actions again, for work that has nothing to checkpoint (a campaign's validation,
// whose files are written whole): a signal then ends the process at once.
void stop_on_signals_no_more();

}  // namespace granular::app
