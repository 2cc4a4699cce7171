// Direct simulation Monte Carlo of the Boltzmann equation for a homogeneous gas (THEORY.md,
// section 4): Bird's no-time-counter selection in one cell (exact for a homogeneous gas), a
// pluggable collision rule, and white-noise heating or free cooling. Units: m = 1, the scene's
// lengths; time is reported in the scene's units and steps are set in mean free times.
#pragma once

#include <array>
#include <cstdint>
#include <string>
#include <vector>

#include "estimate.hpp"
#include "sonine.hpp"

namespace granular::kinetic {

enum class DsmcHeating {
  kNone,  // free cooling: velocities rescaled to T = T0 after every step (HCS)
  // Kicks of variance xi^2 dt per component every step, mean removed. Gaussian kicks are applied
  // lazily: a molecule's pending kicks are summed into one Gaussian when it is next drawn as a
  // candidate, and samples average over them (dsmc.cpp). The variants below are applied to
  // every molecule at every step.
  kWhiteNoise,
};

// The variants of the kicks (THEORY.md, section 4): only their variance enters the
// Fokker-Planck limit, which tests/integration/test_dsmc.cpp checks.
struct DsmcKicks {
  bool uniform = false;       // the MD's kicks sqrt(12 xi^2 dt)(u - 1/2), not Gaussian
  bool fixed_energy = false;  // rescaled to inject exactly their mean energy (Montanero-Santos)
  bool lazy() const { return !uniform && !fixed_energy; }
};

struct DsmcParams {
  std::int64_t particles = 100000;
  double density = 0.190986;  // n (phi = 0.1 at sigma = 1)
  double sigma = 1.0;         // hard-sphere diameter
  double restitution = 1.0;   // e
  double xi = 0.0;            // noise strength (ignored for kNone)
  DsmcHeating heating = DsmcHeating::kWhiteNoise;
  DsmcKicks kicks;
  double temperature = 1.0;   // initial T (and the HCS reference)
  double dt = 0.01;           // in mean free times at the predicted steady temperature
  double sample_every = 1.0;  // mean free times
  double time = 400.0;        // mean free times
  double burn_in = 50.0;      // mean free times
  std::uint64_t seed = 1;
  double initial_g_max = 0;  // acceptance bound to start from; 0: 6 sqrt(2 T)
  // Samples read the state of the symmetric splitting, half a step of noise after the step's
  // collisions: the sampled T_s and a2 then have an O(dt^2) step bias. false reads the state at
  // the end of the step, whose bias is O(dt) (for `granular bench dsmc`).
  bool symmetric_readout = true;
  // Each molecule's displacement, the integral of its velocity from the end of burn-in, for the
  // self-diffusion coefficient (DsmcResult::msd). Heated gases only, with kicks applied every
  // step (not lazy): a pending kick is not yet in the velocity that the displacement integrates.
  bool track_displacements = false;
};

struct DsmcResult {
  Estimate a2, a3, a4, temperature;  // steady state: mean over samples after burn-in, block errors
  double mean_free_time = 0;         // 1/omega at the predicted T_s, the step unit
  double collision_rate = 0;         // measured collisions per particle per unit time
  double enskog_rate = 0;            // 4 sqrt(pi) n sigma^2 sqrt(<T>) (N-1)/N (chi = 1)
  double energy_loss_rate = 0;       // measured collisional loss per particle per unit time
  double predicted_loss_rate = 0;    // (3/2) zeta T with zeta = (1-e^2)/3 omega (1 + 3 a2/16)
  double g_max = 0;                  // the acceptance bound at the end
  std::int64_t collisions = 0, candidates = 0, g_max_updates = 0;
  double wall_seconds = 0;
  std::vector<std::array<double, 5>> series;  // t, T, a2, a3, a4 at every sample
  double max_momentum = 0;                    // largest |sum v| / N seen at a sample
  // c_x = v_x / sqrt(2T), pooled over every sixteenth sample after burn-in (vdf_values velocity
  // components in all, three per molecule and sample)
  std::vector<double> vdf_centres, vdf_density;
  double vdf_values = 0;
  // With track_displacements: <|r(t) - r(burn-in)|^2> over the molecules at every sample after
  // burn-in, t counted from the end of burn-in.
  std::vector<double> msd_t, msd;
};

// The steady temperature that first-Sonine theory predicts for the parameters (sets dt).
double predicted_steady_temperature(const DsmcParams& p);

// Inelastic hard spheres: v_i' = v_i - (1+e)/2 (n.g) n, v_j' = v_j + (1+e)/2 (n.g) n.
struct InelasticHardSpheres {
  double e;
};

DsmcResult run_dsmc(const DsmcParams& p, const InelasticHardSpheres& rule);

// The bytes a run of p surely holds: its molecules (32 bytes each) and, where they are tracked,
// their displacements (24 more). `granular dsmc` compares it with what the process may still
// take before it writes anything.
std::uint64_t dsmc_memory_floor(const DsmcParams& p);

// The frictional gas itself: every collision is the exact binary frictional collision, from the
// tabulated map (cross-section pi R2^2, acceptance g / g_max, impact parameter b ~ b db). The
// mean free time and the collision rate then refer to the diameter R2; the predicted loss rate is
// (3/2) k(T) T^{3/2} with the binary k at chi = 1. p.restitution and p.sigma are not used.
class CollisionMap;
DsmcResult run_dsmc(const DsmcParams& p, const CollisionMap& map);

// One binary collision of the rule (exposed for tests): updates vi, vj; returns the energy lost.
double collide_pair(const InelasticHardSpheres& rule, std::array<double, 3>& vi,
                    std::array<double, 3>& vj, std::uint64_t seed);

}  // namespace granular::kinetic
