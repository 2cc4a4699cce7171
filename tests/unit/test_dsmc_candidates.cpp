// The vector candidate kernels against the scalar one: four or eight candidates per register must
// give the scalar loop's bits, velocities, noise steps, energy sum, acceptance bound and all, also
// where a group falls back to the scalar loop (a molecule twice in it, or a pair faster than
// g_max).
#include <gtest/gtest.h>

#include <cmath>
#include <cstring>
#include <vector>

#include "dsmc_candidates.hpp"

namespace granular::kinetic {
namespace {

struct Trial {
  std::vector<Molecule> gas;
  AcceptanceBound bound;
  struct {
    double lost = 0;
    std::int64_t accepted = 0;
  } total;
};

// `steps` steps of `per_step` candidates on N Maxwellian molecules, white noise lazy or not.
Trial run(CandidateKernel kernel, std::size_t N, double g_max, bool lazy, int steps,
          std::size_t per_step) {
  BatchedRng init(7, Stream::kInitialVelocities), rng(8, Stream::kDsmcCollisions),
      noise(9, Stream::kDsmcNoise);
  Trial t{std::vector<Molecule>(N), {g_max}, {}};
  for (Molecule& m : t.gas)
    for (double& c : m.v) c = init.normal();
  const NoiseWidths widths(0.01);
  CandidateChunk chunk;
  for (int step = 1; step <= steps; ++step) {
    chunk.draw(per_step, N, lazy, rng, noise);
    const StepCollisions s =
        collide_ihs_chunk(t.gas, chunk, step, lazy, widths, 0.7, t.bound, rng, kernel);
    t.total.lost += s.lost();
    t.total.accepted += s.accepted;
  }
  return t;
}

void expect_same_bits(const Trial& a, const Trial& b) {
  ASSERT_EQ(a.gas.size(), b.gas.size());
  EXPECT_EQ(std::memcmp(a.gas.data(), b.gas.data(), a.gas.size() * sizeof(Molecule)), 0);
  EXPECT_EQ(a.total.lost, b.total.lost);
  EXPECT_EQ(a.total.accepted, b.total.accepted);
  EXPECT_EQ(a.bound.g_max, b.bound.g_max);
  EXPECT_EQ(a.bound.updates, b.bound.updates);
}

// Each vector kernel built (AVX2: groups of four; AVX-512: eight) against the scalar loop.
void expect_kernel_gives_the_scalar_bits(CandidateKernel kernel) {
  // N = 1000: a group's molecules repeat one now and then (fallback exercised); N = 1e5:
  // rarely. A chunk of 203 candidates leaves a scalar tail of 3.
  for (const std::size_t N : {1000u, 100000u})
    for (const bool lazy : {true, false}) {
      const Trial scalar = run(CandidateKernel::kScalar, N, 8.5, lazy, 40, 203);
      const Trial vector = run(kernel, N, 8.5, lazy, 40, 203);
      EXPECT_GT(scalar.total.accepted, 1000);
      expect_same_bits(scalar, vector);
    }
  // A bound far too low: faster pairs appear in many groups and raise it on the way.
  const Trial scalar = run(CandidateKernel::kScalar, 5000, 1.0, true, 20, 256);
  const Trial vector = run(kernel, 5000, 1.0, true, 20, 256);
  EXPECT_GT(scalar.bound.updates, 3);
  expect_same_bits(scalar, vector);
}

TEST(DsmcCandidates, Avx512KernelGivesTheScalarBits) {
  if (!candidate_kernel_available(CandidateKernel::kAvx512))
    GTEST_SKIP() << "built without AVX-512";
  expect_kernel_gives_the_scalar_bits(CandidateKernel::kAvx512);
}

TEST(DsmcCandidates, Avx2KernelGivesTheScalarBits) {
  if (!candidate_kernel_available(CandidateKernel::kAvx2)) GTEST_SKIP() << "built without AVX2";
  expect_kernel_gives_the_scalar_bits(CandidateKernel::kAvx2);
}

// Collisions conserve momentum, and the noise adds exactly its normals times the width.
TEST(DsmcCandidates, CollisionsConserveMomentumAndNoiseIsTheWidthTimesTheNormals) {
  const std::size_t N = 2000;
  const Trial t = run(CandidateKernel::kScalar, N, 8.5, false, 30, 256);
  BatchedRng init(7, Stream::kInitialVelocities);
  Vec before = {0, 0, 0}, after = {0, 0, 0};
  for (std::size_t i = 0; i < N; ++i)
    for (int a = 0; a < 3; ++a) before[a] += init.normal(), after[a] += t.gas[i].v[a];
  for (int a = 0; a < 3; ++a) EXPECT_NEAR(after[a], before[a], 1e-10);
  EXPECT_GT(t.total.lost, 0.0);

  const NoiseWidths widths(0.01);
  Molecule m{{1.0, 2.0, 3.0}, 5};
  const double z[3] = {0.5, -1.0, 2.0};
  widths.catch_up(m, 9, z, 1);  // four steps pending: width sqrt(0.04) = 0.2
  EXPECT_DOUBLE_EQ(m.v[0], 1.1);
  EXPECT_DOUBLE_EQ(m.v[1], 1.8);
  EXPECT_DOUBLE_EQ(m.v[2], 3.4);
  EXPECT_EQ(m.noise_step, 9);
  EXPECT_EQ(widths.of(5000), std::sqrt(0.01 * 5000));  // beyond the table
}

}  // namespace
}  // namespace granular::kinetic
