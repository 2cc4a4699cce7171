#include "dsmc.hpp"

#include <chrono>
#include <cmath>
#include <numbers>
#include <stdexcept>
#include <string>

#include "binary_collision.hpp"
#include "collision_map.hpp"
#include "rng.hpp"

namespace granular::kinetic {
namespace {

using Vec = std::array<double, 3>;

void require(bool ok, const std::string& what) {
  if (!ok) throw std::invalid_argument(what);
}

double enskog_dilute(double n, double sigma, double T) {
  return 4.0 * std::sqrt(std::numbers::pi) * n * sigma * sigma * std::sqrt(T);
}

// The gas: velocities plus, for lazily applied Gaussian noise, the step up to which each
// particle's noise has been applied.
struct Gas {
  std::vector<Vec> v;
  std::vector<std::int64_t> noise_step;
  double noise_per_step = 0;  // xi^2 dt: the variance of one step's kick per component

  // Applies particle i's pending noise up to `step`: the sum of (step - last) independent
  // Gaussian kicks is one Gaussian of variance (step - last) xi^2 dt. Collisions and every
  // observable depend on velocity differences only, so the paper's removal of the mean kick
  // (a common shift of all velocities) is implicit: temperatures and moments are measured
  // relative to the mean, which keeps the (N-1)/N heating factor exactly.
  void catch_up(std::size_t i, std::int64_t step, SequentialRng& rng) {
    const std::int64_t pending = step - noise_step[i];
    if (pending <= 0) return;
    const double s = std::sqrt(noise_per_step * static_cast<double>(pending));
    for (double& c : v[i]) c += s * rng.normal();
    noise_step[i] = step;
  }
};

VelocityMoments relative_moments(const std::vector<Vec>& v, Vec& mean) {
  mean = {0, 0, 0};
  for (const Vec& u : v)
    for (int a = 0; a < 3; ++a) mean[a] += u[a];
  for (double& m : mean) m /= static_cast<double>(v.size());
  VelocityMoments m;
  for (const Vec& u : v) {
    const double dx = u[0] - mean[0], dy = u[1] - mean[1], dz = u[2] - mean[2];
    m.add(dx * dx + dy * dy + dz * dz);
  }
  return m;
}

// Collision normal with pdf proportional to n.g on the hemisphere around g: the normalised sum
// of the unit vector along g and a uniform unit vector has exactly that (Lambertian) law.
Vec collision_normal(const Vec& g, double gabs, SequentialRng& rng) {
  const double z = 2.0 * rng.uniform() - 1.0, phi = 2.0 * std::numbers::pi * rng.uniform();
  const double r = std::sqrt(std::max(0.0, 1.0 - z * z));
  Vec n = {g[0] / gabs + r * std::cos(phi), g[1] / gabs + r * std::sin(phi), g[2] / gabs + z};
  const double norm = std::sqrt(n[0] * n[0] + n[1] * n[1] + n[2] * n[2]);
  if (norm < 1e-12) return {g[0] / gabs, g[1] / gabs, g[2] / gabs};  // measure-zero antipode
  for (double& c : n) c /= norm;
  return n;
}

// Returns the kinetic energy lost.
double collide(const InelasticHardSpheres& rule, Vec& vi, Vec& vj, const Vec& g, double gabs,
               SequentialRng& rng) {
  const Vec n = collision_normal(g, gabs, rng);
  const double gn = n[0] * g[0] + n[1] * g[1] + n[2] * g[2];
  const double impulse = 0.5 * (1.0 + rule.e) * gn;
  for (int a = 0; a < 3; ++a) vi[a] -= impulse * n[a], vj[a] += impulse * n[a];
  return 0.25 * (1.0 - rule.e * rule.e) * gn * gn;  // reduced mass 1/2
}

// The frictional grains' true collision from the tabulated map: b with pdf ~ b on [0, R2), a
// uniform azimuth for the impact direction e_b (perpendicular to g), and g' = w (c_par g/w +
// c_perp e_b); the centre-of-mass velocity is untouched, so momentum is conserved exactly.
double collide(const CollisionMap& map, Vec& vi, Vec& vj, const Vec& g, double gabs,
               SequentialRng& rng) {
  const double b = map.pair().R2 * std::sqrt(rng.uniform());
  const Vec u = {g[0] / gabs, g[1] / gabs, g[2] / gabs};
  // An orthonormal pair (e1, e2) perpendicular to u, then e_b at a uniform azimuth.
  const Vec a = std::abs(u[0]) < 0.9 ? Vec{1, 0, 0} : Vec{0, 1, 0};
  Vec e1 = {a[1] * u[2] - a[2] * u[1], a[2] * u[0] - a[0] * u[2], a[0] * u[1] - a[1] * u[0]};
  const double n1 = std::sqrt(e1[0] * e1[0] + e1[1] * e1[1] + e1[2] * e1[2]);
  for (double& c : e1) c /= n1;
  const Vec e2 = {u[1] * e1[2] - u[2] * e1[1], u[2] * e1[0] - u[0] * e1[2],
                  u[0] * e1[1] - u[1] * e1[0]};
  const double phi = 2.0 * std::numbers::pi * rng.uniform(), cp = std::cos(phi), sp = std::sin(phi);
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

  SequentialRng rng(p.seed, Stream::kDsmcCollisions);
  SequentialRng noise_rng(p.seed, Stream::kDsmcNoise);
  Gas gas;
  gas.v.resize(N);
  gas.noise_step.assign(N, 0);
  const double T_start = heated ? Ts : p.temperature;
  for (Vec& u : gas.v)
    for (double& c : u) c = std::sqrt(T_start) * rng.normal();
  Vec mean;
  double energy = 1.5 * static_cast<double>(N) *
                  relative_moments(gas.v, mean).temperature();  // relative to the mean
  for (Vec& u : gas.v)
    for (int a = 0; a < 3; ++a) u[a] -= mean[a];
  const bool lazy_noise = p.heating == DsmcHeating::kWhiteNoise;
  gas.noise_per_step = heated ? p.xi * p.xi * dt : 0.0;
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

  for (std::int64_t step = 1; step <= steps; ++step) {
    // Bird's no-time-counter: candidates = (1/2) N (N-1) pi sigma^2 g_max dt / V, each accepted
    // with probability g/g_max; the fractional part carries over.
    const double expected = 0.5 * N * (N - 1.0) * cross_section * g_max * dt / volume + carry;
    const auto candidates = static_cast<std::int64_t>(expected);
    carry = expected - static_cast<double>(candidates);
    double lost = 0;
    std::int64_t accepted = 0;
    for (std::int64_t c = 0; c < candidates; ++c) {
      const std::uint64_t bits = rng.bits();
      const std::size_t i = ((bits >> 32) * N) >> 32;
      std::size_t j = ((bits & 0xffffffffull) * (N - 1)) >> 32;
      if (j >= i) ++j;
      if (lazy_noise) gas.catch_up(i, step, noise_rng), gas.catch_up(j, step, noise_rng);
      Vec& vi = gas.v[i];
      Vec& vj = gas.v[j];
      const Vec g = {vi[0] - vj[0], vi[1] - vj[1], vi[2] - vj[2]};
      const double gabs = std::sqrt(g[0] * g[0] + g[1] * g[1] + g[2] * g[2]);
      if (gabs > g_max) g_max = gabs, ++out.g_max_updates;
      if (rng.uniform() * g_max < gabs) {
        lost += collide(rule, vi, vj, g, gabs, rng);
        ++accepted;
      }
    }
    out.candidates += candidates;
    out.collisions += accepted;
    energy -= lost;
    if (step > burn_steps)
      lost_after_burn += lost, collisions_after_burn += accepted, time_after_burn += dt;

    if (p.heating == DsmcHeating::kUniformKicks ||
        p.heating == DsmcHeating::kWhiteNoiseFixedEnergy) {
      std::vector<Vec> w(N);
      Vec wm = {0, 0, 0};
      for (Vec& k : w)
        for (int a = 0; a < 3; ++a) {
          k[a] = p.heating == DsmcHeating::kUniformKicks
                     ? std::sqrt(12.0) * (noise_rng.uniform() - 0.5)
                     : noise_rng.normal();
          wm[a] += k[a];
        }
      double w2 = 0;
      for (Vec& k : w)
        for (int a = 0; a < 3; ++a) k[a] -= wm[a] / N, w2 += k[a] * k[a];
      // Fixed energy: scale the mean-free kicks to their expected sum of squares 3(N-1).
      const double scale =
          p.heating == DsmcHeating::kWhiteNoiseFixedEnergy ? std::sqrt(3.0 * (N - 1.0) / w2) : 1.0;
      const double amplitude = std::sqrt(gas.noise_per_step) * scale;
      for (std::size_t i = 0; i < N; ++i)
        for (int a = 0; a < 3; ++a) gas.v[i][a] += amplitude * w[i][a];
    }
    if (!heated && energy < 0.9 * reference_energy) {
      // Homogeneous cooling: rescale to T0 (the collision rule is linear in velocities, so the
      // scaled state is unchanged; only the clock speeds up); energy is tracked incrementally.
      const double s = std::sqrt(reference_energy / energy);
      for (Vec& u : gas.v)
        for (double& c : u) c *= s;
      g_max *= s;
      energy = reference_energy;
    }
    if (step % sample_steps == 0) {
      if (lazy_noise)
        for (std::size_t i = 0; i < N; ++i) gas.catch_up(i, step, noise_rng);
      const VelocityMoments m = relative_moments(gas.v, mean);
      out.max_momentum = std::max(
          out.max_momentum, std::sqrt(mean[0] * mean[0] + mean[1] * mean[1] + mean[2] * mean[2]));
      for (Vec& u : gas.v)
        for (int a = 0; a < 3; ++a) u[a] -= mean[a];  // the noise's mean kick, removed exactly
      if (heated) energy = 1.5 * static_cast<double>(N) * m.temperature();
      const SonineCoefficients s = m.sonine();
      const double t = static_cast<double>(step) * dt;
      out.series.push_back({t, m.temperature(), s.a2, s.a3, s.a4});
      if (step > burn_steps) {
        a2s.push_back(s.a2), a3s.push_back(s.a3), a4s.push_back(s.a4),
            Ts_samples.push_back(m.temperature());
        const double scale = 1.0 / std::sqrt(2.0 * m.temperature());
        for (const Vec& u : gas.v)
          for (int a = 0; a < 3; ++a) {
            const double k = std::floor(((u[a] - mean[a]) * scale + kCMax) / (2 * kCMax / kBins));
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
  SequentialRng rng(seed, Stream::kDsmcCollisions);
  const Vec g = {vi[0] - vj[0], vi[1] - vj[1], vi[2] - vj[2]};
  return collide(rule, vi, vj, g, std::sqrt(g[0] * g[0] + g[1] * g[1] + g[2] * g[2]), rng);
}

}  // namespace granular::kinetic
