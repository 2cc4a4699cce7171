// White-noise heating, the paper's rule: after each step, v_{i,a} += sqrt(12 xi^2 dt) (u - 1/2)
// with u uniform in [0, 1), so one kick has variance xi^2 dt; then the centre-of-mass velocity is
// subtracted from every particle. The noise of particle `tag` at step `s` is ARS-4x32-7(seed,
// kWhiteNoise; s, tag) (rng.hpp's kick_block): independent of thread count, particle order and
// restarts.
#pragma once

#include <algorithm>
#include <array>
#include <cstdint>

#include "batched_rng.hpp"
#include "heating_group.hpp"
#include "particles.hpp"
#include "reduction.hpp"

namespace granular::md {

class WhiteNoiseHeating {
 public:
  WhiteNoiseHeating(double xi, double dt, std::uint64_t seed);

  // What a pass did: the kinetic energy added (total, not per particle) once the mean velocity
  // is removed, that mean, and, with the books (kick), the friction's two power sums.
  template <std::size_t kExtra>
  struct Pass {
    double energy_added = 0.0;
    std::array<double, 3> mean{};
    std::array<double, kExtra> extra{};
  };

  // Kicks every particle for step `step` and finds the mean velocity, which the caller then
  // subtracts from every particle: in a pass of its own (remove_mean), or, as the engine does,
  // first thing in its next pass over the velocities (one pass fewer per step, 3% of a full step
  // at N = 32000; the same operations per particle, so the same bits).
  //
  // The engine's work on the velocities at this point goes into the same loop, particle by
  // particle, so that they are read and written once: with kHalfKick, velocity Verlet's second
  // half-kick v += h f before the noise (the same operation as a pass of its own, so the same
  // bits); with kBooks as well, the friction's books (Engine::book_friction_work): the power
  // ff.(v + h f/2) of the friction part ff at the velocities before the half-kick and after the
  // noise, as Pass::extra = {before, after} (Engine::book_friction_work: why the mean removed
  // later needs no sum of its own); then the friction parts are zeroed for the next force call.
  // Separate loops over each 256 particles for those cost 7% of a booked step.
  template <bool kHalfKick, bool kBooks>
  Pass<kBooks ? 2 : 0> kick(Particles& p, std::int64_t step, double h);
  // kick() in parts, for a step that runs each block as soon as its forces are complete
  // (Engine's swept step): the sums of block [begin, end), one of deterministic_range_sum's,
  // added into acc, and then the pass from the sums of all blocks in block order.
  template <bool kBooks>
  static constexpr std::size_t kSums = 5 + (kBooks ? 2 : 0);
  template <bool kHalfKick, bool kBooks>
  void kick_block(Particles& p, std::int64_t step, double h, std::size_t begin, std::size_t end,
                  std::array<double, kSums<kBooks>>& acc) const;
  template <std::size_t kExtra>
  Pass<kExtra> finish_pass(std::size_t n, const std::array<double, 5 + kExtra>& sums) {
    Pass<kExtra> pass;
    pass.energy_added = finish(n, sums.data(), pass.mean);
    std::copy_n(sums.begin() + 5, kExtra, pass.extra.begin());
    return pass;
  }
  static void remove_mean(Particles& p, const std::array<double, 3>& mean);
  // The whole rule: the kicks, then the mean removed. Returns the energy added.
  double apply(Particles& p, std::int64_t step) {
    const auto pass = kick<false, false>(p, step, 0.0);
    remove_mean(p, pass.mean);
    return pass.energy_added;
  }
  std::uint64_t draws() const { return draws_; }  // uniform variates consumed so far
  void set_draws(std::uint64_t draws) { draws_ = draws; }

 private:
  // The mean velocity, and the energy added, from the sums of v^2 before, and v, v^2 after.
  // Returns the energy added; `mean` receives the mean velocity to remove.
  double finish(std::size_t n, const double* sums, std::array<double, 3>& mean);

  // The kick per step of the centred 32-bit word, sqrt(12 xi^2 dt) 2^-32: scaling by a power of
  // two is exact, so amplitude_lsb_ centred_steps32(w) is sqrt(12 xi^2 dt) centred_unit32(w) to
  // the bit, with one multiplication fewer per component. The pass keeps the two pipes that
  // multiply busy: kick_block alone ran 5% faster without the books and 4% with them (N =
  // 32000, one thread, best of five processes each); a whole step gains less than its noise.
  double amplitude_lsb_;
  std::uint64_t seed_;
  std::uint64_t draws_ = 0;
};

template <bool kHalfKick, bool kBooks>
WhiteNoiseHeating::Pass<kBooks ? 2 : 0> WhiteNoiseHeating::kick(Particles& p, std::int64_t step,
                                                                double h) {
  static_assert(kHalfKick || !kBooks, "the books are of the half-kick's force");
  const auto sums = deterministic_range_sum<kSums<kBooks>>(
      p.size(), [&](std::size_t begin, std::size_t end, auto& acc) {
        kick_block<kHalfKick, kBooks>(p, step, h, begin, end, acc);
      });
  return finish_pass < kBooks ? 2 : 0 > (p.size(), sums);
}

// One pass: kick, and sum v^2 before and v, v^2 after; kinetic energy after removing the mean
// velocity V is then sum v^2/2 - N V^2/2, exactly for m = 1. The sums run in kKickLanes
// lane-wise partials, added in lane order at the end of each fixed block: still independent of
// the thread count, and the lanes vectorise where a single running sum could not.
template <bool kHalfKick, bool kBooks>
void WhiteNoiseHeating::kick_block(Particles& p, std::int64_t step, double h, std::size_t begin,
                                   std::size_t end, std::array<double, kSums<kBooks>>& acc) const {
  constexpr std::size_t kTotal = kSums<kBooks>;
  KickLanes kicks;
  std::array<std::int32_t, kKickLanes> tail_tags{};
  alignas(64) LanePartials<kTotal> partial{};
  const HeatingStreams streams{p.vx.data(), p.vy.data(),  p.vz.data(),  p.fx.data(), p.fy.data(),
                               p.fz.data(), p.ffx.data(), p.ffy.data(), p.ffz.data()};
  for (std::size_t first = begin; first < end; first += kKickLanes) {
    const std::size_t count = std::min(kKickLanes, end - first);
    const std::int32_t* tags = &p.tag[first];
    if (count < kKickLanes) {  // the block's ragged end: pad with tag 0, unused
      std::copy_n(tags, count, tail_tags.begin());
      tags = tail_tags.data();
    }
    kick_lanes(seed_, static_cast<std::uint64_t>(step), tags, kicks);
    kick_group_in_widest_form<kHalfKick, kBooks>(streams, first, count, kicks, {h, amplitude_lsb_},
                                                 partial);
  }
  for (std::size_t k = 0; k < kTotal; ++k)
    for (std::size_t l = 0; l < kKickLanes; ++l) acc[k] += partial[k][l];
}

}  // namespace granular::md
