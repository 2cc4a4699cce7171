// The neighbour list's skin chosen at each rebuild from how the last list lived (Physics::
// adaptive_skin). Any skin gives the same forces: a particle cannot move half the skin between
// builds, so every pair inside R2 is listed. The skin only trades the pair loop's filter, which
// tests every listed pair each step, against how often the list is built:
//
//   cost per particle and step ~ E(s) + kappa / l(s),
//
// with E(s) the listed pairs per particle, l(s) the steps a list lives and kappa the cost of one
// build per particle in units of one listed pair's test per step. Over a list's life the
// fastest particles move ballistically, so l(s) = l_last s / s_last (steps per build against the
// skin, measured at phi 0.40 over s = 0.02 to 0.15: 445 to 475 per unit skin). E(s) is linear in
// s over the range that matters (0.24 to 0.19 more entries per particle per 0.01 of skin at phi
// 0.40), its slope read off the last list itself: the entries within R2 + s/2 and within R2 + s.
// The minimum of E0 + E1 s + kappa s_last / (l_last s) is then
//
//   s = sqrt(kappa s_last / (l_last E1)).
//
// kappa was fitted to the step's cost at fixed skins on this machine (N = 32000, one thread):
// 27 at phi 0.40 (a build 55 ns per particle, a listed pair 2.0 ns per step), 38 at phi 0.10.
// The cost is flat near its minimum (within 2% from s = 0.04 to 0.06 at phi 0.40), so a kappa
// off by a factor of two moves the cost by a few per cent.
#pragma once

#include <cstddef>
#include <cstdint>

#include "box.hpp"
#include "neighbor_list.hpp"

namespace granular::md {

// The bounds and the cost ratio of the choice.
struct SkinBounds {
  static constexpr double kBuildCost = 30.0;  // kappa, listed-pair tests per particle
  static constexpr double kSmallest = 0.01;
  static constexpr double kLargest = 0.5;
};

// Listed pairs of a list's sampled rows at its build positions (its reference positions): all of
// them, and those within R2 + s/2. About kSampledRows rows, evenly spaced, so that a census
// costs the same at every N, a few microseconds (at 4096 rows it took 2.2% of a run's samples at
// N = 4000, phi 0.40, a build every 32 steps), and still holds enough pairs for the slope: at
// phi 0.10 about 0.1 per row lie in the outer half of the skin, so 1024 rows give the slope to
// 10% and the skin, its square root, to 5%.
struct ListCensus {
  static constexpr std::size_t kSampledRows = 1024;
  std::size_t rows = 0;
  std::size_t entries = 0;
  std::size_t entries_within_half_skin = 0;
};
ListCensus census_of(const NeighborList& list, const Box& box, double R2);

// The skin for the next list, after one of skin `skin` and census `census` lived `lifetime`
// steps: the minimum above, within a factor two of `skin` (a census of few pairs may find none
// in the outer half: the skin then doubles, and the next census measures again) and between
// SkinBounds' and `largest`.
double next_skin(double skin, const ListCensus& census, std::int64_t lifetime, double largest);

// The largest skin a box of edge L allows with outer radius R2 (the minimum image of every
// listed pair): below L/2 - R2, and SkinBounds::kLargest.
double largest_skin(const Box& box, double R2);

}  // namespace granular::md
