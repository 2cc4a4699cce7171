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

std::vector<CorrelatedMean> correlated_means(const std::vector<std::vector<double>>& series) {
  constexpr double kWindowFactor = 5.0;  // Sokal's c: 4 to 10; on AR(1) series 5 biases least
  if (series.empty()) throw std::invalid_argument("correlated mean: no series");
  std::size_t shortest = series.front().size();
  for (const auto& s : series) shortest = std::min(shortest, s.size());
  if (shortest < 8)
    throw std::invalid_argument("correlated mean: " + std::to_string(shortest) +
                                " samples are too few (at least 8); run longer or sample more "
                                "often");
  std::vector<CorrelatedMean> out(series.size());
  std::vector<std::vector<double>> deviations;
  std::vector<double> variances;  // each series' c(0); zero for a constant one
  for (std::size_t k = 0; k < series.size(); ++k) {
    const std::size_t n = series[k].size();
    for (double x : series[k]) out[k].value += x;
    out[k].value /= static_cast<double>(n);
    std::vector<double> d(n);
    double c0 = 0;
    for (std::size_t i = 0; i < n; ++i) d[i] = series[k][i] - out[k].value, c0 += d[i] * d[i];
    deviations.push_back(std::move(d));
    variances.push_back(c0 / static_cast<double>(n));
  }
  std::size_t varying = 0;
  for (double c0 : variances) varying += c0 > 0;
  if (varying == 0) return out;  // all constant: no error
  // The autocorrelation at each lag, averaged over the series that vary.
  double tau = 0.5;
  bool found = false;
  for (std::size_t lag = 1; lag <= shortest / 4 && !found; ++lag) {
    double rho = 0;
    for (std::size_t k = 0; k < series.size(); ++k) {
      if (variances[k] == 0) continue;
      const std::vector<double>& d = deviations[k];
      double c = 0;
      for (std::size_t i = 0; i + lag < d.size(); ++i) c += d[i] * d[i + lag];
      rho += c / static_cast<double>(d.size() - lag) / variances[k];
    }
    tau += rho / static_cast<double>(varying);
    found = static_cast<double>(lag) >= kWindowFactor * tau;
  }
  // A sum that the noise brought below the uncorrelated value is read as uncorrelated: the
  // error is then never smaller than independent samples would give.
  tau = std::max(tau, 0.5);
  for (std::size_t k = 0; k < series.size(); ++k) {
    out[k].tau = tau, out[k].window_found = found;
    out[k].error = std::sqrt(2.0 * tau * variances[k] / static_cast<double>(series[k].size()));
  }
  return out;
}

CorrelatedMean correlated_mean(const std::vector<double>& series) {
  return correlated_means({series}).front();
}

double correlated_residuals_factor(const std::vector<double>& residuals) {
  if (residuals.size() < 8) return 1.0;
  return std::sqrt(2.0 * correlated_mean(residuals).tau);
}

}  // namespace granular::kinetic
