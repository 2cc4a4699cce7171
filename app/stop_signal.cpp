#include "stop_signal.hpp"

#include <csignal>

namespace granular::app {
namespace {

std::atomic<bool> g_stop{false};  // lock-free, so safe to store from a handler
static_assert(std::atomic<bool>::is_always_lock_free);

extern "C" void request_stop(int) {
  g_stop.store(true);
}

}  // namespace

const std::atomic<bool>& stop_on_signals() {
  std::signal(SIGINT, request_stop);
  std::signal(SIGTERM, request_stop);
  return g_stop;
}

void stop_on_signals_no_more() {
  std::signal(SIGINT, SIG_DFL);
  std::signal(SIGTERM, SIG_DFL);
}

}  // namespace granular::app
