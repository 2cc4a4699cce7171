// A measured value with its standard error.
#pragma once

#include <vector>

namespace granular::kinetic {

struct Estimate {
  double value = 0, error = 0;
};

// Mean and standard error of independent samples.
Estimate mean_and_error(const std::vector<double>& samples);

// The mean over independent runs (seeds) of a per-run value, each run with its own error (from
// its blocks or its fit), and the larger of two errors for it: the runs' spread and their own
// errors pooled, sqrt(sum e_i^2) / n. The spread alone is an estimate of n - 1 degrees of
// freedom: with two seeds it came out 4 to 10 times below the runs' block errors in one
// realisation of the quick campaign, and a chi-square test of a constant a2 across xi failed at
// p = 8e-11 while the values agreed within 1.5 of their pooled errors. One run: its own error.
Estimate mean_over_runs(const std::vector<double>& values, const std::vector<double>& run_errors);

// Mean of a correlated time series with the error from `blocks` block averages (the series is cut
// into consecutive blocks; their means are treated as independent, which holds when a block is
// much longer than the correlation time).
Estimate block_average(const std::vector<double>& series, int blocks = 20);

}  // namespace granular::kinetic
