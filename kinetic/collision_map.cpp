#include "collision_map.hpp"

#include <algorithm>
#include <chrono>
#include <cmath>

#include "rng.hpp"

namespace granular::kinetic {

CollisionMap::CollisionMap(const FrictionalPair& pair, int speeds, int impacts, double w_min_scaled,
                           double w_max_scaled)
    : pair_(pair), speeds_(speeds), impacts_(impacts) {
  const auto start = std::chrono::steady_clock::now();
  const double scale = std::sqrt(pair.V0);
  log_w_min_ = std::log(w_min_scaled * scale);
  log_w_max_ = std::log(w_max_scaled * scale);
  table_.resize(static_cast<std::size_t>(speeds) * impacts);
#pragma omp parallel for schedule(dynamic) collapse(2)
  for (int i = 0; i < speeds; ++i)
    for (int j = 0; j < impacts; ++j) {
      const double w = std::exp(log_w_min_ + (log_w_max_ - log_w_min_) * i / (speeds - 1));
      const double b = pair.R2 * j / impacts;  // [0, R2): the last row sits one cell below R2
      const CollisionOutcome o = collide_exactly(pair, w, b, 1e-10);
      table_[static_cast<std::size_t>(i) * impacts + j] = {o.exit_gx / w, o.exit_gy / w};
    }
  build_seconds_ = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
}

std::array<double, 2> CollisionMap::exit_fractions(double w, double b) const {
  const double x = std::clamp(
      (std::log(w) - log_w_min_) / (log_w_max_ - log_w_min_) * (speeds_ - 1), 0.0, speeds_ - 1.0);
  // Beyond the last impact row (b in [R2 (1 - 1/impacts), R2)) interpolate towards the grazing
  // limit: no deflection, no loss, (1, 0).
  const double y = std::clamp(b / pair_.R2 * impacts_, 0.0, static_cast<double>(impacts_));
  const int i = std::min(static_cast<int>(x), speeds_ - 2),
            j = std::min(static_cast<int>(y), impacts_ - 1);
  const double fx = x - i, fy = y - j;
  auto at = [&](int si, int bj) -> std::array<double, 2> {
    if (bj >= impacts_) return {1.0, 0.0};
    return table_[static_cast<std::size_t>(si) * impacts_ + bj];
  };
  std::array<double, 2> out{};
  for (int c = 0; c < 2; ++c)
    out[c] = (1 - fx) * ((1 - fy) * at(i, j)[c] + fy * at(i, j + 1)[c]) +
             fx * ((1 - fy) * at(i + 1, j)[c] + fy * at(i + 1, j + 1)[c]);
  return out;
}

double CollisionMap::interpolation_error(int samples, unsigned seed) const {
  SequentialRng rng(seed, Stream::kDsmcCollisions, 77);
  double worst = 0;
  for (int k = 0; k < samples; ++k) {
    const double x = static_cast<double>(rng.below(speeds_ - 1)) + 0.5,
                 y = static_cast<double>(rng.below(impacts_ - 1)) + 0.5;
    const double w = std::exp(log_w_min_ + (log_w_max_ - log_w_min_) * x / (speeds_ - 1));
    const double b = pair_.R2 * y / impacts_;
    const auto exact = collide_exactly(pair_, w, b, 1e-10);
    const auto c = exit_fractions(w, b);
    worst = std::max(worst, std::abs(std::hypot(c[0], c[1]) * w / exact.exit_speed - 1));
  }
  return worst;
}

}  // namespace granular::kinetic
