// The paired sweep's schedule (paired_sweep.hpp), checked on its own with rows and hooks that
// only record: whatever the thread count and the slabs' sizes, each step prepares every slab
// exactly once and before any of that step's rows that reach it; step 1 prepares a slab only
// once every step-0 row that reaches it has run (its forces are complete, its old positions
// read for the last time); no two rows that write a common slab run at once, in either step;
// the rows that write a slab run in phase order in each step (the order of a force's terms, on
// which the bits rest); each slab's step-1 forces are reported complete once, after their
// writers; and a stop, at a step-1 trigger or a step-0 flag, still prepares every slab once.
#include <gtest/gtest.h>

#include <atomic>
#include <mutex>
#include <string>
#include <thread>
#include <vector>

#include <omp.h>

#include "paired_sweep.hpp"
#include "slab_fixtures.hpp"

using namespace granular;
using fixtures::slab_of;

namespace {

constexpr std::size_t kNever = ~std::size_t{0};

struct Record {
  explicit Record(std::size_t slabs)
      : prepared{std::vector<std::atomic<int>>(slabs), std::vector<std::atomic<int>>(slabs)},
        rows_run{std::vector<std::atomic<int>>(slabs), std::vector<std::atomic<int>>(slabs)},
        running(slabs),
        completed(slabs),
        writer_phases{std::vector<std::vector<std::size_t>>(slabs),
                      std::vector<std::vector<std::size_t>>(slabs)} {}
  std::vector<std::atomic<int>> prepared[2], rows_run[2], running, completed;
  std::mutex mutex;  // for writer_phases
  std::vector<std::vector<std::size_t>> writer_phases[2];
  std::atomic<int> violations{0};
};

// Where the sweep is told to stop: step 1's prepare of slab `trigger_at` finds a particle past
// the trigger; step 0's (or step 1's) rows of slab `flag_at` find a pair in the core.
struct Stops {
  std::size_t trigger_at = kNever, flag0_at = kNever, flag1_at = kNever;
};

class RecordingHooks final : public md::PairedSweepHooks {
 public:
  RecordingHooks(const std::vector<std::size_t>& slab, Record& r, Stops stops)
      : slab_(slab), r_(r), stops_(stops) {}
  bool prepare(int step, std::size_t, std::size_t begin, std::size_t end) override {
    const std::size_t s = slab_of(slab_, begin, end), slabs = slab_.size() - 1;
    md::for_each_writing_slab(s, slabs, [&](std::size_t w) {
      if (r_.rows_run[step][w].load() != 0) ++r_.violations;  // a row of this step read it
      if (step == 1 && r_.rows_run[0][w].load() != 1) ++r_.violations;  // step 0 not done
    });
    r_.prepared[step][s].fetch_add(1);
    return !(step == 1 && s == stops_.trigger_at);
  }
  void forces_complete(std::size_t, std::size_t begin, std::size_t end) override {
    const std::size_t k = slab_of(slab_, begin, end);
    md::for_each_writing_slab(k, slab_.size() - 1, [&](std::size_t w) {
      if (r_.rows_run[1][w].load() != 1) ++r_.violations;
    });
    r_.completed[k].fetch_add(1);
  }

