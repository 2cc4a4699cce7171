// Slab layouts for the tests of the sweeps' schedules (slab_sweep.hpp, paired_sweep.hpp).
#pragma once

#include <gtest/gtest.h>

#include <cstddef>
#include <vector>

namespace granular::fixtures {

// Slab boundaries of the given sizes.
inline std::vector<std::size_t> boundaries(const std::vector<std::size_t>& sizes) {
  std::vector<std::size_t> slab{0};
  for (std::size_t s : sizes) slab.push_back(slab.back() + s);
  return slab;
}

// The slab whose rows are [begin, end).
inline std::size_t slab_of(const std::vector<std::size_t>& slab, std::size_t begin,
                           std::size_t end) {
  for (std::size_t s = 0; s + 1 < slab.size(); ++s)
    if (slab[s] == begin && slab[s + 1] == end) return s;
  ADD_FAILURE() << "rows [" << begin << ", " << end << ") are no slab";
  return 0;
}

// Sizes against kReductionBlock = 4096: slabs far smaller and larger than a block, empty ones,
// and a block boundary that falls inside a slab and on one.
inline const std::vector<std::size_t> kSlabSizes = {300, 5000, 0,    796,  4096, 10, 9000, 250,
                                                    0,   4096, 1200, 3300, 700,  2,  6100};

}  // namespace granular::fixtures
