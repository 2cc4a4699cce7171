#include "thread_choice.hpp"

#include <algorithm>
#include <stdexcept>

namespace granular::md {

ThreadChoice::ThreadChoice(int most_threads, Policy policy)
    : most_(most_threads), policy_(policy), in_use_(most_threads), wait_(policy.probe_every) {
  if (most_threads < 2) throw std::invalid_argument("ThreadChoice: fewer than two threads");
  if (policy.probe_every < 1 || policy.longest_wait < policy.probe_every)
    throw std::invalid_argument("ThreadChoice: probe_every >= 1 and longest_wait >= it");
}

void ThreadChoice::record(double atom_steps, double seconds) {
  window_atom_steps_ += atom_steps;
  window_seconds_ += seconds;
  if (window_seconds_ < policy_.window_seconds || window_seconds_ <= 0.0) return;
  const int ran = threads();
  rate_of(ran) = window_atom_steps_ / window_seconds_;
  window_atom_steps_ = 0, window_seconds_ = 0;
  if (!probing_) {
    if (--windows_to_probe_ == 0) probing_ = true;
    return;
  }
  // The probe against the window of the count in use just before it.
  probing_ = false;
  ++probes_;
  if (rate_of(ran) > policy_.margin * rate_of(in_use_)) {
    in_use_ = ran;
    ++changes_;
    wait_ = policy_.probe_every;
  }
  windows_to_probe_ = wait_;
  wait_ = std::min(2 * wait_, policy_.longest_wait);  // for the probe after next, if this loses
}

}  // namespace granular::md
