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
  WhiteNoiseHeating(double xi, double dt, std::uint64_t seed);

  // Kicks every particle for step `step` and removes the mean velocity. Returns the kinetic
  // energy added (total, not per particle). `before(begin, end)` runs on each chunk of particles
  // just before its kicks: the engine's second half-kick of velocity Verlet goes there, so that
  // the velocities are streamed once for both (one pass fewer per step; the same operations per
  // particle, so the same bits).
  template <class BeforeChunk>
  double apply(Particles& p, std::int64_t step, BeforeChunk&& before);
  double apply(Particles& p, std::int64_t step) {
    return apply(p, step, [](std::size_t, std::size_t) {});
  }
  std::uint64_t draws() const { return draws_; }  // uniform variates consumed so far
  void set_draws(std::uint64_t draws) { draws_ = draws; }

 private:
  // The mean removal, and the energy added from the sums of v^2 before, and v, v^2 after.
  double finish(Particles& p, const std::array<double, 5>& sums);

  double amplitude_;  // sqrt(12 xi^2 dt)
  std::uint64_t seed_;
  std::uint64_t draws_ = 0;
};

template <class BeforeChunk>
double WhiteNoiseHeating::apply(Particles& p, std::int64_t step, BeforeChunk&& before) {
  const std::size_t n = p.size();
  // One pass: kick, and sum v^2 before and v, v^2 after; kinetic energy after removing the mean
  // velocity V is then sum v^2/2 - N V^2/2, exactly for m = 1. The sums run in kPhiloxLanes
  // lane-wise partials, added in lane order at the end of each fixed block: still independent of
  // the thread count, and the lanes vectorise where a single running sum could not.
  const auto sums = deterministic_range_sum<5>(
      n, [&](std::size_t begin, std::size_t end, std::array<double, 5>& acc) {
        PhiloxLanes kicks;
        std::array<std::int32_t, kPhiloxLanes> tail_tags{};
        alignas(64) std::array<std::array<double, kPhiloxLanes>, 5> partial{};
        double* const vx = p.vx.data();
        double* const vy = p.vy.data();
        double* const vz = p.vz.data();
        for (std::size_t first = begin; first < end; first += kPhiloxLanes) {
          const std::size_t count = std::min(kPhiloxLanes, end - first);
          before(first, first + count);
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
        for (std::size_t k = 0; k < 5; ++k)
          for (std::size_t l = 0; l < kPhiloxLanes; ++l) acc[k] += partial[k][l];
      });
  return finish(p, sums);
}

}  // namespace granular::md
