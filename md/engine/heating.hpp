// White-noise heating, the paper's rule: after each step, v_{i,a} += sqrt(12 xi^2 dt) (u - 1/2)
// with u uniform in [0, 1), so one kick has variance xi^2 dt; then the centre-of-mass velocity is
// subtracted from every particle. The noise of particle `tag` at step `s` is Philox(seed,
// kWhiteNoise; s, tag): independent of thread count, particle order and restarts.
#pragma once

#include <cstdint>

#include "particles.hpp"

namespace granular::md {

class WhiteNoiseHeating {
 public:
  WhiteNoiseHeating(double xi, double dt, std::uint64_t seed);

  // Kicks every particle for step `step` and removes the mean velocity. Returns the kinetic
  // energy added (total, not per particle).
  double apply(Particles& p, std::int64_t step);
  std::uint64_t draws() const { return draws_; }  // uniform variates consumed so far
  void set_draws(std::uint64_t draws) { draws_ = draws; }

 private:
  double amplitude_;  // sqrt(12 xi^2 dt)
  std::uint64_t seed_;
  std::uint64_t draws_ = 0;
};

}  // namespace granular::md
