#include "thread_choice.hpp"

#include <algorithm>
#include <stdexcept>

namespace granular::md {

ThreadChoice::ThreadChoice(int most_threads, Policy policy)
    : policy_(policy), wait_(policy.probe_every) {
  if (most_threads < 2) throw std::invalid_argument("ThreadChoice: fewer than two threads");
  if (policy.probe_every < 1 || policy.longest_wait < policy.probe_every)
    throw std::invalid_argument("ThreadChoice: probe_every >= 1 and longest_wait >= it");
  for (int t = most_threads; t > 1; t /= 2) counts_.push_back(t);
  counts_.push_back(1);
  rates_.assign(counts_.size(), 0.0);
}

double ThreadChoice::last_rate(int threads) const {
  const auto k = std::find(counts_.begin(), counts_.end(), threads);
  return k == counts_.end() ? 0.0 : rates_[static_cast<std::size_t>(k - counts_.begin())];
}

std::size_t ThreadChoice::next_probe() {
  const bool has_fewer = in_use_ + 1 < counts_.size(), has_more = in_use_ > 0;
  const bool fewer = has_fewer && (fewer_next_ || !has_more);
  if (has_fewer && has_more) fewer_next_ = !fewer_next_;
  return fewer ? in_use_ + 1 : in_use_ - 1;
}

void ThreadChoice::record(double atom_steps, double seconds) {
  window_atom_steps_ += atom_steps;
  window_seconds_ += seconds;
  if (window_seconds_ < policy_.window_seconds || window_seconds_ <= 0.0) return;
  const std::size_t ran = probing_ ? probe_ : in_use_;
  rates_[ran] = window_atom_steps_ / window_seconds_;
  window_atom_steps_ = 0, window_seconds_ = 0;
  if (!probing_) {
    if (--windows_to_probe_ == 0) {
      probing_ = true;
      probe_ = next_probe();
    }
    return;
  }
  // The probe against the window of the count in use just before it.
  probing_ = false;
  ++probes_;
  if (rates_[ran] > policy_.margin * rates_[in_use_]) {
    fewer_next_ = ran > in_use_;  // on in the direction that won
    in_use_ = ran;
    ++changes_;
    wait_ = policy_.probe_every;
  }
  windows_to_probe_ = wait_;
  wait_ = std::min(2 * wait_, policy_.longest_wait);  // for the probe after next, if this loses
}

}  // namespace granular::md
