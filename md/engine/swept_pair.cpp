// Two steps as one sweep over the slabs, without heating and books (paired_sweep.hpp): the
// second step's kick, drift and rows follow the first step's a few slabs behind, so that at
// N = 350000 a slab comes from memory once for both steps instead of once for each.
//
// The same operations on each particle as two swept steps (swept_step.cpp), so the same bits
// (Reproducibility tests). What the pair adds is a bound:
// - The second step's kick reads the first step's forces, so it runs before the first step's
//   last drift, and a rebuild then could no longer undo it. A pair therefore runs only where
//   the step before bounded every speed after the first step's kick (the largest |v + 2 h f|,
//   found over each slab right after its forces were complete, where they are in L2) and that
//   bound keeps the first step short of the trigger; near a build, the steps are swept one at a
//   time.
// - The second step's displacement tests need `travelled` after the first step, which its last
//   drift fixes: they take the bound's instead. A larger `travelled` only tests more chunks, and
//   a test's answer does not depend on it.
// - The second step may stop at the trigger, as a step of its own does.
#include <cmath>
#include <cstddef>
#include <limits>
#include <stdexcept>
#include <vector>

#include <fmt/format.h>
#include <omp.h>

#include "engine.hpp"
#include "particle_passes.hpp"

namespace granular::md {
namespace {

// What a pair's threads found, each a cache line of its own.
struct alignas(64) PairFindings {
  DriftFindings drift[2];
  double kicked_v2max = 0.0;  // after the second step, for the next pair's bound
};

class PairHooks final : public PairedSweepHooks {
 public:
  PairHooks(Particles& p, const NeighborList& list, double dt, double travelled0, double travelled1,
            std::vector<PairFindings>& found)
      : p_(p), list_(list), dt_(dt), travelled_{travelled0, travelled1}, found_(found) {}

  bool prepare(int step, std::size_t thread, std::size_t begin, std::size_t end) override {
    DriftFindings slab;
    kick_and_drift_range<2>(p_, 0.5 * dt_, list_, dt_, travelled_[step], nullptr, begin, end, slab);
    DriftFindings& all = found_[thread].drift[step];
    all.v2max = std::max(all.v2max, slab.v2max);
    all.moved_far = all.moved_far || slab.moved_far;
    return !slab.moved_far;
  }
  // The next kick adds h f twice: |v + 2 h f| within the bound's slack of it.
  void forces_complete(std::size_t thread, std::size_t begin, std::size_t end) override {
    double& v2max = found_[thread].kicked_v2max;
    v2max = std::max(v2max, kicked_speed2(p_, dt_, begin, end));
  }

 private:
  Particles& p_;
  const NeighborList& list_;
  double dt_;
  double travelled_[2];
  std::vector<PairFindings>& found_;
};

}  // namespace

bool Engine::pairs_steps() const {
  return pairing_ == PairedSteps::kAlways ||
         (pairing_ == PairedSteps::kOnOneThread && omp_get_max_threads() == 1);
}

void Engine::advance_swept_pair() {
  const double dt = physics_.dt, start = travelled_;
  const double bound2 = next_speed_bound_ * next_speed_bound_;
  next_speed_bound_ = std::numeric_limits<double>::infinity();
  std::vector<PairFindings> found(static_cast<std::size_t>(omp_get_max_threads()));
  PairHooks hooks(particles_, list_, dt, start, travelled_after(start, dt, bound2, box_), found);
  const PairedSweepOutcome outcome = force_->compute_pair(particles_, list_, box_, hooks);
  PairFindings all;
  for (const PairFindings& f : found) {
    for (int s = 0; s < 2; ++s) {
      all.drift[s].v2max = std::max(all.drift[s].v2max, f.drift[s].v2max);
      all.drift[s].moved_far = all.drift[s].moved_far || f.drift[s].moved_far;
    }
    all.kicked_v2max = std::max(all.kicked_v2max, f.kicked_v2max);
  }
  if (all.drift[0].moved_far)
    throw std::logic_error("a paired sweep's first drift took a particle past the list's trigger");
  swept_steps_ += 2;
  paired_steps_ += 2;
  travelled_ = travelled_after(start, dt, all.drift[0].v2max, box_);
  ++step_;
  if (outcome.rows_flagged[0]) return report_first_of_pair_in_core();
  travelled_ = travelled_after(travelled_, dt, all.drift[1].v2max, box_);
  ++step_;
  if (outcome.stopped) {  // every particle is kicked and drifted, and the forces are partial sums
    rebuild_list(step_);  // for this step's forces, computed anew
  } else if (!outcome.rows_flagged[1]) {
    next_speed_bound_ = speed_bound(all.kicked_v2max, {0.0, 0.0, 0.0});
    return;
  }
  zero_forces(particles_, 0, particles_.size());
  compute_forces();  // after a flag, throws with the pair inside the core
  if (outcome.rows_flagged[1] && !outcome.stopped)
    throw std::logic_error("a paired sweep's rows flagged a pair in the core that was not found");
}

// The first step's rows found a pair inside the core, and the second step's kick and drift ran
// on from that state. They are undone to rounding (x -= dt v, and v -= 2 h f with the forces
// computed again there), so that the error names the first step's state, as the steps one at a
// time do.
void Engine::report_first_of_pair_in_core() {
  Particles& p = particles_;
  const double dt = physics_.dt, h = 0.5 * dt;
  for (std::size_t i = 0; i < p.size(); ++i) {
    p.x[i] -= dt * p.vx[i];
    p.y[i] -= dt * p.vy[i];
    p.z[i] -= dt * p.vz[i];
  }
  zero_forces(p, 0, p.size());
  const CoreOverlap overlap = force_->compute(p, list_, box_, nullptr);
  for (std::size_t i = 0; i < p.size(); ++i) {
    p.vx[i] -= 2.0 * h * p.fx[i];
    p.vy[i] -= 2.0 * h * p.fy[i];
    p.vz[i] -= 2.0 * h * p.fz[i];
  }
  throw_if_inside_core(overlap);
  throw NumericalError(fmt::format(
      "step {} (t = {:.6g}): a pair came within rounding of the hard core R1 = {:g}: reduce [run] "
      "dt",
      step_, time(), physics_.shell.R1));
}

}  // namespace granular::md
