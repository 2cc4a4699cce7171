// A periodic cubic box of edge L with the origin at a corner.
#pragma once

#include <cmath>

namespace granular::md {

struct Box {
  double L = 1.0;
  double inv_L = 1.0;

  explicit Box(double edge = 1.0) : L(edge), inv_L(1.0 / edge) {}

  // Minimum-image separation component; valid for |d| < 1.5 L, which holds for any two
  // coordinates within half the skin of [0, L) (the engine's positions between list builds).
  double minimum_image(double d) const { return d - L * std::nearbyint(d * inv_L); }

  // Wraps x into [0, L) after a move of less than one box length (the list builds' wrap of
  // positions that have drifted since the last): compares, no floor, no branches.
  int wrap_step(double& x) const {
    const bool up = x >= L, down = x < 0;
    x = up ? x - L : down ? x + L : x;
    x = x >= L ? 0.0 : x;  // only after x = -tiny, where x + L rounds to L, outside [0, L)
    return static_cast<int>(up) - static_cast<int>(down);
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
