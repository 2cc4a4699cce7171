// Two steps in one sweep over the slabs (slab_sweep.hpp has one): the second step's kick, drift
// and rows run a few slabs behind the first step's, as soon as their inputs are ready, so that a
// slab is still in L2 from the first step's rows to the second step's kick. A step of its own
// streamed every particle from memory at N = 350000; a pair streams each once for both steps.
//
// The terms of each force arrive in the order fixed by the phases, in each step, exactly as in
// sweep_slabs, and every slab is kicked and drifted once per step: the same bits as two sweeps.
//
// The first step cannot stop (the caller's speed bound keeps every particle short of the
// trigger: a second step that runs on ahead cannot be undone). The second may, as a step of its
// own does: its prepares then go on, its rows do not.
#pragma once

#include <atomic>
#include <cstddef>
#include <vector>

#include <omp.h>

#include "slab_sweep.hpp"

namespace granular::md {

// What a swept pair of steps does around the rows, on the thread that sweeps, with its number.
class PairedSweepHooks {
 public:
  // Particles [begin, end), a slab, before any row of step `step` (0 or 1) reads them, once per
  // slab and step, by the thread whose run holds it; step 1's only after step 0's forces on the
  // slab are complete. False where step 1's drift passed the list's trigger (the sweep then runs
  // no more rows); step 0's answer is the caller's to check.
  virtual bool prepare(int step, std::size_t thread, std::size_t begin, std::size_t end) = 0;
  // Particles [begin, end), a slab: step 1's forces are complete (and the sweep did not stop).
  virtual void forces_complete(std::size_t thread, std::size_t begin, std::size_t end) = 0;

