// The order in which the pair loop visits the slabs of rows (neighbor_list.hpp), shared by the
// threads, and what a swept step does around it (SweepHooks): each slab's particles kicked and
// drifted just before the first rows that read them, and each block's second half-kick (and
// heating) as soon as its forces are complete. Between the two a slab's particles stay in
// cache; as separate passes each streamed every particle from memory at N = 350000.
#pragma once

#include <algorithm>
#include <atomic>
#include <chrono>
#include <cstddef>
#include <thread>
#include <vector>

#include <omp.h>

#include "reduction.hpp"

namespace granular::md {

// Slab s's turn may come only after that of every slab it shares written particles with and that
// precedes it in the phase order (neighbor_list.hpp): s - 1 and s + 1 cyclically, and, between
// slabs 0 and S - 2, the last slab S - 1 that both write. Calls visit(q) for each such q.
template <class Visit>
void for_each_earlier_conflict(std::size_t s, std::size_t slabs, Visit&& visit) {
  if (slabs < 3) return;  // one slab
  auto earlier = [&](std::size_t q) {
    if (q % 3 < s % 3) visit(q);
  };
  earlier((s + slabs - 1) % slabs);
  earlier((s + 1) % slabs);
  if (s == slabs - 2) earlier(0);
}

// Spins for up to 100 microseconds (a few slabs' work), then polls with short sleeps. Spinning or
// yielding without end held the very thread waited for off its core where there are more threads
// than free cores: the unit tests, two processes of two threads on two cores, ran 20x longer.
// Not std::atomic::wait with notify_all: with it the CLI test hung (timed out) in two of
// about five suite runs (we take it for a lost wake-up: GCC 12's notify skips the futex when it
// sees no waiter, and a release store may pass that check); a poll cannot miss the flag.
// With `stop`, it also returns once that is set.
inline void wait_until_done(const std::atomic<int>& flag, const std::atomic<int>* stop = nullptr) {
  const auto start = std::chrono::steady_clock::now();
  auto waiting = [&](std::memory_order order) {
    return flag.load(order) == 0 && (!stop || stop->load(order) == 0);
  };
  while (waiting(std::memory_order_acquire)) {
    if (std::chrono::steady_clock::now() - start < std::chrono::microseconds(100)) {
      for (int k = 0; k < 32 && waiting(std::memory_order_relaxed); ++k) {
#if defined(__x86_64__) || defined(__i386__)
        __builtin_ia32_pause();  // frees the core's shared resources while spinning
#endif
      }
    } else {
      std::this_thread::sleep_for(std::chrono::microseconds(20));
    }
  }
}

// Runs slabs [first, last), one thread's run, each once, calling run(s): in an order that
// puts every slab after the earlier-phase slabs of the run that it shares particles with.
//
// First the slabs near the ends of the run that a neighbouring thread's slabs may wait for:
// the phase-0 slabs within two of an end, then the phase-1 slabs within one. Their phase-0
// neighbours are then done, by this thread or the neighbour, and phase-0 slabs wait for
// nothing, so none of these waits long and none waits on a thread's sweep. Swept last, as they
// were, they held the neighbour up at the end of the call: with two threads at phi = 0.40 the
// second thread waited a quarter of its time there. Measured against the plain sweeps: +4%
// (phi = 0.40, conservative, 2T), +2.5% (phi = 0.10), the same with friction.
//
// Then one sweep over the rest (phase by phase, a thread swept its particles three times per
// call, from memory at N = 350000). Upward: 0, 1, 3, 2, 4, 6, 5, ... (a phase-2 slab right
// after the phase-0 slab that follows it); downward, whole triples (3m, 3m+1, 3m+2) from the
// top. Neighbouring threads run in opposite directions, so that their sweeps start, or finish,
// at their common boundary together: with all threads upward, the second thread's first slab
// waited for the first thread's last one, and two threads ran as one.
template <class Run>
void run_in_turn(std::size_t first, std::size_t last, bool upward, Run&& run) {
  auto from_end = [&](std::size_t k) { return std::min(k - first, last - 1 - k); };
  auto early = [&](std::size_t k) {
    return (k % 3 == 0 && from_end(k) <= 2) || (k % 3 == 1 && from_end(k) <= 1);
  };
  for (std::size_t phase : {0, 1})
    for (std::size_t k = first; k < last; ++k)
      if (k % 3 == phase && early(k)) run(k);
  auto sweep = [&](std::size_t k) {
    if (!early(k)) run(k);
  };
  if (upward) {
    for (std::size_t k = first; k <= last; ++k) {
      if (k < last && k % 3 != 2) sweep(k);
      if (k > first && (k - 1) % 3 == 2) sweep(k - 1);
    }
  } else if (last > first) {
    for (std::size_t triple = (last - 1) / 3 + 1; triple-- > first / 3;)
      for (std::size_t k = std::max(first, 3 * triple); k < std::min(last, 3 * triple + 3); ++k)
        sweep(k);
  }
}

// The slabs whose particles the rows of slab s read and write: s, the next, and for slab 0 the
// last (the pairs across the periodic boundary sit in the rows of their lower index, slab 0's).
template <class Visit>
void for_each_reached_slab(std::size_t s, std::size_t slabs, Visit&& visit) {
  visit(s);
  if (s + 1 < slabs) visit(s + 1);
  if (s == 0 && slabs > 2) visit(slabs - 1);
}

// The slabs whose rows reach slab k (for_each_reached_slab): k, the one before, and for the last
// slab also slab 0. Slab k's forces are complete once these have run.
template <class Visit>
void for_each_writing_slab(std::size_t k, std::size_t slabs, Visit&& visit) {
  visit(k);
  if (k > 0) visit(k - 1);
  if (k == slabs - 1 && slabs > 2) visit(std::size_t{0});
}

// The slabs of the run [first, last) that rows of other threads' runs reach
// (for_each_writing_slab): its first slab, reached from the run before, and the last slab of
// all, reached by slab 0's rows. A sweep prepares them first, since other threads wait for them.
inline std::vector<std::size_t> slabs_reached_from_other_runs(std::size_t first, std::size_t last,
                                                              std::size_t slabs) {
  auto mine = [&](std::size_t q) { return first <= q && q < last; };
  std::vector<std::size_t> reached;
  for (std::size_t q : {first, slabs - 1}) {
    bool other = false;
    if (mine(q)) for_each_writing_slab(q, slabs, [&](std::size_t w) { other |= !mine(w); });
    if (other && (reached.empty() || reached.back() != q)) reached.push_back(q);
  }
  return reached;
}

// What a swept step does around the pair loop. Both are called on the thread that sweeps, with
// its number in the team.
class SweepHooks {
 public:
  explicit SweepHooks(bool finishes_blocks) : finishes_blocks_(finishes_blocks) {}
  // Particles [begin, end), a slab, before any row reads them (the first half-kick, the forces'
  // zeroing and the drift); called once per slab, by the thread whose run holds it. False where
  // one of them has passed the list's trigger: the sweep then runs no more rows, prepares the
  // slabs left, and returns, and the caller rebuilds the list and computes the forces anew. Only
  // hooks that finish no blocks may stop, since a finished block cannot be undone.
  virtual bool prepare(std::size_t thread, std::size_t begin, std::size_t end) = 0;
  // Block b, particles [b, b + 1) * kReductionBlock: its forces are complete and no row reads
  // it any more (the second half-kick, the heating); called once per block, if finishes_blocks.
  virtual void finish_block(std::size_t thread, std::size_t block) = 0;
  bool finishes_blocks() const { return finishes_blocks_; }

