// The inner loop of a neighbour-list build: of the candidates in runs of positions of the cell
// order, append the particles j > i within `range` of particle i, in order (a half list: each
// pair once, in the row of its lower index).
// After a rebuild the particles are stored in cell order, so the candidates are consecutive
// particles and AVX-512 tests eight at a time (AVX2 four) with plain loads and one compress; the
// portable loop gives the same list but for pairs within rounding of r = R2 + skin, where the
// compiler's choice of fused operations may differ; such a pair is far outside the force's
// range R2, so the forces are the same either way.
#pragma once

#include <cstddef>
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
  double range2;      // (R2 + skin)^2
  std::size_t count;  // particles: x, y and z hold this many
};

// A row's candidates: runs [begin, end) of positions in the cell order, in the stencil's order
// (up to 9 rows of cells, each one run or, where it wraps around the box, two).
struct CandidateRuns {
  // Nine stencil rows of at most two runs each: no cell makes more than this many add() calls
  // between clears (neighbor_list.cpp), which keeps add()'s unconditional write inside.
  static constexpr int kMaxRuns = 18;
  std::uint32_t begin[kMaxRuns], end[kMaxRuns];
  int count = 0;
  std::uint32_t candidates = 0;  // the runs' total length
  void clear() { count = 0, candidates = 0; }
  // An empty run is written, at index count < kMaxRuns, and then overwritten by the next one. At
  // phi = 0.10 a run of three cells is empty about one time in three, at random: as a branch, a
  // build cost 5% to 10% more (N = 32000, one and two threads).
  void add(std::uint32_t b, std::uint32_t e) {
    const bool filled = b < e;
    begin[count] = b, end[count] = e, count += filled;
    candidates += filled ? e - b : 0;
  }
};

// Writes row i's neighbours among the runs' candidates to out (room for candidates + 8 entries)
// and returns how many. One call per row, for all its runs: the set-up is paid once, where a
// call per run had cost more than the scan itself at phi = 0.10 (runs of one or two particles).
std::uint32_t scan_runs(const RangeScanInputs& in, std::size_t i, const CandidateRuns& runs,
                        std::int32_t* out);

}  // namespace granular::md
