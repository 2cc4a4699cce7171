// The inner loop of the DSMC (dsmc.cpp): one step's candidate pairs, tested by Bird's
// no-time-counter rule and collided, with the lazy white noise brought up to date on the way.
// Internal to kinetic/, and exposed for the test that the vector kernels give the scalar
// kernel's bits.
#pragma once

#include <array>
#include <cmath>
#include <cstdint>
#include <vector>

#include "batched_rng.hpp"

namespace granular::kinetic {

using Vec = std::array<double, 3>;

// One 32-byte record per molecule (velocity, and the step up to which its noise has been
// applied), so that a candidate touches one cache line per molecule and the vector kernel loads
// a record as one register.
struct alignas(32) Molecule {
  Vec v;
  std::int64_t noise_step = 0;
};

// The widths of the pending noise: a molecule last brought up to date k steps ago has k
// independent kicks of variance xi^2 dt per component pending, one Gaussian of variance
// k xi^2 dt. Collisions and every observable depend on velocity differences only, so the
// removal of the mean kick (a common shift of all velocities) is implicit: temperatures and
// moments are measured relative to the mean, which keeps the (N-1)/N heating factor exactly.
struct NoiseWidths {
  double per_step = 0;        // xi^2 dt
  std::vector<double> table;  // sqrt(k xi^2 dt) for the common small k: no square root there

  explicit NoiseWidths(double variance_per_step);
  double of(std::int64_t pending) const {
    return pending < static_cast<std::int64_t>(table.size())
               ? table[static_cast<std::size_t>(pending)]
               : std::sqrt(per_step * static_cast<double>(pending));
  }
  // Brings a up to `step` with the three standard normals z (a width of 0 if nothing is
  // pending).
  void catch_up(Molecule& a, std::int64_t step, const double* z, std::size_t stride) const {
    const double s = of(step - a.noise_step);
    for (int k = 0; k < 3; ++k) a.v[k] = std::fma(s, z[k * stride], a.v[k]);
    a.noise_step = step;
  }
};

// The random numbers of up to kSize candidates, drawn before the loop so that it has no refill
// tests: the pair, the acceptance uniform and, for the lazy noise, three normals for each of the
// two molecules (row k of the normals, candidate c at noise_row(k)[c], for component k % 3 of
// molecule k / 3, 0 = first).
struct CandidateChunk {
  static constexpr std::size_t kSize = 256;
  alignas(64) std::array<std::uint32_t, kSize> first, second;
  alignas(64) std::array<double, kSize> acceptance;
  // Rows of `count` normals one after the other, so that the generator fills them in one call.
  alignas(64) std::array<double, 6 * kSize> noise;
  std::size_t count = 0;

  const double* noise_row(int k) const {
    return noise.data() + static_cast<std::size_t>(k) * count;
  }

  void draw(std::size_t n, std::uint64_t particles, bool lazy_noise, BatchedRng& rng,
            BatchedRng& noise_rng);
};

// The kinetic energy lost is summed in eight lanes, candidate c of a chunk into lane c % 8, and
// the lanes are added in order at the end: the vector kernel then adds one register per group
// of eight candidates, not a serial chain of eight scalar additions, and both kernels still give
// the same bits.
struct StepCollisions {
  static constexpr std::size_t kLanes = 8;  // CandidateChunk::kSize is a multiple of it
  alignas(64) std::array<double, kLanes> lost_lanes{};
  std::int64_t accepted = 0;

  double lost() const {
    double sum = 0;
    for (double l : lost_lanes) sum += l;
    return sum;
  }
};

// The acceptance bound, raised whenever a faster pair appears.
struct AcceptanceBound {
  double g_max;
  std::int64_t updates = 0;
};

inline double norm2(const Vec& a) {
  return std::fma(a[2], a[2], std::fma(a[1], a[1], a[0] * a[0]));
}
inline double dot(const Vec& a, const Vec& b) {
  return std::fma(a[2], b[2], std::fma(a[1], b[1], a[0] * b[0]));
}

// Candidates [begin, end) of the chunk, one after the other: brings both molecules' noise up to
// date, raises the bound if the pair is faster, and accepts with probability g / g_max (compared
// squared, so that a rejected candidate, three in four, takes no square root). `collide(vi, vj,
// g, g2)` returns the energy lost. The records of candidate c + 8 are prefetched while c is
// tested, which hides the cache misses of random access at large N.
template <class Collide>
void candidate_loop(std::vector<Molecule>& gas, const CandidateChunk& chunk, std::size_t begin,
                    std::size_t end, std::int64_t step, bool lazy_noise, const NoiseWidths& widths,
                    AcceptanceBound& bound, StepCollisions& out, Collide&& collide) {
  constexpr std::size_t kAhead = 8;
  for (std::size_t c = begin; c < end; ++c) {
    if (c + kAhead < end)
      __builtin_prefetch(&gas[chunk.first[c + kAhead]], 1),
          __builtin_prefetch(&gas[chunk.second[c + kAhead]], 1);
    Molecule& a = gas[chunk.first[c]];
    Molecule& b = gas[chunk.second[c]];
    if (lazy_noise) {
      widths.catch_up(a, step, chunk.noise_row(0) + c, chunk.count);
      widths.catch_up(b, step, chunk.noise_row(3) + c, chunk.count);
    }
    const Vec g = {a.v[0] - b.v[0], a.v[1] - b.v[1], a.v[2] - b.v[2]};
    const double g2 = norm2(g);
    if (g2 > bound.g_max * bound.g_max) bound.g_max = std::sqrt(g2), ++bound.updates;
    const double threshold = chunk.acceptance[c] * bound.g_max;
    if (threshold * threshold < g2) {
      out.lost_lanes[c % StepCollisions::kLanes] += collide(a.v, b.v, g, g2);
      ++out.accepted;
    }
  }
}

// Inelastic hard spheres with restitution e: v_i' = v_i - (1+e)/2 (n.g) n and the opposite for
// v_j, the normal drawn from the law n.g on the hemisphere around g.
// The kernels (the same bits): the scalar loop, four candidates per AVX2 register, eight per
// AVX-512 register, each built where the target has it.
enum class CandidateKernel { kScalar, kAvx2, kAvx512 };
StepCollisions collide_ihs_chunk(std::vector<Molecule>& gas, const CandidateChunk& chunk,
                                 std::int64_t step, bool lazy_noise, const NoiseWidths& widths,
                                 double e, AcceptanceBound& bound, BatchedRng& rng,
                                 CandidateKernel kernel);
bool candidate_kernel_available(CandidateKernel kernel);
CandidateKernel fastest_candidate_kernel();  // the widest built

// One binary IHS collision with the disc point d (Marsaglia's map of the unit disc onto the
// sphere gives the collision normal's direction): updates vi, vj; returns the energy lost.
double collide_ihs(double e, Vec& vi, Vec& vj, const Vec& g, double g2, BatchedRng::DiscPoint d);

}  // namespace granular::kinetic
