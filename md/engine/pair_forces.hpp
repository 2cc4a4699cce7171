// The one pair loop over the half neighbour list. Each pair's force is added to its row's
// particle and subtracted from the partner (Newton's third law, which the friction law obeys pair
// by pair too). Friction uses the velocities held when the forces are evaluated, i.e. the
// half-step velocities v(t + dt/2) of velocity Verlet (the kick-drift-force sequence has no
// v(t + dt) yet); the friction force at t + dt is thus lagged by dt/2, a first-order error in the
// dissipative part only, and the scheme stays explicit and symmetric.
#pragma once

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <limits>

#include "box.hpp"
#include "contact_laws.hpp"
#include "neighbor_list.hpp"
#include "pair_arrays.hpp"
#include "particles.hpp"

namespace granular::md {

// The closest pair found inside the hard core (r <= R1), where the force is undefined.
struct CoreOverlap {
  bool found = false;
  std::int32_t tag_i = -1, tag_j = -1;
  double r = std::numeric_limits<double>::infinity();
};

// Adds the forces of the pairs in rows [begin, end) to both partners; the forces must have been
// zeroed. Returns whether some pair was inside the core.
//
// Scalar on purpose: measured here against an AVX-512 form (eight rows per vector, the partners'
// forces gathered, updated and scattered, lanes that hit the same partner done in turn), the
// scalar loop was 1.4x to 1.7x faster (N = 32000, phi = 0.10 and 0.40, one thread): rows hold 0.7
// to 3.5 partners, so the lanes idle, and a scatter costs more than the branches it saves.
template <class Law>
bool pair_rows(const PairArrays& a, const NeighborList& list, const Box& box,
               const ShellPotential& shell, const Law& law, std::size_t begin, std::size_t end) {
  const double R1sq = shell.R1 * shell.R1, R2sq = shell.R2 * shell.R2;
  const double amplitude = 2.0 * shell.V0 * (shell.R2 - shell.R1);
  const double* __restrict x = a.x;
  const double* __restrict y = a.y;
  const double* __restrict z = a.z;
  [[maybe_unused]] const double* __restrict vx = a.vx;
  [[maybe_unused]] const double* __restrict vy = a.vy;
  [[maybe_unused]] const double* __restrict vz = a.vz;
  double* __restrict fx_out = a.fx;
  double* __restrict fy_out = a.fy;
  double* __restrict fz_out = a.fz;
  [[maybe_unused]] float* __restrict ffx_out = a.ffx;
  [[maybe_unused]] float* __restrict ffy_out = a.ffy;
  [[maybe_unused]] float* __restrict ffz_out = a.ffz;
  const std::int32_t* __restrict entries = list.entries();
  const std::uint32_t* __restrict offsets = list.offsets();
  bool overlap = false;
  for (std::size_t i = begin; i < end; ++i) {
    const double xi = x[i], yi = y[i], zi = z[i];
    double fx = 0.0, fy = 0.0, fz = 0.0;
    [[maybe_unused]] double ffx = 0.0, ffy = 0.0, ffz = 0.0;
    for (std::uint32_t k = offsets[i]; k < offsets[i + 1]; ++k) {
      const std::int32_t j = entries[k];
      const double dx = box.minimum_image(xi - x[j]);
      const double dy = box.minimum_image(yi - y[j]);
      const double dz = box.minimum_image(zi - z[j]);
      const double r2 = dx * dx + dy * dy + dz * dz;
      if (r2 >= R2sq) continue;
      if (r2 <= R1sq) {
        overlap = true;
        continue;
      }
      const double r = std::sqrt(r2);
      const double s = r - shell.R1;
      const double normal = amplitude * (shell.R2 - r) / (s * s * s);
      const double radial = normal / r;
      double px = radial * dx, py = radial * dy, pz = radial * dz;  // on i from j
      fx += px, fy += py, fz += pz;
      if constexpr (Law::kUsesVelocity) {
        const double gx = vx[i] - vx[j], gy = vy[i] - vy[j], gz = vz[i] - vz[j];
        const double c = law.coefficient(normal, std::sqrt(gx * gx + gy * gy + gz * gz));
        const double qx = -c * gx, qy = -c * gy, qz = -c * gz;
        ffx += qx, ffy += qy, ffz += qz;
        ffx_out[j] -= static_cast<float>(qx);
        ffy_out[j] -= static_cast<float>(qy);
        ffz_out[j] -= static_cast<float>(qz);
        px += qx, py += qy, pz += qz;
      }
      fx_out[j] -= px;
      fy_out[j] -= py;
      fz_out[j] -= pz;
    }
    if constexpr (Law::kUsesVelocity) {
      ffx_out[i] += static_cast<float>(ffx);
      ffy_out[i] += static_cast<float>(ffy);
      ffz_out[i] += static_cast<float>(ffz);
      fx += ffx, fy += ffy, fz += ffz;
    }
    fx_out[i] += fx;
    fy_out[i] += fy;
    fz_out[i] += fz;
  }
  return overlap;
}

template <class Law>
CoreOverlap compute_pair_forces(Particles& p, const NeighborList& list, const Box& box,
                                const ShellPotential& shell, const Law& law) {
  const std::size_t n = p.size();
  const PairArrays a = PairArrays::of<Law>(p);
  const std::vector<std::size_t>& slab = list.slabs();
  const std::size_t slabs = slab.size() - 1;
  bool overlap = false;
#pragma omp parallel reduction(|| : overlap)
  {
#pragma omp for schedule(static)
    for (std::size_t i = 0; i < n; ++i) {
      a.fx[i] = 0.0, a.fy[i] = 0.0, a.fz[i] = 0.0;
      if constexpr (Law::kUsesVelocity) a.ffx[i] = 0.0f, a.ffy[i] = 0.0f, a.ffz[i] = 0.0f;
    }
    // Three phases (neighbor_list.hpp): within one, no two slabs write to the same particle, and
    // each particle's force receives its terms in an order fixed by the slabs alone. The loop's
    // end is the barrier between phases. Static, so that each thread takes the slabs of about
    // the particles it zeroed and that it kicks and drifts: with the slabs dealt out dynamically
    // the forces' cache lines moved between the cores at every phase, and two threads were
    // slower than one at phi = 0.10.
    const std::size_t phases = slabs == 1 ? 1 : 3;
    for (std::size_t phase = 0; phase < phases; ++phase) {
#pragma omp for schedule(static)
      for (std::size_t s = phase; s < slabs; s += phases)
        overlap = pair_rows(a, list, box, shell, law, slab[s], slab[s + 1]) || overlap;
    }
  }
  CoreOverlap result;
  if (overlap) {  // rare: find the worst pair serially, for the error message
    for (std::size_t i = 0; i < n; ++i)
      for (std::int32_t k = 0; k < list.count(i); ++k) {
        const std::int32_t j = list.neighbors(i)[k];
        const double dx = box.minimum_image(p.x[i] - p.x[j]);
        const double dy = box.minimum_image(p.y[i] - p.y[j]);
        const double dz = box.minimum_image(p.z[i] - p.z[j]);
        const double r = std::sqrt(dx * dx + dy * dy + dz * dz);
        if (r < result.r) result = {true, p.tag[i], p.tag[j], r};
      }
  }
  return result;
}

// Potential energy per particle, sum_{pairs} V / N, computed only when an observer asks.
double potential_energy_per_particle(const Particles& p, const NeighborList& list, const Box& box,
                                     const ShellPotential& shell);

}  // namespace granular::md