 protected:
  ~PairedSweepHooks() = default;
};

// Whether each step's rows returned true (a pair inside the core), and whether step 1 stopped:
// at a trigger, or at step 0's flag, after which the caller discards step 1.
struct PairedSweepOutcome {
  bool rows_flagged[2] = {false, false};
  bool stopped = false;
};

// Runs rows(begin, end) over every slab of `slab` twice, step 0 then step 1 slab by slab, on
// the calling team: each thread its contiguous run of slabs (as sweep_slabs). A thread sweeps its
// step-0 slabs in run_in_turn's order, and after each it prepares for step 1 those of its slabs
// that other threads' rows reach, once it can, and runs the step-1 slabs among its next few
// that are ready (their earlier-phase conflicts' step-1 rows done, the slabs they reach prepared
// for step 1 or preparable by this thread), without waiting; then the step-1 slabs left, in
// that order, waiting as sweep_slabs does. Step 0 never waits for step 1, and step 1's waits
// are sweep_slabs' own, so the pair cannot deadlock where a sweep cannot.
template <class Rows>
PairedSweepOutcome sweep_slab_pairs(const std::vector<std::size_t>& slab, Rows&& rows,
                                    PairedSweepHooks& hooks, bool parallel) {
  const std::size_t slabs = slab.size() - 1;
  std::vector<std::atomic<int>> done0(slabs), done1(slabs), prepared0(slabs), prepared1(slabs);
  std::vector<std::atomic<int>> completed(slabs);
  std::atomic<int> stop{0}, flagged0{0}, flagged1{0};
  auto complete = [&](const std::vector<std::atomic<int>>& done, std::size_t k) {
    bool all = true;
    for_each_writing_slab(k, slabs, [&](std::size_t q) {
      all = all && done[q].load(std::memory_order_acquire) != 0;
    });
    return all;
  };
  auto stopped = [&] { return stop.load(std::memory_order_acquire) != 0; };
#pragma omp parallel if (parallel)
  {
    const auto threads = static_cast<std::size_t>(omp_get_num_threads());
    const auto t = static_cast<std::size_t>(omp_get_thread_num());
    const std::size_t first = slabs * t / threads, last = slabs * (t + 1) / threads;
    const bool upward = t % 2 == 0;  // neighbours in opposite directions (run_in_turn)
    auto mine = [&](std::size_t q) { return first <= q && q < last; };
    auto prepare0 = [&](std::size_t q) {
      if (!mine(q)) return wait_until_done(prepared0[q]);
      if (prepared0[q].load(std::memory_order_relaxed) != 0) return;
      hooks.prepare(0, t, slab[q], slab[q + 1]);
      prepared0[q].store(1, std::memory_order_release);
    };
    // Step 1's prepare of slab q reads step 0's forces and overwrites the positions that step 0's
    // rows read: only once every step-0 row that reaches q has run.
    auto prepare1 = [&](std::size_t q) {
      if (!mine(q)) return wait_until_done(prepared1[q]);
      if (prepared1[q].load(std::memory_order_relaxed) != 0) return;
      for_each_writing_slab(q, slabs, [&](std::size_t w) { wait_until_done(done0[w]); });
      if (!hooks.prepare(1, t, slab[q], slab[q + 1])) stop.store(1, std::memory_order_release);
      prepared1[q].store(1, std::memory_order_release);
    };
    const std::vector<std::size_t> shared = slabs_reached_from_other_runs(first, last, slabs);
    auto rows1 = [&](std::size_t s) {  // after its prepares; none after a stop
      if (stopped()) return;
      if (rows(slab[s], slab[s + 1])) flagged1.store(1, std::memory_order_relaxed);
      done1[s].store(1, std::memory_order_release);
      for_each_reached_slab(s, slabs, [&](std::size_t k) {
        if (slab[k] < slab[k + 1] && complete(done1, k) &&
            completed[k].exchange(1, std::memory_order_acq_rel) == 0)
          hooks.forces_complete(t, slab[k], slab[k + 1]);
      });
    };
    std::vector<std::size_t> order;  // this thread's slabs in run_in_turn's order
    run_in_turn(first, last, upward, [&](std::size_t s) { order.push_back(s); });
    std::vector<char> taken(slabs, 0);  // step-1 slabs of this run already run
    auto ready1 = [&](std::size_t s) {
      bool ready = !stopped();
      for_each_earlier_conflict(s, slabs, [&](std::size_t q) {
        ready = ready && done1[q].load(std::memory_order_acquire) != 0;
      });
      for_each_reached_slab(s, slabs, [&](std::size_t q) {
        ready = ready && (prepared1[q].load(std::memory_order_acquire) != 0 ||
                          (mine(q) && complete(done0, q)));
      });
      return ready;
    };
    // Looks at the first kLookAhead step-1 slabs not yet run: the ready ones follow step 0's
    // front, bar the few at the run's ends that wait for its end. Looking at all of them after
    // each slab made the bookkeeping grow as the square of the slabs (96 at phi = 0.10).
    constexpr std::size_t kLookAhead = 12;
    std::size_t first_untaken = 0;
    auto run_ready_step1_slabs = [&] {
      // The shared slabs first, as soon as they can be: a neighbour's step-1 rows wait for them,
      // and at the periodic seam this thread's own rows of slab S - 2 wait for those (slab 0's)
      // of the neighbour that reach slab S - 1. Prepared only with the rows that reach them,
      // they left that chain to the end of the sweep on two threads.
      for (std::size_t q : shared)
        if (prepared1[q].load(std::memory_order_relaxed) == 0 && complete(done0, q)) prepare1(q);
      while (first_untaken < order.size() && taken[order[first_untaken]]) ++first_untaken;
      std::size_t looked = 0;
      for (std::size_t k = first_untaken; k < order.size() && looked < kLookAhead; ++k) {
        const std::size_t s = order[k];
        if (taken[s]) continue;
        ++looked;
        if (!ready1(s)) continue;
        taken[s] = 1;
        for_each_reached_slab(s, slabs, prepare1);  // waits for nothing: ready
        rows1(s);
      }
    };
    for (std::size_t q : shared) prepare0(q);
    for (std::size_t s : order) {
      for_each_earlier_conflict(s, slabs, [&](std::size_t q) { wait_until_done(done0[q]); });
      for_each_reached_slab(s, slabs, prepare0);
      if (rows(slab[s], slab[s + 1])) {  // step 1 would move a state that must be reported
        flagged0.store(1, std::memory_order_relaxed);
        stop.store(1, std::memory_order_release);
      }
      done0[s].store(1, std::memory_order_release);
      run_ready_step1_slabs();
    }
    for (std::size_t q : shared) prepare1(q);
    for (std::size_t s : order) {
      if (taken[s]) continue;
      for_each_earlier_conflict(s, slabs, [&](std::size_t q) { wait_until_done(done1[q], &stop); });
      // Even after a stop: every slab is still prepared once for step 1.
      for_each_reached_slab(s, slabs, prepare1);
      rows1(s);
    }
    // The slabs whose last writers two threads ran at once, each seeing the other's undone.
#pragma omp barrier
    if (!stopped()) {
#pragma omp for schedule(static)
      for (std::size_t k = 0; k < slabs; ++k)
        if (slab[k] < slab[k + 1] && completed[k].exchange(1, std::memory_order_acq_rel) == 0)
          hooks.forces_complete(t, slab[k], slab[k + 1]);
    }
  }
  PairedSweepOutcome outcome;
  outcome.rows_flagged[0] = flagged0.load() != 0;
  outcome.rows_flagged[1] = flagged1.load() != 0;
  outcome.stopped = stop.load() != 0;
  return outcome;
}

}  // namespace granular::md
