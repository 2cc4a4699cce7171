#include "dry_friction_sde.hpp"

#include <cmath>
#include <stdexcept>
#include <string>

#include "rng.hpp"

namespace granular::kinetic {
namespace {

void require(bool ok, const std::string& what) {
  if (!ok) throw std::invalid_argument(what);
}

// One time step of one walker; v has `dims` components.
template <int kDims>
inline void advance(double* v, double dt, double delta, double sqrt_noise_dt, SdeScheme scheme,
                    SequentialRng& rng) {
  double speed2 = 0;
  for (int a = 0; a < kDims; ++a) speed2 += v[a] * v[a];
  if (scheme == SdeScheme::kEulerMaruyama) {
    const double speed = std::sqrt(speed2);
    const double drag = speed > 0 ? delta * dt / speed : 0.0;  // s(0) = 0
    for (int a = 0; a < kDims; ++a) v[a] += -drag * v[a] + sqrt_noise_dt * rng.normal();
    return;
  }
  speed2 = 0;
  for (int a = 0; a < kDims; ++a) {
    v[a] += sqrt_noise_dt * rng.normal();
    speed2 += v[a] * v[a];
  }
  const double speed = std::sqrt(speed2);
  const double shrink = speed > delta * dt ? 1.0 - delta * dt / speed : 0.0;
  for (int a = 0; a < kDims; ++a) v[a] *= shrink;
}

struct WalkerResult {
  double v2 = 0, speed = 0;              // time averages over the window
  double msd_block = 0, msd_double = 0;  // summed squared displacements per component
  int blocks = 0, doubles = 0;
};

template <int kDims>
WalkerResult run_walker(const DryFrictionSde& m, const SdeRunSpec& run, std::int64_t walker,
                        std::vector<double>& counts) {
  SequentialRng rng(run.seed, Stream::kSdeNoise, static_cast<std::uint64_t>(walker));
  double v[kDims] = {};
  const double sq = std::sqrt(m.noise * run.dt);
  const std::int64_t burn = std::llround(run.burn_in / run.dt),
                     window = std::llround(run.sample_time / run.dt);
  const std::int64_t block = std::max<std::int64_t>(1, std::llround(run.block / run.dt));
  for (std::int64_t s = 0; s < burn; ++s) advance<kDims>(v, run.dt, m.delta, sq, run.scheme, rng);
  WalkerResult r;
  double x[kDims] = {}, x_block[kDims] = {}, x_double[kDims] = {};
  const double width = 2 * run.v_max / run.bins;
  for (std::int64_t s = 1; s <= window; ++s) {
    double old[kDims];
    for (int a = 0; a < kDims; ++a) old[a] = v[a];
    advance<kDims>(v, run.dt, m.delta, sq, run.scheme, rng);
    double v2 = 0;
    for (int a = 0; a < kDims; ++a) {
      x[a] += 0.5 * (old[a] + v[a]) * run.dt;  // trapezoidal position
      v2 += v[a] * v[a];
    }
    r.v2 += v2;
    r.speed += std::sqrt(v2);
    if (s % 8 == 0) {  // the histogram needs no more than every 8th step
      const double k = std::floor((v[0] + run.v_max) / width);
      if (k >= 0 && k < run.bins) counts[static_cast<std::size_t>(k)] += 1;
    }
    if (s % block == 0) {
      for (int a = 0; a < kDims; ++a)
        r.msd_block += (x[a] - x_block[a]) * (x[a] - x_block[a]), x_block[a] = x[a];
      ++r.blocks;
      if (s % (2 * block) == 0) {
        for (int a = 0; a < kDims; ++a)
          r.msd_double += (x[a] - x_double[a]) * (x[a] - x_double[a]), x_double[a] = x[a];
        ++r.doubles;
      }
    }
  }
  r.v2 /= window;
  r.speed /= window;
  return r;
}

}  // namespace

SdeStatistics simulate(const DryFrictionSde& m, const SdeRunSpec& run) {
  require(m.dims == 1 || m.dims == 3, "dims = " + std::to_string(m.dims) + ": must be 1 or 3");
  require(std::isfinite(m.delta) && m.delta > 0,
          "Delta = " + std::to_string(m.delta) + ": must be a finite number > 0");
  require(std::isfinite(m.noise) && m.noise > 0,
          "D = " + std::to_string(m.noise) + ": must be a finite number > 0");
  require(run.walkers >= 2, "walkers = " + std::to_string(run.walkers) + ": must be >= 2");
  require(std::isfinite(run.dt) && run.dt > 0, "dt = " + std::to_string(run.dt) + ": must be > 0");
  require(run.block > run.dt && run.sample_time >= 2 * run.block,
          "sample_time must be at least twice block, and block longer than dt");
  const std::size_t bins = static_cast<std::size_t>(run.bins);
  std::vector<WalkerResult> results(static_cast<std::size_t>(run.walkers));
  std::vector<double> counts(bins, 0.0);
#pragma omp parallel
  {
    std::vector<double> local(bins, 0.0);
#pragma omp for schedule(static)
    for (std::int64_t w = 0; w < run.walkers; ++w)
      results[static_cast<std::size_t>(w)] =
          m.dims == 1 ? run_walker<1>(m, run, w, local) : run_walker<3>(m, run, w, local);
#pragma omp critical
    for (std::size_t k = 0; k < bins; ++k) counts[k] += local[k];  // integer counts: order-free
  }
  std::vector<double> v2, speed, diffusion;
  for (const auto& r : results) {
    v2.push_back(r.v2);
    speed.push_back(r.speed);
    // Per walker: [MSD(2B) - MSD(B)] / (2B) per component; the O(1) offset of the MSD cancels.
    const double msd_b = r.msd_block / (r.blocks * m.dims),
                 msd_2b = r.msd_double / (r.doubles * m.dims);
    diffusion.push_back((msd_2b - msd_b) / (2.0 * run.block));
  }
  SdeStatistics out{mean_and_error(v2), mean_and_error(speed), mean_and_error(diffusion), {}, {}};
  double total = 0;
  for (double c : counts) total += c;
  const double width = 2 * run.v_max / run.bins;
  for (std::size_t k = 0; k < bins; ++k) {
    out.bin_centres.push_back(-run.v_max + (k + 0.5) * width);
    out.density.push_back(total > 0 ? counts[k] / (total * width) : 0.0);
  }
  return out;
}

SdeExact exact(const DryFrictionSde& m) {
  const double D = m.noise, d = m.delta, lambda = 2 * d / D;
  if (m.dims == 1)
    return {D * D / (2 * d * d), D / (2 * d), 5 * D * D * D / (8 * d * d * d * d), lambda, 1};
  // d = 3: P ~ exp(-lambda |v|): <|v|> = 3/lambda, <|v|^2> = 12/lambda^2 = d(d+1) D^2 / (4
  // Delta^2), D_x = (d+1)(2d+3) D^3 / (16 Delta^4) = 9/4 D^3/Delta^4.
  return {3 * D * D / (d * d), 1.5 * D / d, 2.25 * D * D * D / (d * d * d * d), lambda, 3};
}

double SdeExact::density(double vx) const {
  const double a = std::abs(vx);
  if (dims == 1) return 0.5 * lambda * std::exp(-lambda * a);
  // Marginal of (lambda^3 / 8 pi) exp(-lambda |v|) over v_y, v_z.
  return 0.25 * lambda * (1 + lambda * a) * std::exp(-lambda * a);
}

}  // namespace granular::kinetic
