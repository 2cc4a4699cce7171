#include "particles.hpp"

namespace granular::md {

// Called by every thread of a team: the gather is shared out among them, the swap done once.
template <class T>
static void apply_order(std::vector<T>& a, const std::vector<std::uint32_t>& order,
                        std::vector<T>& scratch) {
#pragma omp for schedule(static)
  for (std::size_t k = 0; k < order.size(); ++k) scratch[k] = a[order[k]];
#pragma omp single
  a.swap(scratch);
}

void Particles::reorder_discarding_forces(const std::vector<std::uint32_t>& order,
                                          std::vector<std::int32_t>& int_scratch) {
  const std::size_t n = size();
#pragma omp parallel if (n >= kParallelPassFrom)
  {
    // fx's memory passes from array to array: after each swap it holds the array's old order.
    for (auto* a : {&x, &y, &z, &vx, &vy, &vz}) apply_order(*a, order, fx);
    for (auto* a : image_arrays()) apply_order(*a, order, int_scratch);
    apply_order(tag, order, int_scratch);
    const bool friction = has_friction_forces();
#pragma omp for schedule(static)
    for (std::size_t k = 0; k < n; ++k) {
      fx[k] = fy[k] = fz[k] = 0.0;
      if (friction) ffx[k] = ffy[k] = ffz[k] = 0.0f;
    }
  }
}

}  // namespace granular::md
