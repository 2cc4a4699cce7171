// The slab sweep's schedule (slab_sweep.hpp), checked on its own with rows and hooks that only
// record: whatever the thread count and the slabs' sizes (empty ones, ones larger than a
// reduction block), every slab is prepared exactly once and before any rows that reach it, no
// two slabs that write a common slab run at once, every block is finished exactly once and only
// after the rows of every slab that writes into it, and a stopped sweep still prepares every
// slab and runs no rows after the stop was seen.
#include <gtest/gtest.h>

#include <algorithm>
#include <atomic>
#include <cmath>
#include <thread>
#include <vector>

#include <omp.h>

#include "engine.hpp"
#include "initial_state.hpp"
#include "reduction.hpp"
#include "slab_fixtures.hpp"
#include "slab_sweep.hpp"

using namespace granular;
using fixtures::boundaries;
using fixtures::slab_of;

namespace {

struct Record {
  explicit Record(std::size_t slabs, std::size_t blocks)
      : prepared(slabs), rows_run(slabs), running(slabs), finished(blocks) {}
  std::vector<std::atomic<int>> prepared, rows_run, running, finished;
  std::atomic<int> violations{0};
};

class RecordingHooks final : public md::SweepHooks {
 public:
  RecordingHooks(const std::vector<std::size_t>& slab, std::size_t n, Record& r, bool finishes,
                 std::size_t stop_at)
      : SweepHooks(finishes), slab_(slab), n_(n), r_(r), stop_at_(stop_at) {}
  bool prepare(std::size_t, std::size_t begin, std::size_t end) override {
    const std::size_t s = slab_of(slab_, begin, end);
    // Nothing that reads the slab may have run yet.
    md::for_each_writing_slab(s, slab_.size() - 1, [&](std::size_t w) {
      if (r_.rows_run[w].load() != 0) ++r_.violations;
    });
    r_.prepared[s].fetch_add(1);
    return s != stop_at_;
  }
  void finish_block(std::size_t, std::size_t b) override {
    const std::size_t begin = b * md::kReductionBlock;
    const std::size_t end = std::min(n_, begin + md::kReductionBlock);
    const std::size_t slabs = slab_.size() - 1;
    for (std::size_t k = 0; k < slabs; ++k)
      if (slab_[k] < end && slab_[k + 1] > begin)
        md::for_each_writing_slab(k, slabs, [&](std::size_t w) {
          if (r_.rows_run[w].load() == 0) ++r_.violations;
        });
    r_.finished[b].fetch_add(1);
  }

 private:
  const std::vector<std::size_t>& slab_;
  std::size_t n_;
  Record& r_;
  std::size_t stop_at_;
};

void sweep_and_check(const std::vector<std::size_t>& sizes, int threads, bool finishes,
                     std::size_t stop_at) {
  const std::vector<std::size_t> slab = boundaries(sizes);
  const std::size_t slabs = sizes.size(), n = slab.back();
  const std::size_t blocks = (n + md::kReductionBlock - 1) / md::kReductionBlock;
  Record r(slabs, blocks);
  RecordingHooks hooks(slab, n, r, finishes, stop_at);
  auto rows = [&](std::size_t begin, std::size_t end) {
    const std::size_t s = slab_of(slab, begin, end);
    md::for_each_reached_slab(s, slabs, [&](std::size_t q) {
      if (r.prepared[q].load() != 1) ++r.violations;  // rows before their slabs' drift
      // Two slabs that write a common slab must not run at once (the phases' purpose).
      if (r.running[q].fetch_add(1) != 0) ++r.violations;
    });
    std::this_thread::yield();  // widen the window in which an overlap would show
    md::for_each_reached_slab(s, slabs, [&](std::size_t q) { r.running[q].fetch_sub(1); });
    r.rows_run[s].fetch_add(1);
    return false;
  };
  omp_set_num_threads(threads);
  const md::SweepOutcome outcome = md::sweep_slabs(slab, n, rows, &hooks, /*parallel=*/true);
  const std::string what = "threads " + std::to_string(threads);
  EXPECT_EQ(r.violations.load(), 0) << what;
  EXPECT_EQ(outcome.stopped, stop_at < slabs) << what;
  for (std::size_t s = 0; s < slabs; ++s) {
    EXPECT_EQ(r.prepared[s].load(), 1) << what << ", slab " << s;
    if (stop_at >= slabs) {
      EXPECT_EQ(r.rows_run[s].load(), 1) << what << ", slab " << s;
    } else {
      EXPECT_LE(r.rows_run[s].load(), 1) << what << ", slab " << s;
    }
  }
  for (std::size_t b = 0; b < blocks; ++b)
    EXPECT_EQ(r.finished[b].load(), finishes ? 1 : 0) << what << ", block " << b;
}

}  // namespace

