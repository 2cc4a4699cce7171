// A child process of `granular` itself, for the campaign's runs: spawned without a shell (no
// quoting of paths), its output to a log file, and a stop request passed on to it.
#pragma once

#include <atomic>
#include <string>
#include <vector>

namespace granular::app {

struct ChildExit {
  bool exited = false;           // false: killed by a signal, or it could not be started
  int code = -1;                 // the exit code if exited, else the signal (or -1)
  std::string describe() const;  // "exit 3", "killed by signal 9"
};

// Runs argv[0] (a path) with argv, stdout and stderr to `log_path` (truncated), and waits for it.
// Once `stop` is set it sends the child SIGINT (once), and goes on waiting.
ChildExit run_child(const std::vector<std::string>& argv, const std::string& log_path,
                    const std::atomic<bool>& stop);

}  // namespace granular::app
