// The thread count of a run's stretches of steps, chosen from their measured rates. The engine's
// bits do not depend on its thread count (Reproducibility tests), so the count can follow the
// machine's load without changing a result. It pays where another process shares the cores: with
// one busy process beside it, two threads ran N = 200000 at 4.8e7 to 5.0e7 atom-steps/s and one
// thread at 8.6e7 to 9.9e7 (two threads alone: 2.9e8), since each of the step's barriers waits
// for the thread that shares its core (README, performance).
//
// The policy: run on the most threads; time windows of at least `window_seconds`; after the
// first window, and then after `probe_every` windows of the count in use, run one window on the
// other count (a probe), and keep whichever ran faster, by `margin` for a change. Each probe that
// loses doubles the wait to the next (up to `longest_wait` windows), so that a steady machine
// spends little time on the slower count (1% of 1000 windows: test_thread_choice.cpp); one that
// wins resets it. A change of load is followed within the longest wait, 64 s by default.
#pragma once

#include <cstdint>

namespace granular::md {

class ThreadChoice {
 public:
  struct Policy {
    double window_seconds = 0.5;
    int probe_every = 16;    // windows of the count in use between probes, at first
    int longest_wait = 128;  // windows, after probes that lost
    double margin = 1.05;    // a probe's rate over the count in use's, for a change
  };
  ThreadChoice(int most_threads, Policy policy);
  explicit ThreadChoice(int most_threads) : ThreadChoice(most_threads, Policy{}) {}

  // The count for the steps to come.
  int threads() const { return probing_ ? other() : in_use_; }
  // What the steps just run at threads() took: `atom_steps` (particles times steps) in
  // `seconds` of wall time.
  void record(double atom_steps, double seconds);

  int most_threads() const { return most_; }
  int changes() const { return changes_; }  // of the count in use, so far
  int probes() const { return probes_; }
  // The rate of the last window on each count (atom-steps/s; 0 before any).
  double last_rate(int threads) const { return threads == 1 ? rate_one_ : rate_most_; }

 private:
  int other() const { return in_use_ == 1 ? most_ : 1; }
  double& rate_of(int threads) { return threads == 1 ? rate_one_ : rate_most_; }

  int most_;
  Policy policy_;
  int in_use_;
  bool probing_ = false;
  int windows_to_probe_ = 1;  // the first probe after one window
  int wait_ = 0;              // windows between probes now
  double window_atom_steps_ = 0, window_seconds_ = 0;
  double rate_one_ = 0, rate_most_ = 0;
  int changes_ = 0, probes_ = 0;
};

}  // namespace granular::md