TEST(SlabSweep, EverySlabIsPreparedOnceAndEveryBlockFinishedAfterItsWriters) {
  for (int threads : {1, 2, 3, 4})
    sweep_and_check(fixtures::kSlabSizes, threads, true, fixtures::kSlabSizes.size());
}

TEST(SlabSweep, ThreeSlabsAndOneSlabAreSweptToo) {
  for (int threads : {1, 2, 3}) {
    sweep_and_check({5000, 20, 4000}, threads, true, 3);
    sweep_and_check({9000}, threads, true, 1);
  }
}

// A prepare that finds a particle past the trigger stops the sweep: every slab is still
// prepared exactly once, so that every particle is kicked and drifted once, and no slab's rows
// run twice.
TEST(SlabSweep, AStoppedSweepStillPreparesEverySlabOnce) {
  for (int threads : {1, 2, 3})
    for (std::size_t stop_at : {std::size_t{0}, std::size_t{7}, fixtures::kSlabSizes.size() - 1})
      sweep_and_check(fixtures::kSlabSizes, threads, false, stop_at);
}

// The engine's swept steps against its separate passes, small enough for the sanitizer preset
// (which runs the unit tier only; the full comparison is Reproducibility.SweptSteps...): a
// heated frictional run with its books, a frictional free cooling with its books (blocks
// finished in the sweep, as with heating) and a conservative run two steps to a sweep, on two
// threads, across builds.
TEST(SlabSweep, SweptEngineStepsGiveTheBitsOfSeparatePasses) {
  const md::Box box(std::cbrt(3000 * M_PI / 6.0 / 0.3));
  const md::Particles start = md::relaxed_lattice(3000, box, 1.0, 4, md::Physics{}, 50);
  omp_set_num_threads(2);
  enum { kHeatedBooked, kCoolingBooked, kConservative };
  for (const int model : {kHeatedBooked, kCoolingBooked, kConservative}) {
    md::Physics physics;
    if (model != kConservative) physics.mu = 0.1;
    if (model == kHeatedBooked) physics.xi = 0.4;
    md::Engine swept(start, box, physics), passes(start, box, physics);
    swept.set_swept_steps(md::Engine::SweptSteps::kAlways);
    swept.set_paired_steps(md::Engine::PairedSteps::kAlways);  // unheated: two to a sweep
    passes.set_swept_steps(md::Engine::SweptSteps::kNever);
    for (int call = 0; call < 5; ++call) swept.run_steps(40), passes.run_steps(40);
    ASSERT_GT(swept.neighbor_list().builds(), 2) << model;
    EXPECT_GT(swept.swept_steps(), 150) << model;
    EXPECT_EQ(swept.paired_steps() > 150, model == kConservative) << model;
    EXPECT_EQ(swept.particles().x, passes.particles().x) << model;
    EXPECT_EQ(swept.particles().vz, passes.particles().vz) << model;
    EXPECT_EQ(swept.particles().fy, passes.particles().fy) << model;
    if (model != kConservative) {
      EXPECT_EQ(swept.friction_work(), passes.friction_work()) << model;
    }
  }
}
