#include "initial_state.hpp"

#include <algorithm>
#include <cmath>
#include <numbers>
#include <numeric>
#include <vector>

#include "engine.hpp"
#include "rng.hpp"

namespace granular::md {

Particles fcc_lattice(std::size_t n, const Box& box, std::uint64_t seed) {
  std::size_t cells = 1;
  while (4 * cells * cells * cells < n) ++cells;
  const std::size_t sites = 4 * cells * cells * cells;
  // Choose which n of the sites are occupied: a seeded partial Fisher-Yates shuffle.
  std::vector<std::uint32_t> site(sites);
  std::iota(site.begin(), site.end(), 0u);
  SequentialRng rng(seed, Stream::kLatticeVacancies);
  if (n < sites)
    for (std::size_t k = 0; k < n; ++k) std::swap(site[k], site[k + rng.below(sites - k)]);
  std::sort(site.begin(), site.begin() + static_cast<std::ptrdiff_t>(n));
  static constexpr double basis[4][3] = {{0, 0, 0}, {0.5, 0.5, 0}, {0.5, 0, 0.5}, {0, 0.5, 0.5}};
  const double a = box.L / static_cast<double>(cells);
  Particles p(n);
  for (std::size_t k = 0; k < n; ++k) {
    const std::size_t s = site[k], b = s % 4, c = s / 4;
    const std::size_t cx = c % cells, cy = (c / cells) % cells, cz = c / (cells * cells);
    // A quarter-spacing offset keeps sites off the box faces.
    p.x[k] = (static_cast<double>(cx) + basis[b][0] + 0.25) * a;
    p.y[k] = (static_cast<double>(cy) + basis[b][1] + 0.25) * a;
    p.z[k] = (static_cast<double>(cz) + basis[b][2] + 0.25) * a;
    box.wrap(p.x[k]);  // the offset can push the last layer past L: fold it back
    box.wrap(p.y[k]);
    box.wrap(p.z[k]);
  }
  return p;
}

void assign_equal_speeds(Particles& p, double temperature, std::uint64_t seed) {
  const std::size_t n = p.size();
  const double speed = std::sqrt(3.0 * temperature);
  SequentialRng rng(seed, Stream::kInitialVelocities);
  for (std::size_t i = 0; i + 1 < n; i += 2) {
    // Uniform direction on the sphere: cos(theta) uniform in [-1, 1], phi uniform.
    const double c = 2.0 * rng.uniform() - 1.0, s = std::sqrt(std::max(0.0, 1.0 - c * c));
    const double phi = 2.0 * std::numbers::pi * rng.uniform();
    p.vx[i] = speed * s * std::cos(phi);
    p.vy[i] = speed * s * std::sin(phi);
    p.vz[i] = speed * c;
    p.vx[i + 1] = -p.vx[i];
    p.vy[i + 1] = -p.vy[i];
    p.vz[i + 1] = -p.vz[i];
  }
  if (n % 2 == 1) {
    p.vx[n - 1] = p.vy[n - 1] = p.vz[n - 1] = 0.0;
    // One particle at rest: rescale so that T is the target with all N counted.
    const double scale = std::sqrt(static_cast<double>(n) / static_cast<double>(n - 1));
    for (std::size_t i = 0; i + 1 < n; ++i) p.vx[i] *= scale, p.vy[i] *= scale, p.vz[i] *= scale;
  }
}

Particles relaxed_lattice(std::size_t n, const Box& box, double temperature, std::uint64_t seed,
                          Physics physics, std::int64_t steps) {
  Particles p = fcc_lattice(n, box, seed);
  assign_equal_speeds(p, temperature, seed);
  physics.mu.reset();
  physics.xi.reset();
  Engine relax(std::move(p), box, physics);
  relax.run_steps(steps);
  Particles relaxed = relax.particles();
  std::fill(relaxed.ix.begin(), relaxed.ix.end(), 0);
  std::fill(relaxed.iy.begin(), relaxed.iy.end(), 0);
  std::fill(relaxed.iz.begin(), relaxed.iz.end(), 0);
  return relaxed;
}

}  // namespace granular::md
