// The engine's passes over the particles, each on a range so that a step can run them slab by slab:
// the kicks, the drift, the forces' zeroing and the friction's books (engine.cpp, swept_step.cpp).
#pragma once

#include <algorithm>
#include <array>
#include <cmath>
#include <cstddef>
#include <limits>
#include <optional>

#include "box.hpp"
#include "neighbor_list.hpp"
#include "particles.hpp"

namespace granular::md {

// v += h f for particles [begin, end): the second half-kick where it runs as a pass of its own
// (kick_then_drift below is the first, fused with the drift).
inline void half_kick(Particles& p, double h, std::size_t begin, std::size_t end) {
  // Raw restrict pointers: through the vectors' members the compiler must assume the stores may
  // alias the other arrays' data pointers, and leaves the loop scalar.
  double* __restrict vx = p.vx.data();
  double* __restrict vy = p.vy.data();
  double* __restrict vz = p.vz.data();
  const double* __restrict fx = p.fx.data();
  const double* __restrict fy = p.fy.data();
  const double* __restrict fz = p.fz.data();
#pragma omp simd
  for (std::size_t i = begin; i < end; ++i) {
    vx[i] += h * fx[i];
    vy[i] += h * fy[i];
    vz[i] += h * fz[i];
  }
}

// The velocities and forces as plain pointers, for the loops that only read them: indexed
// through Particles' vectors, GCC 12 vectorised such a loop with a gather for every load (the
// speed bound's took a tenth of a heated swept step at N = 350000, phi = 0.10, instead of a
// hundredth). Loads alone need no __restrict.
struct VelocitiesAndForces {
  const double *vx, *vy, *vz, *fx, *fy, *fz;
};
inline VelocitiesAndForces velocities_and_forces(const Particles& p) {
  return {p.vx.data(), p.vy.data(), p.vz.data(), p.fx.data(), p.fy.data(), p.fz.data()};
}

// The friction parts of [begin, end) set to zero, where they are kept (for the books).
inline void zero_friction_parts(Particles& p, std::size_t begin, std::size_t end) {
  if (!p.has_friction_forces()) return;
  std::fill(p.ffx.begin() + begin, p.ffx.begin() + end, 0.0f);
  std::fill(p.ffy.begin() + begin, p.ffy.begin() + end, 0.0f);
  std::fill(p.ffz.begin() + begin, p.ffz.begin() + end, 0.0f);
}

// All forces zeroed, for the first force call (the steps zero them in their kicks).
inline void zero_forces(Particles& p, std::size_t begin, std::size_t end) {
  std::fill(p.fx.begin() + begin, p.fx.begin() + end, 0.0);
  std::fill(p.fy.begin() + begin, p.fy.begin() + end, 0.0);
  std::fill(p.fz.begin() + begin, p.fz.begin() + end, 0.0);
  zero_friction_parts(p, begin, end);
}

// The friction's books. A kick v_a -> v_b = v_a + h f changes the kinetic energy by
// h f.(v_a + v_b)/2 exactly, so the friction part f^f does work h f^f.(v_a + h f/2): the balance
// E(t) - E(0) = W_heating - W_friction then closes up to the conservative integration error of
// velocity Verlet alone. Both half-kicks that use one force are booked in the pass of the second
// (the next step's first kick starts from the velocities that pass leaves, less the mean it
// removes: Engine::book_friction_work), so the first kick streams no friction data: sum +=
// sum f^f.(v + h f/2) over [begin, end) at the present velocities.
inline void add_friction_power(const Particles& p, double h, std::size_t begin, std::size_t end,
                               double& sum) {
  const auto [vx, vy, vz, fx, fy, fz] = velocities_and_forces(p);
  const float* __restrict ffx = p.ffx.data();
  const float* __restrict ffy = p.ffy.data();
  const float* __restrict ffz = p.ffz.data();
  const double half_h = 0.5 * h;
  double power = 0.0;
#pragma omp simd reduction(+ : power)
  for (std::size_t i = begin; i < end; ++i)
    power += kick_power(ffx[i], ffy[i], ffz[i], vx[i], vy[i], vz[i], fx[i], fy[i], fz[i], half_h);
  sum += power;
}

// Whether one of particles [begin, end) has moved farther than the list's trigger distance since
// its last build. The positions are not wrapped by the drift but at each rebuild
// (NeighborList::rebuild): between builds a particle moves less than half the skin, so it stays
// within skin/2 of [0, L), which every minimum image allows, and its displacement needs no
// image. That keeps the image counters and the wrap out of the hottest streaming pass (at phi =
// 0.10 the drift was a fifth of a step).
inline bool moved_past_trigger(const Particles& p, const NeighborList& list, std::size_t begin,
                               std::size_t end) {
  const double* x = p.x.data();
  const double* y = p.y.data();
  const double* z = p.z.data();
  const double* x0 = list.reference_x().data();
  const double* y0 = list.reference_y().data();
  const double* z0 = list.reference_z().data();
  const double trigger2 = list.trigger_distance2();
  int moved_far = 0;
#pragma omp simd reduction(| : moved_far)
  for (std::size_t i = begin; i < end; ++i) {
    const double dx = x[i] - x0[i], dy = y[i] - y0[i], dz = z[i] - z0[i];
    moved_far |= dx * dx + dy * dy + dz * dz > trigger2;
  }
  return moved_far != 0;
}

// For particles [begin, end): v += h f, kKicks times (the same additions as kKicks passes), with
// kLessMean after v -= mean (the same subtraction as the heating's own pass would make); f = 0
// once read, for the next force call (the kick is the forces' last reader: there the lines are
// in cache, where a pass of their own had cost 3% of a step, and a memset per array and chunk of
// 256 particles still 3% of a full step); then x += dt v. Returns the largest |v|^2 after the
// kick. One loop holds each velocity in a register from its kicks to its drift: as three loops
// over each chunk (the kick, the largest speed, the drift) they read the velocities three times
// from L1, and the kick stored each velocity after each of its additions. The same operations
// per particle as those loops, so the same bits.
template <int kKicks, bool kLessMean>
inline double kick_then_drift(Particles& p, double h, double dt, std::size_t begin, std::size_t end,
                              const std::array<double, 3>& mean) {
  double* __restrict vx = p.vx.data();
  double* __restrict vy = p.vy.data();
  double* __restrict vz = p.vz.data();
  double* __restrict fx = p.fx.data();
  double* __restrict fy = p.fy.data();
  double* __restrict fz = p.fz.data();
  double* __restrict x = p.x.data();
  double* __restrict y = p.y.data();
  double* __restrict z = p.z.data();
  const double mx = mean[0], my = mean[1], mz = mean[2];
  double v2max = 0.0;
#pragma omp simd reduction(max : v2max)
  for (std::size_t i = begin; i < end; ++i) {
    double ux = vx[i], uy = vy[i], uz = vz[i];
    if constexpr (kLessMean) ux -= mx, uy -= my, uz -= mz;
    for (int k = 0; k < kKicks; ++k) {
      ux += h * fx[i];
      uy += h * fy[i];
      uz += h * fz[i];
    }
    vx[i] = ux, vy[i] = uy, vz[i] = uz;
    fx[i] = 0.0, fy[i] = 0.0, fz[i] = 0.0;
    v2max = std::max(v2max, ux * ux + uy * uy + uz * uz);
    x[i] += dt * ux;
    y[i] += dt * uy;
    z[i] += dt * uz;
  }
  return v2max;
}

// Particles per chunk of the passes that run several loops over each chunk (the friction's
// books): small enough that a chunk's velocities are still in L1 when the next loop reads them.
// In the kick and drift, the unit whose displacement test the speed bound skips.
constexpr std::size_t kChunk = 256;

// Below the trigger distance by more than the rounding of |x - x0|^2 (a few ulps): a chunk
// whose bound stays below it skips the test.
inline double untested_distance(const NeighborList& list) {
  return std::sqrt(list.trigger_distance2()) * (1.0 - 1e-12);
}

// What kick_and_drift's chunks of [begin, end) found: their largest speed after the kick, and
// whether the displacement test found a particle past the trigger.
struct DriftFindings {
  double v2max = 0.0;
  bool moved_far = false;
};

// The friction parts' lines of particles [begin, end), fetched for writing, where they are kept
// (for the books). The pair loop adds into them next, from the rows that reach these particles:
// in a sweep right after this slab's kick and drift, which brings the slab's forces into cache
// as it zeroes them, while the friction parts were last touched by the heating's pass a sweep
// earlier, and their loads were the booked scatter's hottest instructions. Three prefetches
// per 16 particles. The booked step's time over the full model's at N = 350000 (each the median
// of 9 runs, alternating with the build without): phi 0.40, 1.104 -> 1.065, 1.083 -> 1.060,
// 1.155 -> 1.078 and 1.090 -> 1.096 on one thread, 1.150 -> 1.112 on two; phi 0.10, 1.191 ->
// 1.177 and 1.174 -> 1.177 on one thread, 1.160 -> 1.113 on two. At N = 32000 (separate
// passes): 1.071 -> 1.062.
inline void prefetch_friction_parts(const Particles& p, std::size_t begin, std::size_t end) {
  if (!p.has_friction_forces()) return;
  constexpr std::size_t kFloatsPerLine = 16;
  for (std::size_t k = begin; k < end; k += kFloatsPerLine) {
    __builtin_prefetch(p.ffx.data() + k, /*for writing=*/1);
    __builtin_prefetch(p.ffy.data() + k, 1);
    __builtin_prefetch(p.ffz.data() + k, 1);
  }
}

// kick_and_drift on particles [begin, end), with `travelled` at the step's start.
template <int kKicks>
inline void kick_and_drift_range(Particles& p, double h, const NeighborList& list, double dt,
                                 double travelled, const std::array<double, 3>* mean,
                                 std::size_t begin, std::size_t end, DriftFindings& found) {
  const double untested = untested_distance(list);
  for (std::size_t c = begin; c < end; c += kChunk) {
    const std::size_t c_end = std::min(end, c + kChunk);
    prefetch_friction_parts(p, c, c_end);
    const double chunk_v2max = mean ? kick_then_drift<kKicks, true>(p, h, dt, c, c_end, *mean)
                                    : kick_then_drift<kKicks, false>(p, h, dt, c, c_end, {});
    found.v2max = std::max(found.v2max, chunk_v2max);
    if (travelled + dt * std::sqrt(chunk_v2max) >= untested)
      found.moved_far = moved_past_trigger(p, list, c, c_end) || found.moved_far;
  }
}

// `travelled` after a step whose largest speed after the kick was sqrt(v2max): each
// coordinate's addition in the drift rounds by at most half an ulp of |x| < 2 L.
inline double travelled_after(double travelled, double dt, double v2max, const Box& box) {
  return travelled + dt * std::sqrt(v2max) + 4.0 * box.L * std::numeric_limits<double>::epsilon();
}

// The first half-kick (kKicks = 2: the last step's second one too; with `mean`, after the last
// step's heating's mean velocity is removed), the forces' zeroing, the drift and the list's
// displacement test in one pass over the particles (chunk by chunk; the same operations per
// particle as separate loops, so the same bits: at low density these streaming passes, not the
// forces, are most of a step). Returns whether a rebuild is due.
//
// `travelled` bounds how far any particle has moved since the last build: each step adds dt
// times that step's largest speed, and the drift's rounding. A chunk whose own largest speed
// keeps the bound below the trigger distance cannot trigger, and skips the test: its
// reference positions, a quarter of the pass's reads, stay in memory. The bound is tight in a
// dilute gas, whose fastest particle is the one that triggers: at phi = 0.10 the test runs in
// the last steps before each build only, and the rebuilds come at the same steps.
template <int kKicks = 1>
inline bool kick_and_drift(Particles& p, double h, const NeighborList& list, const Box& box,
                           double dt, double& travelled,
                           const std::optional<std::array<double, 3>>& mean = std::nullopt) {
  const std::size_t n = p.size(), chunks = (n + kChunk - 1) / kChunk;
  bool moved_far = false;
  double v2max = 0.0;
#pragma omp parallel for schedule(static) reduction(|| : moved_far) reduction(max : v2max)
  for (std::size_t c = 0; c < chunks; ++c) {
    DriftFindings found;
    kick_and_drift_range<kKicks>(p, h, list, dt, travelled, mean ? &*mean : nullptr, c * kChunk,
                                 std::min(n, (c + 1) * kChunk), found);
    v2max = std::max(v2max, found.v2max);
    moved_far = moved_far || found.moved_far;
  }
  travelled = travelled_after(travelled, dt, v2max, box);
  return moved_far;
}

// The largest |v + h f|^2, a particle's speed after the next pass's half-kick before the mean it
// removes: swept_step.cpp's bound on that speed.
inline double kicked_speed2(const Particles& p, double h, std::size_t begin, std::size_t end) {
  const auto [vx, vy, vz, fx, fy, fz] = velocities_and_forces(p);
  double v2max = 0.0;
#pragma omp simd reduction(max : v2max)
  for (std::size_t i = begin; i < end; ++i) {
    const double ux = vx[i] + h * fx[i], uy = vy[i] + h * fy[i], uz = vz[i] + h * fz[i];
    v2max = std::max(v2max, ux * ux + uy * uy + uz * uz);
  }
  return v2max;
}

// A bound on any particle's speed after the next kick from the largest |v + h f|^2 that
// kicked_speed2 found, plus |mean| where the kick removes a mean velocity first. The slack
// covers the rounding between that sum and the kick's own additions: a few ulps, far inside it.
inline double speed_bound(double kicked_v2max, const std::array<double, 3>& mean) {
  constexpr double kRelativeSlack = 1e-9, kAbsoluteSlack = 1e-9;
  const double mean_speed = std::sqrt(mean[0] * mean[0] + mean[1] * mean[1] + mean[2] * mean[2]);
  return (std::sqrt(kicked_v2max) + mean_speed) * (1.0 + kRelativeSlack) + kAbsoluteSlack;
}

// The second half-kick of an unheated step with the friction's books, on [begin, end), chunk by
// chunk: the power at the velocities it starts from (acc[0]), the kick, then the power at the
// velocities the next kick starts from (acc[1]); the friction parts zeroed as they are read for
// the last time (Particles::ffx). Engine::book_friction_work takes the sums.
inline void second_half_kick_with_books(Particles& p, double h, std::size_t begin, std::size_t end,
                                        std::array<double, 2>& acc) {
  for (std::size_t c = begin; c < end; c += kChunk) {
    const std::size_t c_end = std::min(end, c + kChunk);
    add_friction_power(p, h, c, c_end, acc[0]);
    half_kick(p, h, c, c_end);
    add_friction_power(p, h, c, c_end, acc[1]);
    zero_friction_parts(p, c, c_end);
  }
}

// The second half-kick of a step without friction or heating, as a pass of its own.
inline void second_half_kick(Particles& p, double h) {
  const std::size_t n = p.size(), chunks = (n + kChunk - 1) / kChunk;
#pragma omp parallel for schedule(static)
  for (std::size_t c = 0; c < chunks; ++c)
    half_kick(p, h, c * kChunk, std::min(n, (c + 1) * kChunk));
}

}  // namespace granular::md
