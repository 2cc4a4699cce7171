// The one pair loop over the full neighbour list. Friction uses the velocities held when the
// forces are evaluated, i.e. the half-step velocities v(t + dt/2) of velocity Verlet (the kick-
// drift-force sequence has no v(t + dt) yet); the friction force at t + dt is thus lagged by dt/2,
// a first-order error in the dissipative part only, and the scheme stays explicit and symmetric.
#pragma once

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <limits>

#include <omp.h>

#include "box.hpp"
#include "contact_laws.hpp"
#include "neighbor_list.hpp"
#include "pair_arrays.hpp"
#include "pair_rows_avx512.hpp"
#include "particles.hpp"

namespace granular::md {

// The closest pair found inside the hard core (r <= R1), where the force is undefined.
struct CoreOverlap {
  bool found = false;
  std::int32_t tag_i = -1, tag_j = -1;
  double r = std::numeric_limits<double>::infinity();
};

// The scalar loop's fused operations, spelled out where the target has FMA (every AVX-512 target
// does), so that the AVX-512 kernel, which must match the scalar loop bit for bit, does not depend
// on how a compiler contracts a * b + c. They are the contractions GCC 12 chose for the plain
// source, so the trajectories (and the golden rows) are those of the plain loop.
inline double fused_mul_add(double a, double b, double c) {
#if defined(__FMA__)
  return std::fma(a, b, c);
#else
  return a * b + c;
#endif
}
inline double fused_minimum_image(const Box& box, double d) {  // Box::minimum_image
  return fused_mul_add(-box.L, std::nearbyint(d * box.inv_L), d);
}
inline double fused_norm2(double a, double b, double c) {  // a^2 + b^2 + c^2
  return fused_mul_add(c, c, fused_mul_add(a, a, b * b));
}

// Forces for rows [begin, end), one row at a time: the reference loop, and the kernel wherever
// AVX-512 is absent. Returns whether some pair was inside the core.
template <class Law>
bool pair_rows_scalar(const PairArrays& a, const NeighborList& list, const Box& box,
                      const ShellPotential& shell, const Law& law, std::size_t begin,
                      std::size_t end) {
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
  bool overlap = false;
  for (std::size_t i = begin; i < end; ++i) {
    const double xi = x[i], yi = y[i], zi = z[i];
    double fx = 0.0, fy = 0.0, fz = 0.0;
    [[maybe_unused]] double ffx = 0.0, ffy = 0.0, ffz = 0.0;
    const std::int32_t* nb = list.neighbors(i);
    const std::int32_t count = list.count(i);
    for (std::int32_t k = 0; k < count; ++k) {
      const std::int32_t j = nb[k];
      const double dx = fused_minimum_image(box, xi - x[j]);
      const double dy = fused_minimum_image(box, yi - y[j]);
      const double dz = fused_minimum_image(box, zi - z[j]);
      const double r2 = fused_norm2(dx, dy, dz);
      if (r2 >= R2sq) continue;
      if (r2 <= R1sq) {
        overlap = true;
        continue;
      }
      const double r = std::sqrt(r2);
      const double s = r - shell.R1;
      const double normal = amplitude * (shell.R2 - r) / (s * s * s);
      const double radial = normal / r;
      fx = fused_mul_add(radial, dx, fx);
      fy = fused_mul_add(radial, dy, fy);
      fz = fused_mul_add(radial, dz, fz);
      if constexpr (Law::kUsesVelocity) {
        const double gx = vx[i] - vx[j], gy = vy[i] - vy[j], gz = vz[i] - vz[j];
        const double g2 = fused_norm2(gx, gy, gz);
        const double c = law.coefficient(normal, std::sqrt(g2));
        ffx = fused_mul_add(-c, gx, ffx);
        ffy = fused_mul_add(-c, gy, ffy);
        ffz = fused_mul_add(-c, gz, ffz);
      }
    }
    if constexpr (Law::kUsesVelocity) {
      ffx_out[i] = static_cast<float>(ffx), ffy_out[i] = static_cast<float>(ffy),
      ffz_out[i] = static_cast<float>(ffz);
      fx += ffx, fy += ffy, fz += ffz;
    }
    fx_out[i] = fx;
    fy_out[i] = fy;
    fz_out[i] = fz;
  }
  return overlap;
}

// Builds with AVX-512 have both kernels; they give the same bits, so which one runs is a matter of
// speed alone (kernel_chooser.hpp times them on the run).
enum class PairKernel { kScalar, kVector };
inline constexpr bool kVectorPairKernel = GRANULAR_AVX512_PAIR_ROWS;

template <class Law>
CoreOverlap compute_pair_forces(Particles& p, const NeighborList& list, const Box& box,
                                const ShellPotential& shell, const Law& law,
                                PairKernel kernel = PairKernel::kScalar) {
  const std::size_t n = p.size();
  const PairArrays a = PairArrays::of<Law>(p);
  // Each row is summed by one thread in list order, so the forces do not depend on the thread
  // count. The vector kernel gathers list entries with 32-bit signed indices.
  const bool vector =
      kVectorPairKernel && kernel == PairKernel::kVector && list.size() < (std::size_t{1} << 31);
  bool overlap = false;
  if (vector) {
#if GRANULAR_AVX512_PAIR_ROWS
    const std::size_t groups = (n + kPairRowGroup - 1) / kPairRowGroup;
#pragma omp parallel for schedule(static) reduction(|| : overlap)
    for (std::size_t g = 0; g < groups; ++g) {
      const std::size_t begin = g * kPairRowGroup, end = std::min(n, begin + kPairRowGroup);
      overlap = pair_rows_avx512(a, list, box, shell, law, begin, end) || overlap;
    }
#endif
  } else {
#pragma omp parallel reduction(|| : overlap)
    {
      const std::size_t threads = static_cast<std::size_t>(omp_get_num_threads());
      const std::size_t t = static_cast<std::size_t>(omp_get_thread_num());
      overlap = pair_rows_scalar(a, list, box, shell, law, n * t / threads, n * (t + 1) / threads);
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
