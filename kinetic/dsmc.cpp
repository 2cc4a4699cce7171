#include "dsmc.hpp"

#include <chrono>
#include <cmath>
#include <numbers>
#include <stdexcept>
#include <string>

#include "batched_rng.hpp"
#include "binary_collision.hpp"
#include "collision_map.hpp"

namespace granular::kinetic {
namespace {

using Vec = std::array<double, 3>;

void require(bool ok, const std::string& what) {
  if (!ok) throw std::invalid_argument(what);
}

double enskog_dilute(double n, double sigma, double T) {
  return 4.0 * std::sqrt(std::numbers::pi) * n * sigma * sigma * std::sqrt(T);
}

// The gas: one 32-byte record per molecule (velocity, and the step up to which its noise has
// been applied), so that a candidate touches one cache line per molecule.
struct Molecule {
  Vec v;
  std::int64_t noise_step = 0;
};

struct Gas {
  std::vector<Molecule> m;
  double noise_per_step = 0;    // xi^2 dt: the variance of one step's kick per component
  std::vector<double> kick_sd;  // sqrt(k xi^2 dt) for the common small k: no square root there

  void set_noise(double variance_per_step) {
    noise_per_step = variance_per_step;
    kick_sd.resize(1024);
    for (std::size_t k = 0; k < kick_sd.size(); ++k)
      kick_sd[k] = std::sqrt(noise_per_step * static_cast<double>(k));
  }

