#include "rng.hpp"

#include <cmath>

namespace granular {

// Marsaglia's polar method: exact normal variates in pairs, without trigonometric functions
// (2x faster than Box-Muller here; the rejection rate is 1 - pi/4).
double SequentialRng::normal() {
  if (has_spare_) {
    has_spare_ = false;
    return spare_;
  }
  double x, y, r2;
  do {
    x = 2.0 * uniform() - 1.0;
    y = 2.0 * uniform() - 1.0;
    r2 = x * x + y * y;
  } while (r2 >= 1.0 || r2 == 0.0);
  const double scale = std::sqrt(-2.0 * std::log(r2) / r2);
  spare_ = y * scale;
  has_spare_ = true;
  return x * scale;
}

}  // namespace granular
