#include "particles.hpp"

namespace granular::md {

template <class T>
static void apply_order(std::vector<T>& a, const std::vector<std::uint32_t>& order,
                        std::vector<T>& scratch) {
  scratch.resize(a.size());
  for (std::size_t k = 0; k < order.size(); ++k) scratch[k] = a[order[k]];
  a.swap(scratch);
}

void Particles::permute(const std::vector<std::uint32_t>& order) {
  std::vector<double> real_scratch;
  for (auto* a : real_arrays()) apply_order(*a, order, real_scratch);
  std::vector<std::int32_t> image_scratch;
  for (auto* a : image_arrays()) apply_order(*a, order, image_scratch);
  std::vector<float> float_scratch;
  for (auto* a : friction_arrays()) apply_order(*a, order, float_scratch);
  std::vector<std::int32_t> tag_scratch;
  apply_order(tag, order, tag_scratch);
}

}  // namespace granular::md
