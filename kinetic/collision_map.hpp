// The binary frictional collision tabulated for DSMC: for each relative speed w and impact
// parameter b, the exit relative velocity in the collision frame, as fractions of w along the
// incoming direction (c_par) and along the impact direction (c_perp). The shell sets the speed
// scale sqrt(V0), so the grid runs in log(w / sqrt(V0)) and b / R2; bilinear interpolation.
#pragma once

#include <array>
#include <vector>

#include "binary_collision.hpp"

namespace granular::kinetic {

class CollisionMap {
 public:
  // speeds: grid points in w, log-spaced over [w_min, w_max]; impacts: points in b over [0, R2).
  CollisionMap(const FrictionalPair& pair, int speeds = 48, int impacts = 48,
               double w_min_scaled = 0.01, double w_max_scaled = 10.0);

  // (c_par, c_perp) at (w, b); outside the speed range the nearest speed row is used.
  std::array<double, 2> exit_fractions(double w, double b) const;
  // Largest relative error of the exit speed between the map and the exact collision, at the
  // centres of `samples` random grid cells (the interpolation error estimate).
  double interpolation_error(int samples, unsigned seed) const;

  const FrictionalPair& pair() const { return pair_; }
  double build_seconds() const { return build_seconds_; }

 private:
  FrictionalPair pair_;
  int speeds_, impacts_;
  double log_w_min_, log_w_max_;
  std::vector<std::array<double, 2>> table_;  // [speed][impact]
  double build_seconds_ = 0;
};

}  // namespace granular::kinetic
