// Small, fixed-seed MD set-ups shared by the tests.
#pragma once

#include <cmath>
#include <string>

#include "engine.hpp"
#include "initial_state.hpp"
#include "rng.hpp"
#include "scene.hpp"

namespace granular::fixtures {

// Random positions with every pair at r > min_distance (sequential insertion: fine at low phi),
// and Gaussian velocities of temperature T with zero mean.
inline md::Particles random_gas(std::size_t n, const md::Box& box, double min_distance, double T,
                                std::uint64_t seed) {
  md::Particles p(n);
  SequentialRng rng(seed, Stream::kLatticeVacancies, 99);
  for (std::size_t i = 0; i < n; ++i) {
    for (;;) {
      p.x[i] = rng.uniform() * box.L, p.y[i] = rng.uniform() * box.L,
      p.z[i] = rng.uniform() * box.L;
      bool ok = true;
      for (std::size_t j = 0; j < i && ok; ++j) {
        const double dx = box.minimum_image(p.x[i] - p.x[j]),
                     dy = box.minimum_image(p.y[i] - p.y[j]),
                     dz = box.minimum_image(p.z[i] - p.z[j]);
        ok = dx * dx + dy * dy + dz * dz > min_distance * min_distance;
      }
      if (ok) break;
    }
  }
  double m[3] = {0, 0, 0};
  const double s = std::sqrt(T);
  for (std::size_t i = 0; i < n; ++i) {
    p.vx[i] = s * rng.normal(), p.vy[i] = s * rng.normal(), p.vz[i] = s * rng.normal();
    m[0] += p.vx[i], m[1] += p.vy[i], m[2] += p.vz[i];
  }
  for (std::size_t i = 0; i < n; ++i) p.vx[i] -= m[0] / n, p.vy[i] -= m[1] / n, p.vz[i] -= m[2] / n;
  return p;
}

// A relaxed fluid from the paper's protocol (fcc lattice, equal speeds, elastic relaxation).
inline md::Particles relaxed_fluid(std::size_t n, double phi, double T, double relax_time,
                                   std::uint64_t seed, md::Box& box) {
  box = md::Box(std::cbrt(static_cast<double>(n) * M_PI / 6.0 / phi));
  md::Physics elastic;
  elastic.seed = seed;
  return md::relaxed_lattice(n, box, T, seed, elastic, std::llround(relax_time / elastic.dt));
}

inline double total_energy(const md::Engine& e) {
  return e.kinetic_energy() + e.potential_energy();
}

}  // namespace granular::fixtures
