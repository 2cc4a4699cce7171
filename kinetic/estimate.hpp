// A measured value with its standard error.
#pragma once

#include <vector>

namespace granular::kinetic {

struct Estimate {
  double value = 0, error = 0;
};

// Mean and standard error of independent samples.
Estimate mean_and_error(const std::vector<double>& samples);

// Mean of a correlated time series with the error from `blocks` block averages (the series is cut
// into consecutive blocks; their means are treated as independent, which holds when a block is
// much longer than the correlation time).
Estimate block_average(const std::vector<double>& series, int blocks = 20);

}  // namespace granular::kinetic
