#include "initial_state.hpp"

#include <algorithm>
#include <array>
#include <cmath>
#include <numbers>
#include <numeric>
#include <vector>

#include "engine.hpp"
#include "rng.hpp"

namespace granular::md {

FccCells fcc_cells(std::size_t n) {
  std::size_t c = 1;
  while (4 * c * c * c < n) ++c;
  // The fewest sites 4 nx ny nz >= n with each count c - 1 or c. A cubic c^3 alone, for n just
  // above 4 (c - 1)^3, held up to (c / (c - 1))^3 sites a particle, and the occupied sites sat
  // as close as a full lattice at that much higher a phi: at N = 300, phi = 0.40 (500 sites),
  // 1.035 apart, inside the shell, whose energy heated the relaxation to T ~ 2000 and into the
  // core. Fewer cells along z, then y, keep the nearest sites at least as far apart as in the
  // cubic c^3 (there 4 x 4 x 5 cells, 320 sites, 1.17 apart).
  if (c > 1 && 4 * (c - 1) * (c - 1) * c >= n) return {c - 1, c - 1, c};
  if (c > 1 && 4 * (c - 1) * c * c >= n) return {c - 1, c, c};
  return {c, c, c};
}

Particles fcc_lattice(std::size_t n, const Box& box, std::uint64_t seed) {
  const FccCells cells = fcc_cells(n);
  const std::size_t sites = 4 * cells.nx * cells.ny * cells.nz;
  // Choose which n of the sites are occupied: a seeded partial Fisher-Yates shuffle.
  std::vector<std::uint32_t> site(sites);
  std::iota(site.begin(), site.end(), 0u);
  SequentialRng rng(seed, Stream::kLatticeVacancies);
  if (n < sites)
    for (std::size_t k = 0; k < n; ++k) std::swap(site[k], site[k + rng.below(sites - k)]);
  std::sort(site.begin(), site.begin() + static_cast<std::ptrdiff_t>(n));
  static constexpr double basis[4][3] = {{0, 0, 0}, {0.5, 0.5, 0}, {0.5, 0, 0.5}, {0, 0.5, 0.5}};
  const double ax = box.L / static_cast<double>(cells.nx);
  const double ay = box.L / static_cast<double>(cells.ny);
  const double az = box.L / static_cast<double>(cells.nz);
  Particles p(n);
  for (std::size_t k = 0; k < n; ++k) {
    const std::size_t s = site[k], b = s % 4, c = s / 4;
    const std::size_t cx = c % cells.nx, cy = (c / cells.nx) % cells.ny,
                      cz = c / (cells.nx * cells.ny);
    // A quarter-spacing offset keeps sites off the box faces.
    p.x[k] = (static_cast<double>(cx) + basis[b][0] + 0.25) * ax;
    p.y[k] = (static_cast<double>(cy) + basis[b][1] + 0.25) * ay;
    p.z[k] = (static_cast<double>(cz) + basis[b][2] + 0.25) * az;
    box.wrap(p.x[k]);  // the offset can push the last layer past L: fold it back
    box.wrap(p.y[k]);
    box.wrap(p.z[k]);
  }
  return p;
}

double fcc_nearest_site_distance(std::size_t n, const Box& box) {
  const FccCells cells = fcc_cells(n);
  std::array<double, 3> edge = {box.L / static_cast<double>(cells.nx),
                                box.L / static_cast<double>(cells.ny),
                                box.L / static_cast<double>(cells.nz)};
  std::sort(edge.begin(), edge.end());
  return 0.5 * std::hypot(edge[0], edge[1]);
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

Particles lattice_start(std::size_t n, const Box& box, double temperature, std::uint64_t seed) {
  Particles p = fcc_lattice(n, box, seed);
  assign_equal_speeds(p, temperature, seed);
  return p;
}

Physics relaxation_physics(Physics physics) {
  physics.mu.reset();
  physics.xi.reset();
  return physics;
}

Particles relaxed_state(Particles p) {
  std::fill(p.ix.begin(), p.ix.end(), 0);
  std::fill(p.iy.begin(), p.iy.end(), 0);
  std::fill(p.iz.begin(), p.iz.end(), 0);
  return p;
}

Particles relaxed_lattice(std::size_t n, const Box& box, double temperature, std::uint64_t seed,
                          Physics physics, std::int64_t steps) {
  Engine relax(lattice_start(n, box, temperature, seed), box, relaxation_physics(physics));
  relax.run_steps(steps);
  return relaxed_state(relax.particles());
}

}  // namespace granular::md
