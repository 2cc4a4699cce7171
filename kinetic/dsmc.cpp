#include "dsmc.hpp"

#include <chrono>
#include <cmath>
#include <memory>
#include <numbers>
#include <stdexcept>
#include <string>

#include "batched_rng.hpp"
#include "binary_collision.hpp"
#include "collision_map.hpp"
#include "dsmc_candidates.hpp"
#include "dsmc_sampling.hpp"

namespace granular::kinetic {
namespace {

void require(bool ok, const std::string& what) {
  if (!ok) throw std::invalid_argument(what);
}

double enskog_dilute(double n, double sigma, double T) {
  return 4.0 * std::sqrt(std::numbers::pi) * n * sigma * sigma * std::sqrt(T);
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
  const auto d = rng.disc();
  const double cp = (d.x * d.x - d.y * d.y) / d.s, sp = 2.0 * d.x * d.y / d.s;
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

// One step's collisions by Bird's no-time-counter selection, chunk by chunk
// (dsmc_candidates.hpp).
StepCollisions collide_chunk(Gas& gas, const CandidateChunk& chunk, std::int64_t step,
                             bool lazy_noise, const InelasticHardSpheres& rule,
                             AcceptanceBound& bound, BatchedRng& rng) {
  return collide_ihs_chunk(gas.m, chunk, step, lazy_noise, gas.widths, rule.e, bound, rng,
                           fastest_candidate_kernel());
}
StepCollisions collide_chunk(Gas& gas, const CandidateChunk& chunk, std::int64_t step,
                             bool lazy_noise, const CollisionMap& map, AcceptanceBound& bound,
                             BatchedRng& rng) {
  StepCollisions out;
  candidate_loop(gas.m, chunk, 0, chunk.count, step, lazy_noise, gas.widths, bound, out,
                 [&](Vec& vi, Vec& vj, const Vec& g, double g2) {
                   return collide(map, vi, vj, g, std::sqrt(g2), rng);
                 });
  return out;
}

struct StepTotals {
  double lost = 0;  // chunk by chunk, in order
  std::int64_t accepted = 0;
};

template <class Rule>
StepTotals collide_candidates(Gas& gas, std::int64_t candidates, std::int64_t step, bool lazy_noise,
                              const Rule& rule, AcceptanceBound& bound, BatchedRng& rng,
                              BatchedRng& noise_rng, CandidateChunk& chunk) {
  StepTotals out;
  for (std::int64_t done = 0; done < candidates;) {
    const auto count =
        static_cast<std::size_t>(std::min<std::int64_t>(CandidateChunk::kSize, candidates - done));
    chunk.draw(count, gas.m.size(), lazy_noise, rng, noise_rng);
    const StepCollisions part = collide_chunk(gas, chunk, step, lazy_noise, rule, bound, rng);
    out.lost += part.lost();
    out.accepted += part.accepted;
    done += static_cast<std::int64_t>(count);
  }
  return out;
}

// The per-step kicks of the variants that are not applied lazily: the MD's uniform kicks, or
// Gaussian kicks rescaled to inject exactly their mean energy; `fraction` of a step's variance.
// `w` is scratch of size N.
void apply_step_kicks(Gas& gas, DsmcKicks kicks, double fraction, BatchedRng& noise_rng,
                      std::vector<Vec>& w) {
  const double N = static_cast<double>(gas.m.size());
  Vec wm = {0, 0, 0};
  for (Vec& k : w)
    for (int a = 0; a < 3; ++a) {
      k[a] = kicks.uniform ? std::sqrt(12.0) * (noise_rng.uniform() - 0.5) : noise_rng.normal();
      wm[a] += k[a];
    }
  double w2 = 0;
  for (Vec& k : w)
    for (int a = 0; a < 3; ++a) k[a] -= wm[a] / N, w2 += k[a] * k[a];
  // Fixed energy: scale the mean-free kicks to their expected sum of squares 3(N-1).
  const double scale = kicks.fixed_energy ? std::sqrt(3.0 * (N - 1.0) / w2) : 1.0;
  const double amplitude = std::sqrt(fraction * gas.widths.per_step) * scale;
  for (std::size_t i = 0; i < gas.m.size(); ++i)
    for (int a = 0; a < 3; ++a) gas.m[i].v[a] += amplitude * w[i][a];
}

void check(const DsmcParams& p) {
  require(p.particles >= 2, "[dsmc] particles = " + std::to_string(p.particles) + ": must be >= 2");
  require(p.density > 0 && p.sigma > 0 && p.temperature > 0,
          "density, sigma and temperature must be > 0");
  require(p.dt > 0 && p.sample_every >= p.dt && p.time > p.burn_in,
          "[dsmc] needs 0 < dt <= sample_every and burn_in < time");
  const bool heated = p.heating != DsmcHeating::kNone;
  require(!heated || p.xi > 0, "white-noise DSMC needs xi > 0 ([heating] xi)");
  require(!p.track_displacements || (heated && !p.kicks.lazy()),
          "displacements need a heated gas with kicks every step (uniform or fixed_energy)");
}

// Homogeneous cooling: rescales the gas to the reference energy (the collision rule is linear in
// velocities, so the scaled state is unchanged; only the clock speeds up) and returns it as the
// tracked energy. The energy is tracked incrementally between rescalings, but each rescaling
// starts from the gas's own energy: scaling by sqrt(E0 / tracked) multiplies any error of the
// tracked energy by E0 / tracked, about 1.1, every time, and over a few hundred rescalings the
// rounding of the running sum had grown into a runaway (T doubled, then NaN, at N = 1e5 after
// 280 mean free times).
// The bound g_max must shrink with the gas: scaled with it alone it would only grow, as
// collisions slow the fastest pairs, and the acceptance would fall without limit. Any
// |v_i - v_j| <= 2 max |v|, so the smaller of that and the scaled bound stays a bound.
double rescale_to(double reference_energy, Gas& gas, AcceptanceBound& bound) {
  double sum2 = 0, v2_max = 0;
  for (const Molecule& u : gas.m) {
    const double v2 = norm2(u.v);
    sum2 += v2, v2_max = std::max(v2_max, v2);
  }
  const double s = std::sqrt(reference_energy / (0.5 * sum2));
  for (Molecule& u : gas.m)
    for (double& c : u.v) c *= s;
  bound.g_max = std::min(bound.g_max * s, 2.0 * s * std::sqrt(v2_max));
  return reference_energy;
}

// Each molecule's displacement since burn-in, the integral of its velocity, for D.
class Displacements {
 public:
  explicit Displacements(std::size_t molecules) : travelled_(molecules) {}
  // The step's velocities, after its collisions and kicks, carry each molecule for dt.
  void advance(const Gas& gas, double dt) {
    for (std::size_t i = 0; i < travelled_.size(); ++i)
      for (int a = 0; a < 3; ++a) travelled_[i][a] += gas.m[i].v[a] * dt;
  }
  double mean_square() const {
    double sum = 0;
    for (const Vec& r : travelled_) sum += norm2(r);
    return sum / static_cast<double>(travelled_.size());
  }

 private:
  std::vector<Vec> travelled_;
};

template <class Rule>
DsmcResult run_loop(const DsmcParams& p, const Rule& rule) {
  check(p);
  const bool heated = p.heating != DsmcHeating::kNone;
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
  BatchedRng vdf_rng(p.seed, Stream::kDsmcVdfDraws);
  Gas gas;
  gas.m.resize(N);
  const double T_start = heated ? Ts : p.temperature;
  for (Molecule& u : gas.m)
    for (double& c : u.v) c = std::sqrt(T_start) * rng.normal();
  Vec mean;
  double energy = 1.5 * static_cast<double>(N) *  // relative to the mean, which is removed
                  take_sample(gas, 0, 0.0, 0.0, vdf_rng, mean, nullptr).temperature();
  const bool lazy_noise = heated && p.kicks.lazy();
  const bool step_kicks = heated && !lazy_noise;
  gas.widths = NoiseWidths(heated ? p.xi * p.xi * dt : 0.0);
  // Samples read the symmetric splitting's state (take_sample): the lazy noise adds half a step
  // in the sample's average; the kicks of the other variants are split in two halves around a
  // sample.
  const double pending_per_step = lazy_noise ? gas.widths.per_step : 0.0;
  const double sample_offset = lazy_noise && p.symmetric_readout ? 0.5 : 0.0;
  const double kicks_before_sample = p.symmetric_readout ? 0.5 : 1.0;
  const double reference_energy = 1.5 * static_cast<double>(N) * p.temperature;

  // The acceptance bound, raised whenever a faster pair appears. A pair faster than the bound
  // collides too rarely until one like it is drawn. Without noise the fast tail relaxes by
  // collisions alone, and a bound of 6 sqrt(2T) (about 8.5 sqrt(T), below the fastest of the
  // N^2/2 pairs) left each seed a tail of its own for hundreds of mean free times: at e = 1 the
  // seed-to-seed spread of a3 was 1.75 times its block error. So the noise-free gas starts from
  // twice the largest speed about the mean, which no pair can exceed. With noise, which renews
  // the tail, 24 seeds show neither that spread nor a bias in a2, a3, a4 against a bound of
  // 14 sqrt(T) (within 1.5 sigma, 1e-4), and the tighter start saves 15% of the candidates.
  auto noise_free_bound = [&] {
    double largest = 0;
    for (const Molecule& u : gas.m)
      largest = std::max(largest, norm2({u.v[0] - mean[0], u.v[1] - mean[1], u.v[2] - mean[2]}));
    return 2.0 * std::sqrt(largest);
  };
  AcceptanceBound bound{p.initial_g_max > 0 ? p.initial_g_max
                        : heated            ? 6.0 * std::sqrt(2.0 * T_start)
                                            : noise_free_bound()};
  double carry = 0;
  const std::int64_t steps = std::llround(p.time / p.dt);
  const std::int64_t burn_steps = std::llround(p.burn_in / p.dt);
  const std::int64_t sample_steps = std::max<std::int64_t>(1, std::llround(p.sample_every / p.dt));
  double lost_after_burn = 0, time_after_burn = 0;
  std::int64_t collisions_after_burn = 0;
  std::vector<double> a2s, a3s, a4s, Ts_samples;
  VdfHistogram vdf;
  std::vector<Vec> kick_scratch(step_kicks ? N : 0);
  Displacements displacements(p.track_displacements ? N : 0);
  const auto chunk = std::make_unique<CandidateChunk>();

  for (std::int64_t step = 1; step <= steps; ++step) {
    // Bird's no-time-counter: candidates = (1/2) N (N-1) pi sigma^2 g_max dt / V, each accepted
    // with probability g/g_max; the fractional part carries over.
    const double expected = 0.5 * N * (N - 1.0) * cross_section * bound.g_max * dt / volume + carry;
    const auto candidates = static_cast<std::int64_t>(expected);
    carry = expected - static_cast<double>(candidates);
    const auto [lost, accepted] =
        collide_candidates(gas, candidates, step, lazy_noise, rule, bound, rng, noise_rng, *chunk);
    out.candidates += candidates;
    out.collisions += accepted;
    energy -= lost;
    if (step > burn_steps)
      lost_after_burn += lost, collisions_after_burn += accepted, time_after_burn += dt;

    const bool sample_now = step % sample_steps == 0;
    if (step_kicks)
      apply_step_kicks(gas, p.kicks, sample_now ? kicks_before_sample : 1.0, noise_rng,
                       kick_scratch);
    if (!heated && energy < 0.9 * reference_energy)
      energy = rescale_to(reference_energy, gas, bound);
    if (sample_now) {
      // The VDF from the first sample after burn-in and every sixteenth after it: such a sample
      // draws three normals per molecule (add_to_vdf), which made one in four cost 8% of a run,
      // and samples a mean free time apart are correlated, so the others would add little to it.
      constexpr std::size_t kVdfEvery = 16;
      const bool with_vdf = step > burn_steps && a2s.size() % kVdfEvery == 0;
      const VelocityMoments m = take_sample(gas, step, pending_per_step, sample_offset, vdf_rng,
                                            mean, with_vdf ? &vdf : nullptr);
      if (step_kicks && kicks_before_sample < 1.0)
        apply_step_kicks(gas, p.kicks, 1.0 - kicks_before_sample, noise_rng, kick_scratch);
      out.max_momentum = std::max(out.max_momentum, std::sqrt(norm2(mean)));
      if (heated) energy = 1.5 * static_cast<double>(N) * m.temperature();
      const SonineCoefficients s = m.sonine();
      const double t = static_cast<double>(step) * dt;
      out.series.push_back({t, m.temperature(), s.a2, s.a3, s.a4});
      if (step > burn_steps)
        a2s.push_back(s.a2), a3s.push_back(s.a3), a4s.push_back(s.a4),
            Ts_samples.push_back(m.temperature());
    }
    if (p.track_displacements && step > burn_steps) {
      displacements.advance(gas, dt);
      if (sample_now) {
        out.msd_t.push_back(static_cast<double>(step - burn_steps) * dt);
        out.msd.push_back(displacements.mean_square());
      }
    }
  }
  out.a2 = block_average(a2s);
  out.a3 = block_average(a3s);
  out.a4 = block_average(a4s);
  out.temperature = block_average(Ts_samples);
  out.g_max = bound.g_max;
  out.g_max_updates = bound.updates;
  const double T = out.temperature.value;
  out.collision_rate =
      2.0 * static_cast<double>(collisions_after_burn) / (static_cast<double>(N) * time_after_burn);
  out.enskog_rate = enskog_dilute(p.density, sigma, T) * (N - 1.0) / N;
  out.energy_loss_rate = lost_after_burn / (static_cast<double>(N) * time_after_burn);
  out.predicted_loss_rate = loss_rate_theory(p, rule, T, out.a2.value, out.enskog_rate);
  constexpr double kWidth = 2 * VdfHistogram::kCMax / VdfHistogram::kBins;
  for (int k = 0; k < VdfHistogram::kBins; ++k) {
    out.vdf_centres.push_back(-VdfHistogram::kCMax + (k + 0.5) * kWidth);
    out.vdf_density.push_back(vdf.counts[static_cast<std::size_t>(k)] / (vdf.counted * kWidth));
  }
  out.vdf_values = vdf.counted;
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

std::uint64_t dsmc_memory_floor(const DsmcParams& p) {
  const auto molecules = static_cast<std::uint64_t>(std::max<std::int64_t>(0, p.particles));
  return molecules * (sizeof(Molecule) + (p.track_displacements ? sizeof(Vec) : 0));
}

DsmcResult run_dsmc(const DsmcParams& p, const CollisionMap& map) {
  return run_loop(p, map);
}

double collide_pair(const InelasticHardSpheres& rule, Vec& vi, Vec& vj, std::uint64_t seed) {
  BatchedRng rng(seed, Stream::kDsmcCollisions);
  const Vec g = {vi[0] - vj[0], vi[1] - vj[1], vi[2] - vj[2]};
  return collide_ihs(rule.e, vi, vj, g, norm2(g), rng.disc());
}

}  // namespace granular::kinetic
