// A periodic cubic box of edge L with the origin at a corner.
#pragma once

#include <bit>
#include <cmath>
#include <cstdint>

namespace granular::md {

struct Box {
  double L = 1.0;
  double inv_L = 1.0;

  explicit Box(double edge = 1.0) : L(edge), inv_L(1.0 / edge) {}

  // Minimum-image separation component; valid for |d| < 1.5 L, which holds for any two
  // coordinates within half the skin of [0, L) (the engine's positions between list builds).
  double minimum_image(double d) const { return d - L * std::nearbyint(d * inv_L); }

  // Wraps x into [0, L) after a move of less than one box length (the list builds' wrap of
  // positions that have drifted since the last) and returns the images crossed: x - L where
  // x >= L, x + L where x < 0, else x, and then 0 where that is L (only after x = -tiny, where
  // x + L rounds to L, outside [0, L)). Written without selects of doubles, which GCC 12 leaves
  // as branches under its default -ftrapping-math, so that a loop over the particles
  // vectorises: x - s L with s in {-1, 0, 1} is exactly x - L, x + L or x (-0 stays -0), and the
  // last step clears the bits. TEST(Box, WrapStepIsTheBranchingForm) holds it to the branches.
  int wrap_step(double& x) const {
    const double v = x;
    const int images = static_cast<int>(v >= L) - static_cast<int>(v < 0.0);
    const double wrapped = v - static_cast<double>(images) * L;
    const std::uint64_t keep = -static_cast<std::uint64_t>(wrapped < L);
    x = std::bit_cast<double>(std::bit_cast<std::uint64_t>(wrapped) & keep);
    return images;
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
