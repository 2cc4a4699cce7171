#include "dsmc_sampling.hpp"

#include <algorithm>
#include <array>
#include <cmath>

namespace granular::kinetic {
namespace {

// The moments of the gas relative to `mean`, each molecule averaged over its pending noise of
// variance per_step (step - noise_step + offset) per component (noisy_moments). In eight-lane
// sums: the polynomials are most of a sample's arithmetic.
VelocityMoments moments_with_pending_noise(std::vector<Molecule>& gas, const Vec& mean,
                                           double per_step, std::int64_t step, double offset) {
  double v2 = 0, v4 = 0, v6 = 0, v8 = 0;
  const std::size_t N = gas.size();
  const double clock = static_cast<double>(step) + offset;
  // Read-only: the stores of shifted components, mixed with loads of the records, stalled on
  // forwarding and cost as much as the arithmetic.
#pragma omp simd reduction(+ : v2, v4, v6, v8)
  for (std::size_t i = 0; i < N; ++i) {
    const Molecule& u = gas[i];
    const double wx = u.v[0] - mean[0], wy = u.v[1] - mean[1], wz = u.v[2] - mean[2];
    const double w2 = wx * wx + wy * wy + wz * wz;
    const NoisyMoments m =
        noisy_moments(w2, per_step * (clock - static_cast<double>(u.noise_step)));
    v2 += m.m2, v4 += m.m4, v6 += m.m6, v8 += m.m8;
  }
  // The stored velocities are re-centred only once the mean has drifted by 1% of the thermal
  // speed: collisions see velocity differences only, and the moments are taken relative to the
  // mean in any case, so a drift costs nothing until it would cost precision. Re-centring at
  // every sample was a store pass over the gas, 4% of a run.
  if (norm2(mean) > 1e-4 * v2 / static_cast<double>(N))
    for (Molecule& u : gas)
      for (int a = 0; a < 3; ++a) u.v[a] -= mean[a];
  VelocityMoments m;
  m.n = static_cast<double>(N), m.v2 = v2, m.v4 = v4, m.v6 = v6, m.v8 = v8;
  return m;
}

// The mean velocity, in four sets of sums (molecule i into set i % 4): GCC does not vectorise
// these reductions over the records, and one set's chains of dependent additions had made this
// pass as slow as the moments' polynomials.
Vec mean_velocity(const std::vector<Molecule>& gas) {
  constexpr std::size_t kSets = 4;
  const std::size_t N = gas.size();
  std::array<Vec, kSets> sums{};
  std::size_t i = 0;
  for (; i + kSets <= N; i += kSets)
    for (std::size_t k = 0; k < kSets; ++k)
      for (int a = 0; a < 3; ++a) sums[k][a] += gas[i + k].v[a];
  for (; i < N; ++i)
    for (int a = 0; a < 3; ++a) sums[0][a] += gas[i].v[a];
  Vec mean = {0, 0, 0};
  for (int a = 0; a < 3; ++a)
    mean[a] = (sums[0][a] + sums[1][a] + sums[2][a] + sums[3][a]) / static_cast<double>(N);
  return mean;
}

// Adds to the VDF one draw of every molecule's velocity relative to `mean`, its pending noise of
// variance per_step (step - noise_step + offset) drawn for the histogram alone: the draw is a
// sample of the velocity's law at this time, and the molecule keeps its noise pending, so the
// run does not depend on whether a VDF is taken. The bins' scale is sqrt(2 T).
void add_to_vdf(const std::vector<Molecule>& gas, const Vec& mean, double per_step,
                std::int64_t step, double offset, double T, BatchedRng& noise_rng,
                VdfHistogram& vdf) {
  const std::size_t N = gas.size();
  const double to_bin = VdfHistogram::kBins / (2 * VdfHistogram::kCMax * std::sqrt(2.0 * T));
  const double clock = static_cast<double>(step) + offset;
  // One integer histogram per component keeps a run of hits on one bin from waiting on itself.
  std::array<std::array<std::int64_t, VdfHistogram::kBins>, 3> hits{};
  constexpr std::size_t kBatch = 256;
  std::array<double, 3 * kBatch> z{};  // zero where nothing is pending (the kick variants)
  for (std::size_t begin = 0; begin < N; begin += kBatch) {
    const std::size_t end = std::min(N, begin + kBatch);
    if (per_step > 0) noise_rng.normals(z.data(), 3 * (end - begin));
    for (std::size_t i = begin; i < end; ++i) {
      const Molecule& u = gas[i];
      const double width =
          std::sqrt(per_step * std::max(0.0, clock - static_cast<double>(u.noise_step)));
      for (int a = 0; a < 3; ++a) {
        const double w =
            u.v[a] - mean[a] + width * z[3 * (i - begin) + static_cast<std::size_t>(a)];
        const double k = w * to_bin + VdfHistogram::kBins / 2.0;
        if (k >= 0 && k < VdfHistogram::kBins) ++hits[a][static_cast<std::size_t>(k)];
      }
    }
  }
  for (const auto& component : hits)
    for (std::size_t k = 0; k < component.size(); ++k)
      vdf.counts[k] += static_cast<double>(component[k]);
  vdf.counted += 3.0 * static_cast<double>(N);
}

}  // namespace

VelocityMoments take_sample(Gas& gas, std::int64_t step, double per_step, double offset,
                            BatchedRng& noise_rng, Vec& mean, VdfHistogram* vdf) {
  mean = mean_velocity(gas.m);
  const VelocityMoments m = moments_with_pending_noise(gas.m, mean, per_step, step, offset);
  if (vdf) add_to_vdf(gas.m, mean, per_step, step, offset, m.temperature(), noise_rng, *vdf);
  return m;
}

}  // namespace granular::kinetic
