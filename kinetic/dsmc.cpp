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

namespace granular::kinetic {
namespace {

void require(bool ok, const std::string& what) {
  if (!ok) throw std::invalid_argument(what);
}

double enskog_dilute(double n, double sigma, double T) {
  return 4.0 * std::sqrt(std::numbers::pi) * n * sigma * sigma * std::sqrt(T);
}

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
                            BatchedRng& noise_rng, Vec& mean, VdfHistogram* vdf) {
  mean = mean_velocity(gas.m);
  const VelocityMoments m = moments_with_pending_noise(gas.m, mean, per_step, step, offset);
  if (vdf) add_to_vdf(gas.m, mean, per_step, step, offset, m.temperature(), noise_rng, *vdf);
  return m;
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
  const auto kernel =
      avx512_candidates_available() ? CandidateKernel::kAvx512 : CandidateKernel::kScalar;
  return collide_ihs_chunk(gas.m, chunk, step, lazy_noise, gas.widths, rule.e, bound, rng, kernel);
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

template <class Rule>
DsmcResult run_loop(const DsmcParams& p, const Rule& rule) {
  require(p.particles >= 2, "[dsmc] particles = " + std::to_string(p.particles) + ": must be >= 2");
  require(p.density > 0 && p.sigma > 0 && p.temperature > 0,
          "density, sigma and temperature must be > 0");
  require(p.dt > 0 && p.sample_every >= p.dt && p.time > p.burn_in,
          "[dsmc] needs 0 < dt <= sample_every and burn_in < time");
  const bool heated = p.heating != DsmcHeating::kNone;
  require(!heated || p.xi > 0, "white-noise DSMC needs xi > 0 ([heating] xi)");
  require(!p.track_displacements || (heated && !p.kicks.lazy()),
          "displacements need a heated gas with kicks every step (uniform or fixed_energy)");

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
  std::vector<Vec> travelled(p.track_displacements ? N : 0);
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
    if (!heated && energy < 0.9 * reference_energy) {
      // Homogeneous cooling: rescale to T0 (the collision rule is linear in velocities, so the
      // scaled state is unchanged; only the clock speeds up). The energy is tracked
      // incrementally between rescalings, but each rescaling starts from the gas's own energy:
      // scaling by sqrt(E0 / tracked) multiplies any error of the tracked energy by
      // E0 / tracked, about 1.1, every time, and over a few hundred rescalings the rounding of
      // the running sum had grown into a runaway (T doubled, then NaN, at N = 1e5 after 280
      // mean free times).
      // The bound g_max must shrink with the gas: scaled with it alone it would only grow, as
      // collisions slow the fastest pairs, and the acceptance would fall without limit. Any
      // |v_i - v_j| <= 2 max |v|, so the smaller of that and the scaled bound stays a bound.
      double sum2 = 0, v2_max = 0;
      for (const Molecule& u : gas.m) {
        const double v2 = norm2(u.v);
        sum2 += v2, v2_max = std::max(v2_max, v2);
      }
      const double s = std::sqrt(reference_energy / (0.5 * sum2));
      for (Molecule& u : gas.m)
        for (double& c : u.v) c *= s;
      bound.g_max = std::min(bound.g_max * s, 2.0 * s * std::sqrt(v2_max));
      energy = reference_energy;
    }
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
    // The step's velocities, after its collisions and kicks, carry each molecule for dt.
    if (p.track_displacements && step > burn_steps) {
      for (std::size_t i = 0; i < N; ++i)
        for (int a = 0; a < 3; ++a) travelled[i][a] += gas.m[i].v[a] * dt;
      if (sample_now) {
        double sum = 0;
        for (const Vec& r : travelled) sum += norm2(r);
        out.msd_t.push_back(static_cast<double>(step - burn_steps) * dt);
        out.msd.push_back(sum / static_cast<double>(N));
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

DsmcResult run_dsmc(const DsmcParams& p, const CollisionMap& map) {
  return run_loop(p, map);
}

double collide_pair(const InelasticHardSpheres& rule, Vec& vi, Vec& vj, std::uint64_t seed) {
  BatchedRng rng(seed, Stream::kDsmcCollisions);
  const Vec g = {vi[0] - vj[0], vi[1] - vj[1], vi[2] - vj[2]};
  return collide_ihs(rule.e, vi, vj, g, norm2(g), rng.disc());
}

}  // namespace granular::kinetic