  // Applies a molecule's pending noise up to `step`: the sum of (step - last) independent
  // Gaussian kicks is one Gaussian of variance (step - last) xi^2 dt. Collisions and every
  // observable depend on velocity differences only, so the paper's removal of the mean kick
  // (a common shift of all velocities) is implicit: temperatures and moments are measured
  // relative to the mean, which keeps the (N-1)/N heating factor exactly.
  void catch_up(Molecule& a, std::int64_t step, BatchedRng& rng) const {
    const std::int64_t pending = step - a.noise_step;
    if (pending <= 0) return;
    const double s = pending < static_cast<std::int64_t>(kick_sd.size())
                         ? kick_sd[static_cast<std::size_t>(pending)]
                         : std::sqrt(noise_per_step * static_cast<double>(pending));
    for (double& c : a.v) c += s * rng.normal();
    a.noise_step = step;
  }
};

VelocityMoments relative_moments(const std::vector<Molecule>& gas, Vec& mean) {
  mean = {0, 0, 0};
  for (const Molecule& u : gas)
    for (int a = 0; a < 3; ++a) mean[a] += u.v[a];
  for (double& m : mean) m /= static_cast<double>(gas.size());
  VelocityMoments m;
  for (const Molecule& u : gas) {
    const double dx = u.v[0] - mean[0], dy = u.v[1] - mean[1], dz = u.v[2] - mean[2];
    m.add(dx * dx + dy * dy + dz * dz);
  }
  return m;
}

// A point uniform in the unit disc, by rejection from the square (acceptance pi/4); with its
// squared radius. Cheaper than a sine and a cosine.
std::array<double, 3> disc_point(BatchedRng& rng) {
  double x, y, s;
  do {
    x = 2.0 * rng.uniform() - 1.0;
    y = 2.0 * rng.uniform() - 1.0;
    s = x * x + y * y;
  } while (s >= 1.0 || s == 0.0);
  return {x, y, s};
}

// The collision normal n has pdf proportional to n.g on the hemisphere around g: the direction
// of m = g/|g| + u, for u a uniform unit vector, has exactly that (Lambertian) law. m is left
// unnormalised: the impulse (1+e)/2 (n.g) n = (1+e)/2 (m.g) m / |m|^2 needs no square root.
// Returns the kinetic energy lost.
double collide(const InelasticHardSpheres& rule, Vec& vi, Vec& vj, const Vec& g, double gabs,
               BatchedRng& rng) {
  // u by Marsaglia's (1972) map of the unit disc onto the sphere.
  const auto [x, y, s] = disc_point(rng);
  const double r = 2.0 * std::sqrt(1.0 - s);
  const double inv_g = 1.0 / gabs;
  Vec m = {g[0] * inv_g + r * x, g[1] * inv_g + r * y, g[2] * inv_g + 1.0 - 2.0 * s};
  double m2 = m[0] * m[0] + m[1] * m[1] + m[2] * m[2];
  if (m2 < 1e-24) m = {g[0] * inv_g, g[1] * inv_g, g[2] * inv_g}, m2 = 1;  // measure-zero antipode
  const double gm = m[0] * g[0] + m[1] * g[1] + m[2] * g[2];
  const double impulse = 0.5 * (1.0 + rule.e) * gm / m2;
  for (int a = 0; a < 3; ++a) vi[a] -= impulse * m[a], vj[a] += impulse * m[a];
  return 0.25 * (1.0 - rule.e * rule.e) * gm * gm / m2;  // reduced mass 1/2
}

// The frictional grains' true collision from the tabulated map: b with pdf ~ b on [0, R2), a
// uniform azimuth for the impact direction e_b (perpendicular to g), and g' = w (c_par g/w +
// c_perp e_b); the centre-of-mass velocity is untouched, so momentum is conserved exactly.
double collide(const CollisionMap& map, Vec& vi, Vec& vj, const Vec& g, double gabs,
               BatchedRng& rng) {
  const double b = map.pair().R2 * std::sqrt(rng.uniform());
  const Vec u = {g[0] / gabs, g[1] / gabs, g[2] / gabs};
  // An orthonormal pair (e1, e2) perpendicular to u, then e_b at a uniform azimuth.
  const Vec a = std::abs(u[0]) < 0.9 ? Vec{1, 0, 0} : Vec{0, 1, 0};
  Vec e1 = {a[1] * u[2] - a[2] * u[1], a[2] * u[0] - a[0] * u[2], a[0] * u[1] - a[1] * u[0]};
  const double n1 = std::sqrt(e1[0] * e1[0] + e1[1] * e1[1] + e1[2] * e1[2]);
  for (double& c : e1) c /= n1;
  const Vec e2 = {u[1] * e1[2] - u[2] * e1[1], u[2] * e1[0] - u[0] * e1[2],
                  u[0] * e1[1] - u[1] * e1[0]};
  // A uniform azimuth as (cos 2a, sin 2a) of the disc point's angle a: no trigonometry.
  const auto [x, y, s] = disc_point(rng);
  const double cp = (x * x - y * y) / s, sp = 2.0 * x * y / s;
  const auto c = map.exit_fractions(gabs, b);
  Vec g_new;
  for (int k = 0; k < 3; ++k) g_new[k] = gabs * (c[0] * u[k] + c[1] * (cp * e1[k] + sp * e2[k]));
  double lost = 0.25 * gabs * gabs;
  for (int k = 0; k < 3; ++k) {
    const double centre = 0.5 * (vi[k] + vj[k]);
    vi[k] = centre + 0.5 * g_new[k];
    vj[k] = centre - 0.5 * g_new[k];
    lost -= 0.25 * g_new[k] * g_new[k];
  }
  return lost;
}

// What depends on the rule besides the collision itself.
double collision_diameter(const DsmcParams& p, const InelasticHardSpheres&) {
  return p.sigma;
}
double collision_diameter(const DsmcParams&, const CollisionMap& map) {
  return map.pair().R2;
}

double steady_temperature_estimate(const DsmcParams& p, const InelasticHardSpheres&) {
  return predicted_steady_temperature(p);
}
double steady_temperature_estimate(const DsmcParams& p, const CollisionMap& map) {
  if (p.heating == DsmcHeating::kNone) return p.temperature;
  const double k =
      binary_cooling_constant(map.pair(), p.density, 1.0, 1.0);  // k(T) varies ~3%/decade
  return std::pow(p.xi * p.xi * (p.particles - 1.0) / p.particles / k, 2.0 / 3.0);
}

// Predicted collisional energy loss per particle and unit time at temperature T.
double loss_rate_theory(const DsmcParams&, const InelasticHardSpheres& rule, double T, double a2,
                        double rate) {
  return 1.5 * (1 - rule.e * rule.e) / 3.0 * rate * (1 + 3 * a2 / 16) * T;
}
double loss_rate_theory(const DsmcParams& p, const CollisionMap& map, double T, double, double) {
  return 1.5 * binary_cooling_constant(map.pair(), p.density, 1.0, T) *
         std::pow(T, 1.5);  // Maxwellian average
}

}  // namespace

double predicted_steady_temperature(const DsmcParams& p) {
  if (p.heating == DsmcHeating::kNone || p.restitution >= 1.0) return p.temperature;
  // dT/dt = xi^2 (N-1)/N - (1-e^2)/3 omega(T) (1 + 3 a2/16) T with first-Sonine a2.
  const double a2 = a2_first_sonine_white_noise(p.restitution);
  const double k = (1 - p.restitution * p.restitution) / 3.0 *
                   enskog_dilute(p.density, p.sigma, 1.0) * (1 + 3 * a2 / 16);
  const double heating = p.xi * p.xi * (p.particles - 1.0) / p.particles;
  return std::pow(heating / k, 2.0 / 3.0);
}

// One step's collisions by Bird's no-time-counter selection. Candidate pairs are drawn
// kPrefetch ahead of their test and their two records prefetched, which hides the cache misses
// of random access at large N (the pair draws do not depend on the gas, so this changes nothing
// but timing).
struct StepCollisions {
  double lost = 0;
  std::int64_t accepted = 0;
};

template <class Rule>
StepCollisions collide_candidates(Gas& gas, std::int64_t candidates, std::int64_t step,
                                  bool lazy_noise, const Rule& rule, double& g_max,
                                  std::int64_t& g_max_updates, BatchedRng& rng,
                                  BatchedRng& noise_rng) {
  constexpr std::int64_t kPrefetch = 8;
  const std::uint64_t N = gas.m.size();
  std::array<std::array<std::uint32_t, 2>, kPrefetch> ahead;
  auto draw = [&](std::int64_t slot) {
    // Two independent indices from one 64-bit word by multiply-shift (bias < N / 2^32).
    const std::uint64_t bits = rng.bits();
    const auto i = static_cast<std::uint32_t>(((bits >> 32) * N) >> 32);
    auto j = static_cast<std::uint32_t>(((bits & 0xffffffffull) * (N - 1)) >> 32);
    if (j >= i) ++j;
    ahead[static_cast<std::size_t>(slot % kPrefetch)] = {i, j};
    __builtin_prefetch(&gas.m[i], 1);
    __builtin_prefetch(&gas.m[j], 1);
  };
  for (std::int64_t c = 0; c < std::min(kPrefetch, candidates); ++c) draw(c);
  StepCollisions out;
  for (std::int64_t c = 0; c < candidates; ++c) {
    const auto [i, j] = ahead[static_cast<std::size_t>(c % kPrefetch)];
    if (c + kPrefetch < candidates) draw(c + kPrefetch);
    Molecule& a = gas.m[i];
    Molecule& b = gas.m[j];
    if (lazy_noise) gas.catch_up(a, step, noise_rng), gas.catch_up(b, step, noise_rng);
    const Vec g = {a.v[0] - b.v[0], a.v[1] - b.v[1], a.v[2] - b.v[2]};
    // Compared squared, so that a rejected candidate (three in four) takes no square root.
    const double g2 = g[0] * g[0] + g[1] * g[1] + g[2] * g[2];
    if (g2 > g_max * g_max) g_max = std::sqrt(g2), ++g_max_updates;
    const double threshold = rng.uniform() * g_max;
    if (threshold * threshold < g2) {
      out.lost += collide(rule, a.v, b.v, g, std::sqrt(g2), rng);
      ++out.accepted;
    }
  }
  return out;
}

// The per-step kicks of the variants that are not applied lazily: the MD's uniform kicks, or
// Gaussian kicks rescaled to inject exactly their mean energy. `w` is scratch of size N.
void apply_step_kicks(Gas& gas, DsmcHeating heating, BatchedRng& noise_rng, std::vector<Vec>& w) {
  const double N = static_cast<double>(gas.m.size());
  Vec wm = {0, 0, 0};
  for (Vec& k : w)
    for (int a = 0; a < 3; ++a) {
      k[a] = heating == DsmcHeating::kUniformKicks ? std::sqrt(12.0) * (noise_rng.uniform() - 0.5)
                                                   : noise_rng.normal();
      wm[a] += k[a];
    }
  double w2 = 0;
  for (Vec& k : w)
    for (int a = 0; a < 3; ++a) k[a] -= wm[a] / N, w2 += k[a] * k[a];
  // Fixed energy: scale the mean-free kicks to their expected sum of squares 3(N-1).
  const double scale =
      heating == DsmcHeating::kWhiteNoiseFixedEnergy ? std::sqrt(3.0 * (N - 1.0) / w2) : 1.0;
  const double amplitude = std::sqrt(gas.noise_per_step) * scale;
  for (std::size_t i = 0; i < gas.m.size(); ++i)
    for (int a = 0; a < 3; ++a) gas.m[i].v[a] += amplitude * w[i][a];
}

template <class Rule>
DsmcResult run_loop(const DsmcParams& p, const Rule& rule) {
  require(p.particles >= 2, "[dsmc] particles = " + std::to_string(p.particles) + ": must be >= 2");
  require(p.density > 0 && p.sigma > 0 && p.temperature > 0,
          "density, sigma and temperature must be > 0");
  require(p.dt > 0 && p.sample_every >= p.dt && p.time > p.burn_in,
          "[dsmc] needs 0 < dt <= sample_every and burn_in < time");
  const bool heated = p.heating != DsmcHeating::kNone;
  require(!heated || p.xi > 0, "white-noise DSMC needs xi > 0 ([heating] xi)");

  const auto start = std::chrono::steady_clock::now();
  const std::size_t N = static_cast<std::size_t>(p.particles);
  const double Ts = steady_temperature_estimate(p, rule);
  const double sigma = collision_diameter(p, rule);
  DsmcResult out;
  out.mean_free_time = 1.0 / enskog_dilute(p.density, sigma, Ts);
  const double dt = p.dt * out.mean_free_time;
  const double volume = static_cast<double>(N) / p.density;
  const double cross_section = std::numbers::pi * sigma * sigma;

  BatchedRng rng(p.seed, Stream::kDsmcCollisions);
  BatchedRng noise_rng(p.seed, Stream::kDsmcNoise);
  Gas gas;
  gas.m.resize(N);
  const double T_start = heated ? Ts : p.temperature;
  for (Molecule& u : gas.m)
    for (double& c : u.v) c = std::sqrt(T_start) * rng.normal();
  Vec mean;
  double energy = 1.5 * static_cast<double>(N) *
                  relative_moments(gas.m, mean).temperature();  // relative to the mean
  for (Molecule& u : gas.m)
    for (int a = 0; a < 3; ++a) u.v[a] -= mean[a];
  const bool lazy_noise = p.heating == DsmcHeating::kWhiteNoise;
  gas.set_noise(heated ? p.xi * p.xi * dt : 0.0);
  const double reference_energy = 1.5 * static_cast<double>(N) * p.temperature;

  // The acceptance bound, raised whenever a faster pair appears.
  double g_max = p.initial_g_max > 0 ? p.initial_g_max : 6.0 * std::sqrt(2.0 * T_start);
  double carry = 0;
  const std::int64_t steps = std::llround(p.time / p.dt);
  const std::int64_t burn_steps = std::llround(p.burn_in / p.dt);
  const std::int64_t sample_steps = std::max<std::int64_t>(1, std::llround(p.sample_every / p.dt));
  double lost_after_burn = 0, time_after_burn = 0;
  std::int64_t collisions_after_burn = 0;
  std::vector<double> a2s, a3s, a4s, Ts_samples;
  constexpr int kBins = 80;
  constexpr double kCMax = 4.0;
  std::vector<double> counts(kBins, 0.0);
  double counted = 0;
  std::vector<Vec> kicks(lazy_noise || !heated ? 0 : N);

  for (std::int64_t step = 1; step <= steps; ++step) {
    // Bird's no-time-counter: candidates = (1/2) N (N-1) pi sigma^2 g_max dt / V, each accepted
    // with probability g/g_max; the fractional part carries over.
    const double expected = 0.5 * N * (N - 1.0) * cross_section * g_max * dt / volume + carry;
    const auto candidates = static_cast<std::int64_t>(expected);
    carry = expected - static_cast<double>(candidates);
    const auto [lost, accepted] = collide_candidates(gas, candidates, step, lazy_noise, rule, g_max,
                                                     out.g_max_updates, rng, noise_rng);
    out.candidates += candidates;
    out.collisions += accepted;
    energy -= lost;
    if (step > burn_steps)
      lost_after_burn += lost, collisions_after_burn += accepted, time_after_burn += dt;

    if (p.heating == DsmcHeating::kUniformKicks || p.heating == DsmcHeating::kWhiteNoiseFixedEnergy)
      apply_step_kicks(gas, p.heating, noise_rng, kicks);
    if (!heated && energy < 0.9 * reference_energy) {
      // Homogeneous cooling: rescale to T0 (the collision rule is linear in velocities, so the
      // scaled state is unchanged; only the clock speeds up); energy is tracked incrementally.
      // The bound g_max must shrink with the gas: scaled with it alone it would only grow, as
      // collisions slow the fastest pairs, and the acceptance would fall without limit. Any
      // |v_i - v_j| <= 2 max |v|, so the smaller of that and the scaled bound stays a bound.
      const double s = std::sqrt(reference_energy / energy);
      double v2_max = 0;
      for (Molecule& u : gas.m) {
        for (double& c : u.v) c *= s;
        v2_max = std::max(v2_max, u.v[0] * u.v[0] + u.v[1] * u.v[1] + u.v[2] * u.v[2]);
      }
      g_max = std::min(g_max * s, 2.0 * std::sqrt(v2_max));
      energy = reference_energy;
    }
    if (step % sample_steps == 0) {
      if (lazy_noise)
        for (Molecule& u : gas.m) gas.catch_up(u, step, noise_rng);
      const VelocityMoments m = relative_moments(gas.m, mean);
      out.max_momentum = std::max(
          out.max_momentum, std::sqrt(mean[0] * mean[0] + mean[1] * mean[1] + mean[2] * mean[2]));
      for (Molecule& u : gas.m)
        for (int a = 0; a < 3; ++a) u.v[a] -= mean[a];  // the noise's mean kick, removed exactly
      if (heated) energy = 1.5 * static_cast<double>(N) * m.temperature();
      const SonineCoefficients s = m.sonine();
      const double t = static_cast<double>(step) * dt;
      out.series.push_back({t, m.temperature(), s.a2, s.a3, s.a4});
      if (step > burn_steps) {
        a2s.push_back(s.a2), a3s.push_back(s.a3), a4s.push_back(s.a4),
            Ts_samples.push_back(m.temperature());
        const double scale = 1.0 / std::sqrt(2.0 * m.temperature());
        for (const Molecule& u : gas.m)
          for (int a = 0; a < 3; ++a) {
            const double k = std::floor(((u.v[a] - mean[a]) * scale + kCMax) / (2 * kCMax / kBins));
            if (k >= 0 && k < kBins) counts[static_cast<std::size_t>(k)] += 1;
            counted += 1;
          }
      }
    }
  }
  out.a2 = block_average(a2s);
  out.a3 = block_average(a3s);
  out.a4 = block_average(a4s);
  out.temperature = block_average(Ts_samples);
  out.g_max = g_max;
  const double T = out.temperature.value;
  out.collision_rate =
      2.0 * static_cast<double>(collisions_after_burn) / (static_cast<double>(N) * time_after_burn);
  out.enskog_rate = enskog_dilute(p.density, sigma, T) * (N - 1.0) / N;
  out.energy_loss_rate = lost_after_burn / (static_cast<double>(N) * time_after_burn);
  out.predicted_loss_rate = loss_rate_theory(p, rule, T, out.a2.value, out.enskog_rate);
  for (int k = 0; k < kBins; ++k) {
    out.vdf_centres.push_back(-kCMax + (k + 0.5) * 2 * kCMax / kBins);
    out.vdf_density.push_back(counts[static_cast<std::size_t>(k)] / (counted * 2 * kCMax / kBins));
  }
  out.wall_seconds =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  return out;
}

DsmcResult run_dsmc(const DsmcParams& p, const InelasticHardSpheres& rule) {
  require(rule.e >= 0 && rule.e <= 1,
          "restitution e = " + std::to_string(rule.e) + ": must be in [0, 1]");
  require(p.heating == DsmcHeating::kNone || rule.e < 1,
          "white noise with e = 1 has no steady state: T grows without bound");
  return run_loop(p, rule);
}

DsmcResult run_dsmc(const DsmcParams& p, const CollisionMap& map) {
  return run_loop(p, map);
}

double collide_pair(const InelasticHardSpheres& rule, Vec& vi, Vec& vj, std::uint64_t seed) {
  BatchedRng rng(seed, Stream::kDsmcCollisions);
  const Vec g = {vi[0] - vj[0], vi[1] - vj[1], vi[2] - vj[2]};
  return collide(rule, vi, vj, g, std::sqrt(g[0] * g[0] + g[1] * g[1] + g[2] * g[2]), rng);
}

}  // namespace granular::kinetic
