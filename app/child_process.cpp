#include "child_process.hpp"

#include <fcntl.h>
#include <spawn.h>
#include <sys/wait.h>

#include <cerrno>
#include <chrono>
#include <csignal>
#include <thread>

#include <fmt/format.h>

extern char** environ;

namespace granular::app {
namespace {

// posix_spawn's file actions, released however the spawn ends.
class FileActions {
 public:
  FileActions() { posix_spawn_file_actions_init(&actions_); }
  ~FileActions() { posix_spawn_file_actions_destroy(&actions_); }
  FileActions(const FileActions&) = delete;
  FileActions& operator=(const FileActions&) = delete;
  posix_spawn_file_actions_t* get() { return &actions_; }

 private:
  posix_spawn_file_actions_t actions_;
};

}  // namespace

std::string ChildExit::describe() const {
  if (exited) return fmt::format("exit {}", code);
  return code >= 0 ? fmt::format("killed by signal {}", code) : "could not be started";
}

ChildExit run_child(const std::vector<std::string>& argv, const std::string& log_path,
                    const std::atomic<bool>& stop) {
  FileActions actions;
  posix_spawn_file_actions_addopen(actions.get(), STDOUT_FILENO, log_path.c_str(),
                                   O_WRONLY | O_CREAT | O_TRUNC, 0644);
  posix_spawn_file_actions_adddup2(actions.get(), STDOUT_FILENO, STDERR_FILENO);
  std::vector<char*> args;
  for (const auto& a : argv) args.push_back(const_cast<char*>(a.c_str()));
  args.push_back(nullptr);
  pid_t pid = 0;
  if (posix_spawn(&pid, args[0], actions.get(), nullptr, args.data(), environ) != 0) return {};
  bool passed_on = false;
  for (;;) {
    int status = 0;
    const pid_t done = waitpid(pid, &status, WNOHANG);
    if (done == pid) {
      if (WIFEXITED(status)) return {true, WEXITSTATUS(status)};
      return {false, WIFSIGNALED(status) ? WTERMSIG(status) : -1};
    }
    if (done < 0 && errno != EINTR) return {};
    // A Ctrl-C reaches the runs itself (they share the terminal's process group); a SIGTERM to
    // the campaign alone, as a batch system sends, does not.
    if (!passed_on && stop.load()) {
      ::kill(pid, SIGINT);
      passed_on = true;
    }
    std::this_thread::sleep_for(std::chrono::milliseconds(50));
  }
}

}  // namespace granular::app
