// What the pair loop reads and writes.
#pragma once

#include <cstddef>

#include "particles.hpp"

namespace granular::md {

// The arrays the pair loop reads and writes, as restrict pointers: through the vectors' members
// every store would force the compiler to reload the other arrays' data pointers.
struct PairArrays {
  const double* __restrict x;
  const double* __restrict y;
  const double* __restrict z;
  const double* __restrict vx;
  const double* __restrict vy;
  const double* __restrict vz;
  double* __restrict fx;
  double* __restrict fy;
  double* __restrict fz;
  float* __restrict ffx;  // the friction part (only with a law that keeps it)
  float* __restrict ffy;
  float* __restrict ffz;

  template <class Law>
  static PairArrays of(Particles& p) {
    return {p.x.data(),
            p.y.data(),
            p.z.data(),
            p.vx.data(),
            p.vy.data(),
            p.vz.data(),
            p.fx.data(),
            p.fy.data(),
            p.fz.data(),
            Law::kKeepsFrictionPart ? p.ffx.data() : nullptr,
            Law::kKeepsFrictionPart ? p.ffy.data() : nullptr,
            Law::kKeepsFrictionPart ? p.ffz.data() : nullptr};
  }
};

}  // namespace granular::md
