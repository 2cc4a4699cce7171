// One grain with dry (Coulomb) friction and white noise (THEORY.md, section 5):
//   dv = -Delta s(v) dt + sqrt(D) dW,  <dW^2> = dt,
// with s = sign(v) in 1D, or the vector friction s = v/|v| in 3D (not the componentwise
// sign(v_i), which is a different model). Ensembles of independent walkers, each on its own
// Philox lane, so results do not depend on threads.
#pragma once

#include <cstdint>
#include <vector>

#include "estimate.hpp"

namespace granular::kinetic {

struct DryFrictionSde {
  int dims = 1;        // 1: s = sign(v); 3: s = v/|v|
  double delta = 1.0;  // friction deceleration Delta > 0
  double noise = 1.0;  // noise strength D > 0
};

enum class SdeScheme {
  // v += -Delta s(v) dt + sqrt(D dt) xi. Strong order 1/2; the kink of s at v = 0 costs an
  // O(sqrt dt) bias in stationary moments.
  kEulerMaruyama,
  // Noise step, then the friction step solved exactly as the implicit (proximal) update of the
  // monotone friction operator: |v| -> max(|v| - Delta dt, 0) along v. No overshoot through
  // v = 0, so grains can stick; the bias at the kink is smaller (bench: granular bench sde).
  kProximalSplitting,
};

struct SdeRunSpec {
  std::int64_t walkers = 10000;
  double dt = 1e-3;
  double burn_in = 10.0;      // discarded start (times D/Delta^2)
  double sample_time = 50.0;  // averaging window after the burn-in
  double block = 5.0;         // MSD block B for the diffusion constant (>> D/Delta^2)
  std::uint64_t seed = 1;
  SdeScheme scheme = SdeScheme::kProximalSplitting;
  int bins = 80;
  double v_max = 8.0;  // histogram of v_x over [-v_max, v_max]
};

struct SdeStatistics {
  Estimate mean_v2;     // <|v|^2>
  Estimate mean_speed;  // <|v|>
  Estimate diffusion;   // D_x per component, from [MSD(2B) - MSD(B)] / (2 B) per component
  std::vector<double> bin_centres, density;  // stationary density of v_x
};

// Throws std::invalid_argument naming the field for dims not 1 or 3, Delta <= 0, D <= 0, etc.
SdeStatistics simulate(const DryFrictionSde& model, const SdeRunSpec& run);

struct SdeExact {
  double mean_v2, mean_speed, diffusion;
  double density(double vx) const;  // marginal pdf of v_x
  double lambda;                    // 2 Delta / D
  int dims;
};
SdeExact exact(const DryFrictionSde& model);

}  // namespace granular::kinetic
