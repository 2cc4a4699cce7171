// Steps as one sweep over the slabs: each slab's first half-kick, forces' zeroing and drift just
// before the first rows that read it, and, with heating, each block's second half-kick and
// noise once its forces are complete (slab_sweep.hpp). As separate passes each streamed every
// particle through the caches, and the rows then fetched their partners from memory again; in
// the sweep a slab's particles are still in L2 from the drift to the rows to the heating.
//
// The same operations on each particle, in the same order, as the passes of engine.cpp, and
// the same fixed blocks for the sums, so the same bits (Reproducibility tests).
//
// What a sweep cannot do is rebuild the list halfway: when the drift of some slab takes a
// particle past the trigger, rows of others have run with the old list.
// - Without heating and books a sweep then stops: it prepares the slabs left, and the step
//   rebuilds the list and computes the forces anew from zero, as the step of separate passes did
//   after its pass. Once per list build, half a pair loop is thrown away.
// - A heated sweep has by then finished blocks, which cannot be undone. So a heated step is
//   swept only where `travelled` plus dt times a bound on any speed after the kick stays below
//   the distance at which a chunk is tested at all (particle_passes.hpp). The step before finds
//   the bound, the largest |v + h f| (the next kick's velocity before the mean it removes) plus
//   |mean|, over each block right after its heating, where the velocities and forces are in L2.
#include <cstddef>
#include <limits>
#include <stdexcept>
#include <vector>

#include <omp.h>

#include "engine.hpp"
#include "particle_passes.hpp"
#include "reduction.hpp"

namespace granular::md {

// What a sweep's threads found, each a cache line of its own, so that they do not share one.
struct alignas(64) SweepFindings {
  DriftFindings drift;
  double kicked_v2max = 0.0;  // with heating, for the next step's bound
};

namespace {

// The sweep's hooks: kick and drift before the rows (kKicks half-kicks, less `mean` first), and
// finish(findings, block, begin, end) after.
template <int kKicks, class Finish>
class StepHooks final : public SweepHooks {
 public:
  StepHooks(Particles& p, const NeighborList& list, double dt, double travelled,
            const std::array<double, 3>* mean, std::vector<SweepFindings>& found, Finish& finish,
            bool finishes)
      : SweepHooks(finishes),
        p_(p),
        list_(list),
        dt_(dt),
        travelled_(travelled),
        mean_(mean),
        found_(found),
        finish_(finish) {}

  bool prepare(std::size_t thread, std::size_t begin, std::size_t end) override {
    DriftFindings slab;
    kick_and_drift_range<kKicks>(p_, 0.5 * dt_, list_, dt_, travelled_, mean_, begin, end, slab);
    DriftFindings& all = found_[thread].drift;
    all.v2max = std::max(all.v2max, slab.v2max);
    all.moved_far = all.moved_far || slab.moved_far;
    return !slab.moved_far;
  }
  void finish_block(std::size_t thread, std::size_t block) override {
    const std::size_t begin = block * kReductionBlock;
    const std::size_t end = std::min(p_.size(), begin + kReductionBlock);
    finish_(found_[thread], block, begin, end);
  }