 private:
  const std::vector<std::size_t>& slab_;
  Record& r_;
  Stops stops_;
};

void sweep_and_check(const std::vector<std::size_t>& sizes, int threads, Stops stops) {
  const std::vector<std::size_t> slab = fixtures::boundaries(sizes);
  const std::size_t slabs = sizes.size();
  Record r(slabs);
  RecordingHooks hooks(slab, r, stops);
  auto rows = [&](std::size_t begin, std::size_t end) {
    const std::size_t s = slab_of(slab, begin, end);
    // A slab's step-1 rows come after its step-0 rows, which happen before (done0's release).
    const int step = r.rows_run[0][s].load() == 0 ? 0 : 1;
    md::for_each_reached_slab(s, slabs, [&](std::size_t q) {
      if (r.prepared[step][q].load() != 1) ++r.violations;  // rows before the slab's drift
      if (step == 0 && r.prepared[1][q].load() != 0) ++r.violations;  // moved on already
      if (r.running[q].fetch_add(1) != 0) ++r.violations;  // another writer at the same time
      std::lock_guard<std::mutex> lock(r.mutex);
      r.writer_phases[step][q].push_back(s % 3);
    });
    std::this_thread::yield();  // widen the window in which an overlap would show
    md::for_each_reached_slab(s, slabs, [&](std::size_t q) { r.running[q].fetch_sub(1); });
    r.rows_run[step][s].fetch_add(1);
    return s == (step == 0 ? stops.flag0_at : stops.flag1_at);
  };
  omp_set_num_threads(threads);
  const md::PairedSweepOutcome outcome = md::sweep_slab_pairs(slab, rows, hooks, true);
  const bool stopped = stops.trigger_at < slabs || stops.flag0_at < slabs;
  const std::string what = "threads " + std::to_string(threads) + ", slabs " +
                           std::to_string(slabs) + ", trigger " + std::to_string(stops.trigger_at) +
                           ", flag0 " + std::to_string(stops.flag0_at);
  EXPECT_EQ(r.violations.load(), 0) << what;
  EXPECT_EQ(outcome.stopped, stopped) << what;
  EXPECT_EQ(outcome.rows_flagged[0], stops.flag0_at < slabs) << what;
  if (!stopped) {
    EXPECT_EQ(outcome.rows_flagged[1], stops.flag1_at < slabs) << what;
  }
  for (std::size_t s = 0; s < slabs; ++s) {
    const std::string where = what + ", slab " + std::to_string(s);
    EXPECT_EQ(r.prepared[0][s].load(), 1) << where;
    EXPECT_EQ(r.prepared[1][s].load(), 1) << where;
    EXPECT_EQ(r.rows_run[0][s].load(), 1) << where;
    if (stopped) {
      EXPECT_LE(r.rows_run[1][s].load(), 1) << where;
    } else {
      EXPECT_EQ(r.rows_run[1][s].load(), 1) << where;
      EXPECT_EQ(r.completed[s].load(), sizes[s] > 0 ? 1 : 0) << where;
    }
    for (int step = 0; step < 2; ++step) {  // the writers of slab s in phase order
      const auto& phases = r.writer_phases[step][s];
      for (std::size_t k = 1; k < phases.size(); ++k)
        EXPECT_LE(phases[k - 1], phases[k]) << where << ", step " << step;
    }
  }
}

}  // namespace

TEST(PairedSweep, EachStepPreparesEverySlabOnceAndSumsInPhaseOrder) {
  for (int threads : {1, 2, 3, 4}) {
    sweep_and_check(fixtures::kSlabSizes, threads, {});
    sweep_and_check({5000, 20, 4000}, threads, {});
    sweep_and_check({9000}, threads, {});
  }
}

// A second step's prepare that finds a particle past the trigger stops its rows; a pair in the
// core found by the first step's rows stops the second step too (the engine reports the first
// step's state). Either way every slab is still prepared once for each step, and no rows run
// twice. A flag of the second step's rows stops nothing.
TEST(PairedSweep, AStopStillPreparesEverySlabOnceForEachStep) {
  const std::size_t last = fixtures::kSlabSizes.size() - 1;
  for (int threads : {1, 2, 3})
    for (std::size_t at : {std::size_t{0}, std::size_t{7}, last}) {
      sweep_and_check(fixtures::kSlabSizes, threads, {at, kNever, kNever});
      sweep_and_check(fixtures::kSlabSizes, threads, {kNever, at, kNever});
      sweep_and_check(fixtures::kSlabSizes, threads, {kNever, kNever, at});
    }
}
