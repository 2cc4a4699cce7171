#include "heating.hpp"

#include <algorithm>
#include <cmath>

#include "batched_rng.hpp"
#include "reduction.hpp"

namespace granular::md {

WhiteNoiseHeating::WhiteNoiseHeating(double xi, double dt, std::uint64_t seed)
    : amplitude_(std::sqrt(12.0 * xi * xi * dt)), seed_(seed) {}

double WhiteNoiseHeating::apply(Particles& p, std::int64_t step) {
  const std::size_t n = p.size();
  // One pass: kick, and sum v^2 before and v, v^2 after; kinetic energy after removing the mean
  // velocity V is then sum v^2/2 - N V^2/2, exactly for m = 1. The sums run in kPhiloxLanes
  // lane-wise partials, added in lane order at the end of each fixed block: still independent of
  // the thread count, and the lanes vectorise where a single running sum could not.
  const auto sums = deterministic_range_sum<5>(
      n, [&](std::size_t begin, std::size_t end, std::array<double, 5>& acc) {
        PhiloxLanes kicks;
        std::array<std::int32_t, kPhiloxLanes> tail_tags{};
        alignas(64) std::array<std::array<double, kPhiloxLanes>, 5> partial{};
        double* const vx = p.vx.data();
        double* const vy = p.vy.data();
        double* const vz = p.vz.data();
        for (std::size_t first = begin; first < end; first += kPhiloxLanes) {
          const std::size_t count = std::min(kPhiloxLanes, end - first);
          const std::int32_t* tags = &p.tag[first];
          if (count < kPhiloxLanes) {  // the block's ragged end: pad with tag 0, unused
            std::copy_n(tags, count, tail_tags.begin());
            tags = tail_tags.data();
          }
          kick_lanes(seed_, static_cast<std::uint64_t>(step), tags, kicks);
          for (std::size_t l = 0; l < count; ++l) {
            const std::size_t i = first + l;
            partial[0][l] += vx[i] * vx[i] + vy[i] * vy[i] + vz[i] * vz[i];
            vx[i] += amplitude_ * (to_unit32(kicks.word[0][l]) - 0.5);
            vy[i] += amplitude_ * (to_unit32(kicks.word[1][l]) - 0.5);
            vz[i] += amplitude_ * (to_unit32(kicks.word[2][l]) - 0.5);
            partial[1][l] += vx[i];
            partial[2][l] += vy[i];
            partial[3][l] += vz[i];
            partial[4][l] += vx[i] * vx[i] + vy[i] * vy[i] + vz[i] * vz[i];
          }
        }
        for (std::size_t k = 0; k < 5; ++k)
          for (std::size_t l = 0; l < kPhiloxLanes; ++l) acc[k] += partial[k][l];
      });
  const double inv_n = 1.0 / static_cast<double>(n);
  const double mx = sums[1] * inv_n, my = sums[2] * inv_n, mz = sums[3] * inv_n;
#pragma omp parallel for schedule(static)
  for (std::size_t i = 0; i < n; ++i) {
    p.vx[i] -= mx;
    p.vy[i] -= my;
    p.vz[i] -= mz;
  }
  draws_ += 3 * n;
  const double after = 0.5 * (sums[4] - static_cast<double>(n) * (mx * mx + my * my + mz * mz));
  return after - 0.5 * sums[0];
}

}  // namespace granular::md
