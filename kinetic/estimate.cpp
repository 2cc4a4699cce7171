#include "estimate.hpp"

#include <algorithm>
#include <cmath>
#include <stdexcept>

namespace granular::kinetic {

Estimate mean_and_error(const std::vector<double>& samples) {
  if (samples.size() < 2) throw std::invalid_argument("an error bar needs at least 2 samples");
  double sum = 0;
  for (double s : samples) sum += s;
  const double n = static_cast<double>(samples.size()), mean = sum / n;
  double var = 0;
  for (double s : samples) var += (s - mean) * (s - mean);
  return {mean, std::sqrt(var / (n - 1) / n)};
}

Estimate mean_over_runs(const std::vector<double>& values, const std::vector<double>& run_errors) {
  if (values.empty() || values.size() != run_errors.size())
    throw std::invalid_argument("mean over runs: " + std::to_string(values.size()) +
                                " values with " + std::to_string(run_errors.size()) +
                                " errors; one error per run is needed");
  double pooled = 0.0;
  for (double e : run_errors) pooled += e * e;
  pooled = std::sqrt(pooled) / static_cast<double>(run_errors.size());
  if (values.size() < 2) return {values.front(), pooled};
  Estimate spread = mean_and_error(values);
  spread.error = std::max(spread.error, pooled);
  return spread;
}

Estimate block_average(const std::vector<double>& series, int blocks) {
  const std::size_t per = series.size() / static_cast<std::size_t>(blocks);
  if (per < 2)
    throw std::invalid_argument("block average: " + std::to_string(series.size()) +
                                " samples are too few for " + std::to_string(blocks) +
                                " blocks of 2; run longer or sample more often");
  std::vector<double> means;
  for (int b = 0; b < blocks; ++b) {
    double sum = 0;
    for (std::size_t i = b * per; i < (b + 1) * per; ++i) sum += series[i];
    means.push_back(sum / static_cast<double>(per));
  }
  return mean_and_error(means);
}

CorrelatedMean correlated_mean(const std::vector<double>& series) {
  constexpr double kWindowFactor = 5.0;  // Sokal's c: 4 to 10; on AR(1) series 5 biases least
  const std::size_t n = series.size();
  if (n < 8)
    throw std::invalid_argument("correlated mean: " + std::to_string(n) +
                                " samples are too few (at least 8); run longer or sample more "
                                "often");
  CorrelatedMean out;
  for (double x : series) out.value += x;
  out.value /= static_cast<double>(n);
  std::vector<double> d(n);
  for (std::size_t i = 0; i < n; ++i) d[i] = series[i] - out.value;
  double c0 = 0;
  for (double x : d) c0 += x * x;
  c0 /= static_cast<double>(n);
  if (c0 == 0) return out;  // constant: no error
  double tau = 0.5;
  out.window_found = false;
  for (std::size_t lag = 1; lag <= n / 4; ++lag) {
    double c = 0;
    for (std::size_t i = 0; i + lag < n; ++i) c += d[i] * d[i + lag];
    tau += c / static_cast<double>(n - lag) / c0;
    if (static_cast<double>(lag) >= kWindowFactor * tau) {
      out.window_found = true;
      break;
    }
  }
  // A sum that the noise brought below the uncorrelated value is read as uncorrelated: the
  // error is then never smaller than independent samples would give.
  out.tau = std::max(tau, 0.5);
  out.error = std::sqrt(2.0 * out.tau * c0 / static_cast<double>(n));
  return out;
}

}  // namespace granular::kinetic
