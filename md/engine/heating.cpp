#include "heating.hpp"

#include <cmath>

#include "reduction.hpp"
#include "rng.hpp"

namespace granular::md {

WhiteNoiseHeating::WhiteNoiseHeating(double xi, double dt, std::uint64_t seed)
    : amplitude_(std::sqrt(12.0 * xi * xi * dt)), seed_(seed) {}

double WhiteNoiseHeating::apply(Particles& p, std::int64_t step) {
  const std::size_t n = p.size();
  // One pass: kick, and sum v^2 before and v, v^2 after; kinetic energy after removing the mean
  // velocity V is then sum v^2/2 - N V^2/2, exactly for m = 1.
  const auto sums = deterministic_sum<5>(n, [&](std::size_t i, std::array<double, 5>& acc) {
    const auto u =
        kick_block(seed_, static_cast<std::uint64_t>(step), static_cast<std::uint64_t>(p.tag[i]));
    acc[0] += p.vx[i] * p.vx[i] + p.vy[i] * p.vy[i] + p.vz[i] * p.vz[i];
    p.vx[i] += amplitude_ * (to_unit32(u.v[0]) - 0.5);
    p.vy[i] += amplitude_ * (to_unit32(u.v[1]) - 0.5);
    p.vz[i] += amplitude_ * (to_unit32(u.v[2]) - 0.5);
    acc[1] += p.vx[i];
    acc[2] += p.vy[i];
    acc[3] += p.vz[i];
    acc[4] += p.vx[i] * p.vx[i] + p.vy[i] * p.vy[i] + p.vz[i] * p.vz[i];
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
