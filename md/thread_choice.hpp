// The thread count of a run's stretches of steps, chosen from their measured rates. The engine's
// bits do not depend on its thread count (Reproducibility tests), so the count can follow the
// machine's load without changing a result. It pays where another process shares the cores: with
// one busy process beside it on two cores, two threads ran N = 200000 at 4.9e7 and 5.0e7
// atom-steps/s and one thread at 9.3e7 and 9.5e7 on libgomp (N = 100000 on libomp: 1.0e8
// against 1.9e8), since each of a step's barriers waits for the thread whose core the other
// process shares (README, the run directory).
//
// The counts: the most, then halved down to one (16, 8, 4, 2, 1; on two cores 2 and 1). The
// policy: run on the most; time windows of at least `window_seconds`; after the first window,
// and then after `probe_every` windows of the count in use, run one window on a neighbouring
// count (a probe: fewer threads and more in turn, where both exist), and move there if it ran
// faster by `margin`. Each probe that loses doubles the wait to the next (up to `longest_wait`
// windows), so that a steady machine spends little time on slower counts (1% of 1000 windows
// on two cores: test_thread_choice.cpp); one that wins resets it. A change of load is followed
// within one or two of the longest waits (64 s by default) per step between neighbours.
#pragma once

#include <cstddef>
#include <vector>

namespace granular::md {

class ThreadChoice {
 public:
  struct Policy {
    double window_seconds = 0.5;
    int probe_every = 16;    // windows of the count in use between probes, at first
    int longest_wait = 128;  // windows, after probes that lost
    double margin = 1.05;    // a probe's rate over the count in use's, for a move
  };
  ThreadChoice(int most_threads, Policy policy);
  explicit ThreadChoice(int most_threads) : ThreadChoice(most_threads, Policy{}) {}

  // The count for the steps to come.
  int threads() const { return counts_[probing_ ? probe_ : in_use_]; }
  // What the steps just run at threads() took: `atom_steps` (particles times steps) in
  // `seconds` of wall time.
  void record(double atom_steps, double seconds);

  const std::vector<int>& counts() const { return counts_; }  // the most first
  int in_use() const { return counts_[in_use_]; }
  int changes() const { return changes_; }  // moves of the count in use, so far
  int probes() const { return probes_; }
  // The rate of the last window on `threads` (atom-steps/s; 0 before any, or for a count that
  // is not a candidate).
  double last_rate(int threads) const;

 private:
  // The neighbour of the count in use to probe next: fewer threads and more in turn.
  std::size_t next_probe();

  std::vector<int> counts_;
  std::vector<double> rates_;  // of counts_[k]'s last window
  Policy policy_;
  std::size_t in_use_ = 0, probe_ = 0;
  bool probing_ = false;
  bool fewer_next_ = true;    // the direction of the next probe, where there are two
  int windows_to_probe_ = 1;  // the first probe after one window
  int wait_ = 0;              // windows between probes now
  double window_atom_steps_ = 0, window_seconds_ = 0;
  int changes_ = 0, probes_ = 0;
};

}  // namespace granular::md
