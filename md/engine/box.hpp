// A periodic cubic box of edge L with the origin at a corner.
#pragma once

#include <cmath>

namespace granular::md {

struct Box {
  double L = 1.0;
  double inv_L = 1.0;

  explicit Box(double edge = 1.0) : L(edge), inv_L(1.0 / edge) {}

  // Minimum-image separation component; valid for |d| < 1.5 L, which holds for any two wrapped
  // coordinates.
  double minimum_image(double d) const { return d - L * std::nearbyint(d * inv_L); }

  // Wraps x into [0, L) after a move of less than one box length (a step): compares, no floor.
  int wrap_step(double& x) const {
    if (x >= L) {
      x -= L;
      return 1;
    }
    if (x < 0) {
      x += L;
      return x >= L ? (x = 0, -1) : -1;  // x = -tiny: x + L rounds to L, which is outside [0, L)
    }
    return 0;
  }

  // Wraps x into [0, L) and returns how many box lengths were removed (for unwrapping).
  int wrap(double& x) const {
    const double shift = std::floor(x * inv_L);
    x -= shift * L;
    if (x >= L) x -= L;  // guards x = L after rounding
    if (x < 0) x += L;
    return static_cast<int>(shift);
  }
};

}  // namespace granular::md
