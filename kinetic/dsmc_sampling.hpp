// A DSMC gas's samples (dsmc.cpp): its moments about the mean velocity, averaged over each
// molecule's pending noise, and the velocity distribution's histogram. Internal to the kinetic
// library.
#pragma once

#include <cstdint>
#include <vector>

#include "batched_rng.hpp"
#include "dsmc_candidates.hpp"
#include "sonine.hpp"

namespace granular::kinetic {

// The gas and the widths of its pending noise.
struct Gas {
  std::vector<Molecule> m;
  NoiseWidths widths{0.0};
};

// The VDF of c = v_a / sqrt(2T) per component, pooled over samples: bin k covers
// [-kCMax + k w, -kCMax + (k+1) w) with w = 2 kCMax / kBins.
struct VdfHistogram {
  static constexpr int kBins = 80;
  static constexpr double kCMax = 4.0;
  std::vector<double> counts = std::vector<double>(kBins, 0.0);
  double counted = 0;
};

// A sample: the mean velocity, and the moments relative to it (the noise's mean kick removed,
// exactly).
//
// The white noise pending on a molecule since it was last brought up to date is a Gaussian of
// known variance s per component. It stays pending, and the molecule enters the moments averaged
// over it (noisy_moments): a Rao-Blackwellised sample, unbiased and of smaller variance than one
// draw, with no normals to draw (three per molecule had made the sample a fifth of a run's time).
// It leaves out only the pending noise's share of the mean, a relative O(s / (N T)) ~ 1e-7 in the
// moments.
//
// `offset` (in steps) adds noise still to come: a molecule brought up to date at step k has had
// the noise of step k before its collisions of step k, so a sample at the end of a step sees the
// gas just after its collisions, at the bottom of the sawtooth that the step's heating and
// cooling draw. Half a step more is the state of the symmetric (Strang) splitting
// N(dt/2) C(dt) N(dt/2), whose product over many steps is the same sequence of operations: the
// trajectory is untouched, and the O(dt) bias of the sampled T and a2 becomes O(dt^2)
// (`granular bench dsmc` measures both readouts).
VelocityMoments take_sample(Gas& gas, std::int64_t step, double per_step, double offset,
                            BatchedRng& noise_rng, Vec& mean, VdfHistogram* vdf);

}  // namespace granular::kinetic
