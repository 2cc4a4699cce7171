// The inner loop of a neighbour-list build: of the candidates at positions [begin, end) of the
// cell order, append the particles j > i within `range` of particle i, in order (a half list:
// each pair once, in the row of its lower index).
// After a rebuild the particles are stored in cell order, so the candidates are consecutive
// particles and AVX-512 tests eight at a time with plain loads and one compress; the
// portable loop gives the same list but for pairs within rounding of r = R2 + skin, where the
// compiler's choice of fused operations may differ; such a pair is far outside the force's
// range R2, so the forces are the same either way.
#pragma once

#include <cstdint>

#include "box.hpp"

namespace granular::md {

struct RangeScanInputs {
  const double* __restrict x;
  const double* __restrict y;
  const double* __restrict z;
  const std::uint32_t* __restrict order;  // position in cell order -> particle
  bool order_is_identity;                 // particle k sits at position k (after a rebuild)
  Box box;
  double range2;  // (R2 + skin)^2
};

// Writes the neighbours to out (room for end - begin + 8 entries) and returns how many.
std::uint32_t scan_range(const RangeScanInputs& in, std::size_t i, std::uint32_t begin,
                         std::uint32_t end, std::int32_t* out);

}  // namespace granular::md