 protected:
  ~SweepHooks() = default;

 private:
  bool finishes_blocks_;
};

// What sweep_slabs found: whether some call of rows returned true, and whether a prepare stopped
// the sweep.
struct SweepOutcome {
  bool rows_flagged = false;
  bool stopped = false;
};

// Runs rows(begin, end) over every slab of `slab` (its row boundaries) on the calling team, each
// thread a contiguous run of slabs in run_in_turn's order, and with `hooks` also their calls.
// Each particle's force receives its terms in an order fixed by the slabs, whichever thread runs
// which, and a block's finish runs whole on one thread, so the results do not depend on the
// thread count.
template <class Rows>
SweepOutcome sweep_slabs(const std::vector<std::size_t>& slab, std::size_t n, Rows&& rows,
                         SweepHooks* hooks, bool parallel) {
  const std::size_t slabs = slab.size() - 1;
  const bool finishes = hooks && hooks->finishes_blocks();
  const std::size_t blocks = finishes ? (n + kReductionBlock - 1) / kReductionBlock : 0;
  std::vector<std::atomic<int>> done(slabs), prepared(hooks ? slabs : 0), finished(blocks);
  std::atomic<int> stop{0};
  auto complete = [&](std::size_t k) {  // slab k's forces
    bool all = true;
    for_each_writing_slab(k, slabs, [&](std::size_t q) {
      all = all && done[q].load(std::memory_order_acquire) != 0;
    });
    return all;
  };
  // Block b, if every slab it overlaps is complete and no thread has taken it.
  auto finish_if_ready = [&](std::size_t thread, std::size_t b) {
    const std::size_t begin = b * kReductionBlock, end = std::min(n, begin + kReductionBlock);
    const auto first = static_cast<std::size_t>(std::upper_bound(slab.begin(), slab.end(), begin) -
                                                slab.begin() - 1);
    for (std::size_t k = first; k < slabs && slab[k] < end; ++k)
      if (!complete(k)) return;
    if (finished[b].exchange(1, std::memory_order_acq_rel) == 0) hooks->finish_block(thread, b);
  };
  bool flagged = false;
#pragma omp parallel reduction(|| : flagged) if (parallel)
  {
    const auto threads = static_cast<std::size_t>(omp_get_num_threads());
    const auto t = static_cast<std::size_t>(omp_get_thread_num());
    const std::size_t first = slabs * t / threads, last = slabs * (t + 1) / threads;
    auto mine = [&](std::size_t q) { return first <= q && q < last; };
    auto prepare = [&](std::size_t q) {  // once, by the slab's owner; others wait for it
      if (!mine(q)) return wait_until_done(prepared[q], &stop);
      if (prepared[q].load(std::memory_order_relaxed) != 0) return;
      if (!hooks->prepare(t, slab[q], slab[q + 1])) stop.store(1, std::memory_order_release);
      prepared[q].store(1, std::memory_order_release);
    };
    if (hooks)  // first the slabs that other threads' rows reach, which never wait themselves
      for (std::size_t q : slabs_reached_from_other_runs(first, last, slabs)) prepare(q);
    auto stopped = [&] { return stop.load(std::memory_order_acquire) != 0; };
    auto run = [&](std::size_t s) {
      for_each_earlier_conflict(s, slabs, [&](std::size_t q) { wait_until_done(done[q], &stop); });
      // Even after a stop: each thread visits all its slabs, so every particle is still kicked
      // and drifted once.
      if (hooks) for_each_reached_slab(s, slabs, prepare);
      if (stopped()) return;
      flagged = rows(slab[s], slab[s + 1]) || flagged;
      done[s].store(1, std::memory_order_release);
      if (finishes)
        for_each_reached_slab(s, slabs, [&](std::size_t k) {
          if (slab[k] < slab[k + 1] && complete(k))
            for (std::size_t b = slab[k] / kReductionBlock; b * kReductionBlock < slab[k + 1]; ++b)
              finish_if_ready(t, b);
        });
    };
    run_in_turn(first, last, /*upward=*/t % 2 == 0, run);  // neighbours in opposite directions
    if (finishes) {  // the blocks whose last slabs two threads completed at once
#pragma omp barrier
#pragma omp for schedule(static)
      for (std::size_t b = 0; b < blocks; ++b)
        if (finished[b].exchange(1, std::memory_order_acq_rel) == 0) hooks->finish_block(t, b);
    }
  }
  return {flagged, stop.load() != 0};
}

}  // namespace granular::md
