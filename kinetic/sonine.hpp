// Sonine coefficients: the estimator from a set of velocities (MD and DSMC share it) and the
// kinetic-theory predictions for inelastic hard spheres heated by white noise.
#pragma once

#include <cstddef>

namespace granular::kinetic {

struct SonineCoefficients {
  double a2 = 0.0, a3 = 0.0, a4 = 0.0;
};

// Running moments of velocities relative to the mean. With c = v / sqrt(2T/m), T = m<v^2>/3, the
// exact identities (THEORY.md, section 2) give
//   a2 = <c^4>/<c^4>_MB - 1, a3 = 1 + 3 a2 - <c^6>/<c^6>_MB, a4 = -1 - 6 a2 + 4 a3 + <c^8>/<c^8>_MB
// with <c^{2k}>_MB = 15/4, 105/8, 945/16 for k = 2, 3, 4.
struct VelocityMoments {
  double n = 0, v2 = 0, v4 = 0, v6 = 0, v8 = 0;  // sums of |v - V|^{2k}

  void add(double speed_squared) {
    const double s2 = speed_squared, s4 = s2 * s2;
    n += 1, v2 += s2, v4 += s4, v6 += s4 * s2, v8 += s4 * s4;
  }
  void merge(const VelocityMoments& o) { n += o.n, v2 += o.v2, v4 += o.v4, v6 += o.v6, v8 += o.v8; }
  double temperature() const { return v2 / (3.0 * n); }
  // Requires n >= 2 and a non-zero temperature; throws std::invalid_argument otherwise.
  SonineCoefficients sonine() const;
};

// E|w + Z|^{2k}, k = 1..4, for Z ~ N(0, s I_3) and w2 = |w|^2: a non-central chi-square's raw
// moments, sum_j C(k, j) w2^(k-j) (2s)^j Gamma(3/2 + k) / Gamma(3/2 + k - j), written out. A
// velocity with pending Gaussian noise enters a sample this way, without the noise being drawn.
struct NoisyMoments {
  double m2, m4, m6, m8;
};
inline NoisyMoments noisy_moments(double w2, double s) {
  const double w4 = w2 * w2, s2 = s * s;
  return {w2 + 3 * s, w4 + 10 * w2 * s + 15 * s2,
          w4 * w2 + 21 * w4 * s + 105 * w2 * s2 + 105 * s2 * s,
          w4 * w4 + 36 * w4 * w2 * s + 378 * w4 * s2 + 1260 * w2 * s2 * s + 945 * s2 * s2};
}

// Standard error of a2 from one uncorrelated snapshot of N Maxwellian velocities (THEORY.md,
// derived): 0.730 / sqrt(N); for a3: 0.676 / sqrt(N).
inline constexpr double kA2SnapshotSigma = 0.730;
inline constexpr double kA3SnapshotSigma = 0.676;
// Same delta-method calculation for a4 (not in THEORY.md; it reproduces the two above exactly).
inline constexpr double kA4SnapshotSigma = 0.637;

// White-noise-heated IHS, d = 3. First Sonine approximation (van Noije & Ernst 1998, Granular
// Matter 1, 57): a2 = 16(1-e)(1-2e^2) / (241 - 177e + 30e^2(1-e)); note the +30.
double a2_first_sonine_white_noise(double e);
// Homogeneous cooling state, same paper: a2 = 16(1-e)(1-2e^2) / (81 - 17e + 30e^2(1-e)).
double a2_first_sonine_cooling(double e);
// Second Sonine approximation, linear in (a2, a3), white noise (THEORY.md, section 4, derived).
SonineCoefficients second_sonine_white_noise(double e);

}  // namespace granular::kinetic
