// White-noise heating, the paper's rule: after each step, v_{i,a} += sqrt(12 xi^2 dt) (u - 1/2)
// with u uniform in [0, 1), so one kick has variance xi^2 dt; then the centre-of-mass velocity is
// subtracted from every particle. The noise of particle `tag` at step `s` is Philox(seed,
// kWhiteNoise; s, tag): independent of thread count, particle order and restarts.
#pragma once

#include <algorithm>
#include <array>
#include <cstdint>

#include "batched_rng.hpp"
#include "particles.hpp"
#include "reduction.hpp"

namespace granular::md {

class WhiteNoiseHeating {
 public:
  // Particles per call of the pass's hooks; a multiple of the Philox batch, so that each
  // particle's lane in the sums is the same as with one batch per call.
  static constexpr std::size_t kHookChunk = 256;
  static_assert(kHookChunk % kPhiloxLanes == 0);

  WhiteNoiseHeating(double xi, double dt, std::uint64_t seed);

  // What a pass did: the kinetic energy added (total, not per particle) once the mean velocity
  // is removed, that mean, and the sums that the chunk hooks added (see kick).
  template <std::size_t kExtra>
  struct Pass {
    double energy_added = 0.0;
    std::array<double, 3> mean{};
    std::array<double, kExtra> extra{};
  };

  // Kicks every particle for step `step` and finds the mean velocity, which the caller then
  // subtracts from every particle: in a pass of its own (remove_mean), or, as the engine does,
  // first thing in its next pass over the velocities (one pass fewer per step, 5% of a full step
  // at N = 32000; the same operations per particle, so the same bits). The engine's second
  // half-kick of velocity Verlet goes into this pass, for the same reason:
  // `hooks.before(begin, end, extra)` runs on each chunk of particles just before its kicks and
  // `hooks.after(begin, end, extra)` just after, each adding its contributions to kExtra sums
  // (fixed blocks, so the sums do not depend on the thread count).
  template <std::size_t kExtra, class Hooks>
  Pass<kExtra> kick(Particles& p, std::int64_t step, Hooks&& hooks);
  static void remove_mean(Particles& p, const std::array<double, 3>& mean);
  // The whole rule: the kicks, then the mean removed. Returns the energy added.
  double apply(Particles& p, std::int64_t step) {
    struct None {
      void before(std::size_t, std::size_t, double*) {}
      void after(std::size_t, std::size_t, double*) {}
    };
    const auto pass = kick<0>(p, step, None{});
    remove_mean(p, pass.mean);
    return pass.energy_added;
  }
  std::uint64_t draws() const { return draws_; }  // uniform variates consumed so far
  void set_draws(std::uint64_t draws) { draws_ = draws; }

 private:
  // The mean velocity, and the energy added, from the sums of v^2 before, and v, v^2 after.
  // Returns the energy added; `mean` receives the mean velocity to remove.
  double finish(std::size_t n, const double* sums, std::array<double, 3>& mean);

  double amplitude_;  // sqrt(12 xi^2 dt)
  std::uint64_t seed_;
  std::uint64_t draws_ = 0;
};

template <std::size_t kExtra, class Hooks>
WhiteNoiseHeating::Pass<kExtra> WhiteNoiseHeating::kick(Particles& p, std::int64_t step,
                                                        Hooks&& hooks) {
  const std::size_t n = p.size();
  // One pass: kick, and sum v^2 before and v, v^2 after; kinetic energy after removing the mean
  // velocity V is then sum v^2/2 - N V^2/2, exactly for m = 1. The sums run in kPhiloxLanes
  // lane-wise partials, added in lane order at the end of each fixed block: still independent of
  // the thread count, and the lanes vectorise where a single running sum could not.
  const auto sums = deterministic_range_sum<5 + kExtra>(
      n, [&](std::size_t begin, std::size_t end, std::array<double, 5 + kExtra>& acc) {
        PhiloxLanes kicks;
        std::array<std::int32_t, kPhiloxLanes> tail_tags{};
        alignas(64) std::array<std::array<double, kPhiloxLanes>, 5> partial{};
        double* const vx = p.vx.data();
        double* const vy = p.vy.data();
        double* const vz = p.vz.data();
        // The hooks take 256 particles at a time (their loops' set-up and sums' reduction
        // amortised; the chunk's velocities, forces and friction forces stay in L1 between
        // them), the kicks 32 (a Philox batch).
        for (std::size_t group = begin; group < end; group += kHookChunk) {
          const std::size_t group_end = std::min(end, group + kHookChunk);
          hooks.before(group, group_end, acc.data() + 5);
          for (std::size_t first = group; first < group_end; first += kPhiloxLanes) {
            const std::size_t count = std::min(kPhiloxLanes, group_end - first);
            const std::int32_t* tags = &p.tag[first];
            if (count < kPhiloxLanes) {  // the block's ragged end: pad with tag 0, unused
              std::copy_n(tags, count, tail_tags.begin());
              tags = tail_tags.data();
            }
            kick_lanes(seed_, static_cast<std::uint64_t>(step), tags, kicks);
            for (std::size_t l = 0; l < count; ++l) {
              const std::size_t i = first + l;
              partial[0][l] += vx[i] * vx[i] + vy[i] * vy[i] + vz[i] * vz[i];
              vx[i] += amplitude_ * (to_unit32(kicks.word[0][l]) - 0.5);
              vy[i] += amplitude_ * (to_unit32(kicks.word[1][l]) - 0.5);
              vz[i] += amplitude_ * (to_unit32(kicks.word[2][l]) - 0.5);
              partial[1][l] += vx[i];
              partial[2][l] += vy[i];
              partial[3][l] += vz[i];
              partial[4][l] += vx[i] * vx[i] + vy[i] * vy[i] + vz[i] * vz[i];
            }
          }
          hooks.after(group, group_end, acc.data() + 5);
        }
        for (std::size_t k = 0; k < 5; ++k)
          for (std::size_t l = 0; l < kPhiloxLanes; ++l) acc[k] += partial[k][l];
      });
  Pass<kExtra> pass;
  pass.energy_added = finish(n, sums.data(), pass.mean);
  std::copy_n(sums.begin() + 5, kExtra, pass.extra.begin());
  return pass;
}

}  // namespace granular::md