 private:
  Particles& p_;
  const NeighborList& list_;
  double dt_, travelled_;
  const std::array<double, 3>* mean_;
  std::vector<SweepFindings>& found_;
  Finish& finish_;
};

}  // namespace

// One sweep of a step, with finish(findings, block, begin, end) after each block's forces if
// `finishes`. Returns what the threads found, and sets `travelled_`.
template <int kKicks, class Finish>
SweepFindings Engine::sweep_step(const std::array<double, 3>* mean, Finish& finish, bool finishes) {
  std::vector<SweepFindings> found(static_cast<std::size_t>(omp_get_max_threads()));
  StepHooks<kKicks, Finish> hooks(particles_, list_, physics_.dt, travelled_, mean, found, finish,
                                  finishes);
  compute_forces(&hooks);
  SweepFindings all;
  for (const SweepFindings& f : found) {
    all.drift.v2max = std::max(all.drift.v2max, f.drift.v2max);
    all.drift.moved_far = all.drift.moved_far || f.drift.moved_far;
    all.kicked_v2max = std::max(all.kicked_v2max, f.kicked_v2max);
  }
  travelled_ = travelled_after(travelled_, physics_.dt, all.drift.v2max, box_);
  ++swept_steps_;
  return all;
}

// Without heating and books: the kick is this step's first half-kick and, with kKicks = 2, the
// last step's second.
template <int kKicks>
void Engine::advance_swept_kicks() {
  ++step_;
  auto none = [](SweepFindings&, std::size_t, std::size_t, std::size_t) {};
  if (!sweep_step<kKicks>(nullptr, none, /*finishes=*/false).drift.moved_far) return;
  // Stopped: every particle is kicked and drifted, and the forces are partial sums.
  rebuild_list(step_);  // for this step's forces, computed anew from the zero it leaves
  compute_forces();
}

bool Engine::next_step_cannot_trigger() const {
  return travelled_ + physics_.dt * next_speed_bound_ < untested_distance(list_);
}

void Engine::find_speed_bound(const std::array<double, 3>& mean, double step_travel) {
  next_speed_bound_ = std::numeric_limits<double>::infinity();
  // A step like this one would reach the trigger: the next is not swept, and needs no bound.
  if (travelled_ + step_travel >= untested_distance(list_)) return;
  next_speed_bound_ = speed_bound(largest_kicked_speed2(0.5 * physics_.dt), mean);
}

double Engine::largest_kicked_speed2(double h) const {
  const Particles& p = particles_;
  const std::size_t n = p.size(), chunks = (n + kChunk - 1) / kChunk;
  double v2max = 0.0;
#pragma omp parallel for schedule(static) reduction(max : v2max) if (n >= kParallelPassFrom)
  for (std::size_t c = 0; c < chunks; ++c)
    v2max = std::max(v2max, kicked_speed2(p, h, c * kChunk, std::min(n, (c + 1) * kChunk)));
  return v2max;
}

// With heating: each block's second half-kick, noise and books in the heating's own kernel, and
// its sums in the block's slot, added in block order once all are done, as in the heating's own
// pass.
template <bool kFriction>
void Engine::advance_heated_swept() {
  const double h = 0.5 * physics_.dt;
  Particles& p = particles_;
  if constexpr (kFriction) book_first_kick_friction_work();
  const std::optional<std::array<double, 3>> mean = mean_to_remove_;
  mean_to_remove_.reset();
  ++step_;
  constexpr std::size_t kSums = WhiteNoiseHeating::kSums<kFriction>;
  const std::size_t blocks = (p.size() + kReductionBlock - 1) / kReductionBlock;
  std::vector<std::array<double, kSums>> partial(blocks);
  auto heat = [&](SweepFindings& f, std::size_t block, std::size_t begin, std::size_t end) {
    heating_->kick_block</*kHalfKick=*/true, kFriction>(p, step_, h, begin, end, partial[block]);
    // A pass of its own over the block, in L2: inside the heating's loop, or over each 32
    // particles after it, this cost 3 to 4 times as much (0.7 against 0.25 ns a particle, in a
    // harness of its own).
    f.kicked_v2max = std::max(f.kicked_v2max, kicked_speed2(p, h, begin, end));
  };
  // The bound keeps every particle short of the trigger (next_step_cannot_trigger): one past it is
  // a bug here.
  const SweepFindings found = sweep_step<1>(mean ? &*mean : nullptr, heat, /*finishes=*/true);
  if (found.drift.moved_far)
    throw std::logic_error("a heated swept step's drift took a particle past the list's trigger");
  const auto pass =
      heating_->finish_pass<(kFriction ? 2 : 0)>(p.size(), sum_in_block_order(partial));
  heating_work_ += pass.energy_added;
  mean_to_remove_ = pass.mean;
  if constexpr (kFriction) book_friction_work(pass.extra);
  next_speed_bound_ = speed_bound(found.kicked_v2max, pass.mean);
}

// Without heating, with the books: each block's second half-kick and the friction's sums in the
// books' own loop, the sums in the block's slot, added in block order once all are done, as in
// the books' pass (deterministic_range_sum's blocks).
void Engine::advance_booked_swept() {
  const double h = 0.5 * physics_.dt;
  Particles& p = particles_;
  book_first_kick_friction_work();
  ++step_;
  const std::size_t blocks = (p.size() + kReductionBlock - 1) / kReductionBlock;
  std::vector<std::array<double, 2>> partial(blocks);
  auto books = [&](SweepFindings& f, std::size_t block, std::size_t begin, std::size_t end) {
    second_half_kick_with_books(p, h, begin, end, partial[block]);
    f.kicked_v2max = std::max(f.kicked_v2max, kicked_speed2(p, h, begin, end));
  };
  const SweepFindings found = sweep_step<1>(nullptr, books, /*finishes=*/true);
  if (found.drift.moved_far)
    throw std::logic_error("a booked swept step's drift took a particle past the list's trigger");
  book_friction_work(sum_in_block_order(partial));
  next_speed_bound_ = speed_bound(found.kicked_v2max, {0.0, 0.0, 0.0});
}

template void Engine::advance_swept_kicks<1>();
template void Engine::advance_swept_kicks<2>();
template void Engine::advance_heated_swept<true>();
template void Engine::advance_heated_swept<false>();

}  // namespace granular::md
