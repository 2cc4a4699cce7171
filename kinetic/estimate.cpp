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

}  // namespace granular::kinetic
