#include "heating.hpp"

#include <cmath>

namespace granular::md {

WhiteNoiseHeating::WhiteNoiseHeating(double xi, double dt, std::uint64_t seed)
    : amplitude_lsb_(std::sqrt(12.0 * xi * xi * dt) * 0x1.0p-32), seed_(seed) {}

double WhiteNoiseHeating::finish(std::size_t n, const double* sums, std::array<double, 3>& mean) {
  const double inv_n = 1.0 / static_cast<double>(n);
  const double mx = sums[1] * inv_n, my = sums[2] * inv_n, mz = sums[3] * inv_n;
  draws_ += 3 * n;
  mean = {mx, my, mz};
  const double after = 0.5 * (sums[4] - static_cast<double>(n) * (mx * mx + my * my + mz * mz));
  return after - 0.5 * sums[0];
}

void WhiteNoiseHeating::remove_mean(Particles& p, const std::array<double, 3>& mean) {
  const std::size_t n = p.size();
  // Copies: through the reference every store to a velocity might change the mean.
  const double mx = mean[0], my = mean[1], mz = mean[2];
#pragma omp parallel for schedule(static)
  for (std::size_t i = 0; i < n; ++i) {
    p.vx[i] -= mx;
    p.vy[i] -= my;
    p.vz[i] -= mz;
  }
}

}  // namespace granular::md
