// The one pair loop over the half neighbour list. Each pair's force is added to its row's
// particle and subtracted from the partner (Newton's third law, which the friction law obeys pair
// by pair too). Friction uses the velocities held when the forces are evaluated, i.e. the
// half-step velocities v(t + dt/2) of velocity Verlet (the kick-drift-force sequence has no
// v(t + dt) yet); the friction force at t + dt is thus lagged by dt/2, a first-order error in the
// dissipative part only, and the scheme stays explicit and symmetric.
#pragma once

#include <cmath>
#include <cstdint>
#include <limits>

#include "box.hpp"
#include "contact_laws.hpp"
#include "neighbor_list.hpp"
#include "pair_arrays.hpp"
#include "pair_rows_vector.hpp"
#include "paired_sweep.hpp"
#include "particles.hpp"
#include "slab_sweep.hpp"

namespace granular::md {

// The closest pair found inside the hard core (r <= R1), where the force is undefined.
struct CoreOverlap {
  bool found = false;
  std::int32_t tag_i = -1, tag_j = -1;
  double r = std::numeric_limits<double>::infinity();
};

// v itself, opaque to the optimiser: the product that made v is not fused into the additions
// that use it. GCC contracts a * b + c into one FMA (its default -ffp-contract=fast) where every
// use of a * b is an addition in the same block. The friction's product q = -c g has a float
// store among its uses when booked and only additions when not, so without this the two laws
// (and the AVX-512 form, which rounds the product) would round it differently.
inline double opaque(double v) {
#if defined(__x86_64__)
  __asm__("" : "+x"(v));
#elif defined(__aarch64__)
  __asm__("" : "+w"(v));
#else
  __asm__("" : "+m"(v));
#endif
  return v;
}

// Adds the forces of the pairs in rows [begin, end) to both partners; the forces must have been
// zeroed. Returns whether some pair was inside the core.
//
// The portable form, and the reference that the AVX-512 form (pair_rows_avx512.hpp) matches bit
// for bit. That form is the one an AVX-512 build runs: 1.5x to 1.8x faster at phi = 0.40 (N =
// 32000, one thread). An earlier AVX-512 form that gave each lane a row was 1.3x to 1.7x slower
// than this loop: rows hold 0.7 to 3.5 partners, so its lanes idled, and its vector scatter
// cost more than the branches it saved.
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
        const double qx = opaque(-c * gx), qy = opaque(-c * gy), qz = opaque(-c * gz);
        ffx += qx, ffy += qy, ffz += qz;
        if constexpr (Law::kKeepsFrictionPart) {
          ffx_out[j] -= static_cast<float>(qx);
          ffy_out[j] -= static_cast<float>(qy);
          ffz_out[j] -= static_cast<float>(qz);
        }
        px += qx, py += qy, pz += qz;
      }
      fx_out[j] -= px;
      fy_out[j] -= py;
      fz_out[j] -= pz;
    }
    if constexpr (Law::kUsesVelocity) {
      if constexpr (Law::kKeepsFrictionPart) {
        ffx_out[i] += static_cast<float>(ffx);
        ffy_out[i] += static_cast<float>(ffy);
        ffz_out[i] += static_cast<float>(ffz);
      }
      fx += ffx, fy += ffy, fz += ffz;
    }
    fx_out[i] += fx;
    fy_out[i] += fy;
    fz_out[i] += fz;
  }
  return overlap;
}

// The rows of one slab, [begin, end): adds their pair forces to both partners and returns
// whether a pair lies inside the core.
template <class Law>
bool run_pair_rows(const PairArrays& a, const NeighborList& list, const Box& box,
                   const ShellPotential& shell, const Law& law, std::size_t begin,
                   std::size_t end) {
#if GRANULAR_AVX512_KERNELS
  return pair_rows_avx512(a, list, box, shell, law, begin, end);
#elif GRANULAR_AVX2_KERNELS
  return pair_rows_avx2(a, list, box, shell, law, begin, end);
#else
  return pair_rows(a, list, box, shell, law, begin, end);
#endif
}

// Below a thousand particles a force call takes microseconds, less than waking a thread; and
// the order of the terms does not depend on the thread count, so one thread gives the same bits.
constexpr std::size_t kParallelForcesFrom = 1024;

// Adds the pair forces to forces the caller has zeroed (the engine does it in the first
// half-kick's pass, the last to read the old ones, and before its first force call); with
// `hooks`, a swept step's kick, drift and finish around the rows (slab_sweep.hpp), and then the
// hooks zero them.
template <class Law>
CoreOverlap compute_pair_forces(Particles& p, const NeighborList& list, const Box& box,
                                const ShellPotential& shell, const Law& law,
                                SweepHooks* hooks = nullptr) {
  const std::size_t n = p.size();
  const PairArrays a = PairArrays::of<Law>(p);
  // The slabs take their turns in the three phases (neighbor_list.hpp), with no barrier between
  // phases: each thread runs a contiguous run of slabs (about the particles that it kicks,
  // zeroes and drifts, so the forces' cache lines stay with it), and a slab waits only for
  // the earlier-phase slabs it shares particles with. Each particle's force thus
  // receives its terms in the phase order whatever the thread count, and a thread is not held
  // up by the whole phase: with 27 slabs (N = 32000, phi = 0.40) a barrier per phase left one
  // thread 5 slabs and the other 4 in each phase.
  auto rows = [&](std::size_t begin, std::size_t end) {
    return run_pair_rows(a, list, box, shell, law, begin, end);
  };
  const SweepOutcome swept = sweep_slabs(list.slabs(), n, rows, hooks, n >= kParallelForcesFrom);
  CoreOverlap result;
  // A stopped sweep's forces are discarded (SweepHooks::prepare), and a pair inside the core
  // will be found again by the forces computed after the rebuild.
  if (swept.rows_flagged &&
      !swept.stopped) {  // rare: find the worst pair serially, for the error message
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

// Two steps' pair forces in one sweep (paired_sweep.hpp), the hooks' kicks and drifts around
// the rows. A pair inside the core is only flagged: the caller finds it in a force call of its
// own, at the state of the step that met it.
template <class Law>
PairedSweepOutcome sweep_pair_forces(Particles& p, const NeighborList& list, const Box& box,
                                     const ShellPotential& shell, const Law& law,
                                     PairedSweepHooks& hooks) {
  const PairArrays a = PairArrays::of<Law>(p);
  auto rows = [&](std::size_t begin, std::size_t end) {
    return run_pair_rows(a, list, box, shell, law, begin, end);
  };
  return sweep_slab_pairs(list.slabs(), rows, hooks, p.size() >= kParallelForcesFrom);
}

// Potential energy per particle, sum_{pairs} V / N, computed only when an observer asks.
double potential_energy_per_particle(const Particles& p, const NeighborList& list, const Box& box,
                                     const ShellPotential& shell);

}  // namespace granular::md
