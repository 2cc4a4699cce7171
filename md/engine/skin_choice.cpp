#include "skin_choice.hpp"

#include <algorithm>
#include <cmath>

namespace granular::md {

ListCensus census_of(const NeighborList& list, const Box& box, double R2) {
  const std::size_t rows = list.rows();
  if (rows == 0) return {};
  const std::size_t stride = std::max<std::size_t>(1, rows / ListCensus::kSampledRows);
  const std::size_t sampled = (rows + stride - 1) / stride;
  const double* x = list.reference_x().data();
  const double* y = list.reference_y().data();
  const double* z = list.reference_z().data();
  const double inner = R2 + 0.5 * list.skin(), inner2 = inner * inner;
  // Integer counts: their sum is the same in any order, so on any number of threads. On two the
  // other thread had idled through a serial census (0.6% of a run's samples, N = 32000).
  std::size_t entries = 0, within = 0;
#pragma omp parallel for schedule(static) reduction(+ : entries, within) if (sampled >= 512)
  for (std::size_t k = 0; k < sampled; ++k) {
    const std::size_t i = k * stride;
    const std::int32_t* row = list.neighbors(i);
    for (std::int32_t e = 0; e < list.count(i); ++e) {
      const auto j = static_cast<std::size_t>(row[e]);
      const double dx = box.minimum_image(x[i] - x[j]);
      const double dy = box.minimum_image(y[i] - y[j]);
      const double dz = box.minimum_image(z[i] - z[j]);
      within += dx * dx + dy * dy + dz * dz < inner2;
    }
    entries += static_cast<std::size_t>(list.count(i));
  }
  return {sampled, entries, within};
}

double next_skin(double skin, const ListCensus& census, std::int64_t lifetime, double largest) {
  const double hi = std::min(largest, SkinBounds::kLargest);
  const double lo = std::min(SkinBounds::kSmallest, hi);
  double chosen = 2.0 * skin;  // no pair in the outer half: a larger skin costs no filter
  const std::size_t outer = census.entries - census.entries_within_half_skin;
  if (census.rows > 0 && lifetime > 0 && outer > 0) {
    const double slope =
        static_cast<double>(outer) / static_cast<double>(census.rows) / (0.5 * skin);
    chosen = std::sqrt(SkinBounds::kBuildCost * skin / (static_cast<double>(lifetime) * slope));
  }
  return std::clamp(std::clamp(chosen, 0.5 * skin, 2.0 * skin), lo, hi);
}

double largest_skin(const Box& box, double R2) {
  return std::min(SkinBounds::kLargest, (0.5 * box.L - R2) * (1.0 - 1e-9));
}

}  // namespace granular::md
