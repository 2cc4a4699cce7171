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
// each built where the compiler's target (-march=native) has it; the engine runs the widest
// (run_pair_rows, pair_forces.hpp), the portable loop where neither is built. An AVX-512 build
// has both, so that its tests hold the AVX2 form to the scalar bits too.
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
#if defined(__AVX2__) && defined(__FMA__)
#define GRANULAR_AVX2_PAIRS 1
#else
#define GRANULAR_AVX2_PAIRS 0
#endif

namespace granular::md {

// Which form of the pair rows (and of the list scan, chosen alike) this build runs, for a run's
// summary and `bench md`: throughput depends on it.
inline const char* pair_rows_form() {
#if GRANULAR_AVX512_PAIRS
  return "AVX-512, 8 lanes";
#elif GRANULAR_AVX2_PAIRS
  return "AVX2, 4 lanes";
#else
  return "portable";
#endif
}

// pair_rows in vector form: adds the forces of rows [begin, end) to both partners; returns
// whether some pair was inside the core.
#if GRANULAR_AVX512_PAIRS
template <class Law>
bool pair_rows_avx512(const PairArrays& a, const NeighborList& list, const Box& box,
                      const ShellPotential& shell, const Law& law, std::size_t begin,
                      std::size_t end);
#endif
#if GRANULAR_AVX2_PAIRS
template <class Law>
bool pair_rows_avx2(const PairArrays& a, const NeighborList& list, const Box& box,
                    const ShellPotential& shell, const Law& law, std::size_t begin,
                    std::size_t end);
#endif

}  // namespace granular::md
