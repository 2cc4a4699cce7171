// The pair loop's rows on AVX-512, in two stages per chunk of list entries: eight entries at a
// time (across row boundaries, so no lane idles on short rows) the vector stage gathers both
// partners, tests the distance and evaluates the shell force, and compresses the pairs inside
// the shell into a buffer; a scalar stage then adds each buffered force to both partners. The
// branch on r < R2, taken by about a third of the listed pairs at random, leaves the scalar loop,
// and the scatter stays scalar, cheaper than a vector scatter with its conflict handling.
// Same operations in the same order as pair_rows (pair_forces.hpp), hence the same bits.
#pragma once

#include <cstddef>

#include "box.hpp"
#include "contact_laws.hpp"
#include "neighbor_list.hpp"
#include "pair_arrays.hpp"

#if defined(__AVX512F__) && defined(__AVX512VL__)
#define GRANULAR_AVX512_PAIRS 1
#else
#define GRANULAR_AVX512_PAIRS 0
#endif

namespace granular::md {

#if GRANULAR_AVX512_PAIRS
// pair_rows on AVX-512: adds the forces of rows [begin, end) to both partners; returns whether
// some pair was inside the core.
template <class Law>
bool pair_rows_avx512(const PairArrays& a, const NeighborList& list, const Box& box,
                      const ShellPotential& shell, const Law& law, std::size_t begin,
                      std::size_t end);
#endif

}  // namespace granular::md
