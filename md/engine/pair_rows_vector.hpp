// The pair loop's rows in vector form, in two stages per chunk of list entries
// (pair_row_stages.hpp): a lane per list entry (across row boundaries, so no lane idles on
// short rows), the vector stage gathers both partners, tests the distance and evaluates the
// shell force, and compresses the pairs inside the shell into a buffer; a scalar stage then adds
// each buffered force to both partners. The branch on r < R2, taken by about a third of the
// listed pairs at random, leaves the scalar loop, and the scatter stays scalar, cheaper than a
// vector scatter with its conflict handling. Same operations in the same order as pair_rows
// (pair_forces.hpp), hence the same bits.
//
// Eight lanes on AVX-512 (pair_rows_avx512.cpp) and four on AVX2 with FMA (pair_rows_avx2.cpp),
// each built where the target has it (GRANULAR_*_KERNELS, simd_lanes.hpp); the engine runs the
// widest (run_pair_rows, pair_forces.hpp), the portable loop where neither is built.
#pragma once

#include <cstddef>

#include "box.hpp"
#include "contact_laws.hpp"
#include "neighbor_list.hpp"
#include "pair_arrays.hpp"
#include "simd_lanes.hpp"

namespace granular::md {

// pair_rows in vector form: adds the forces of rows [begin, end) to both partners; returns
// whether some pair was inside the core.
#if GRANULAR_AVX512_KERNELS
template <class Law>
bool pair_rows_avx512(const PairArrays& a, const NeighborList& list, const Box& box,
                      const ShellPotential& shell, const Law& law, std::size_t begin,
                      std::size_t end);
#endif
#if GRANULAR_AVX2_KERNELS
template <class Law>
bool pair_rows_avx2(const PairArrays& a, const NeighborList& list, const Box& box,
                    const ShellPotential& shell, const Law& law, std::size_t begin,
                    std::size_t end);
#endif

}  // namespace granular::md
