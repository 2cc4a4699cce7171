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

// Mean of a correlated time series and its standard error sqrt(2 tau var / n), with tau the
// integrated autocorrelation time in samples, 1/2 + sum of the autocorrelations over lags up to
// Sokal's window, the smallest M with M >= 5 tau(M) (A. D. Sokal, "Monte Carlo methods in
// statistical mechanics: foundations and new algorithms", 1997; each lag's autocovariance
// normalised by its n - t pairs). Blocks not much longer than tau understate the error: 20
// blocks of a series 30 tau long (the heated MD temperature's 120 time units against its
// correlation time of about 4) gave 0.70 of the true standard error on AR(1) series and 0.58 on
// 16 MD seeds; this estimate 0.93 there, and 0.98 at 120 tau (tests/unit/
// test_correlated_mean.cpp).
struct CorrelatedMean {
  double value = 0, error = 0;
  double tau = 0.5;  // integrated autocorrelation time in samples; 1/2 for uncorrelated samples
  // False where no window was found below n/4 lags: the series is too short against its
  // correlation time, and the error (from the sum up to n/4) is a lower bound.
  bool window_found = true;
};
// Needs at least 8 samples; throws std::invalid_argument otherwise.
CorrelatedMean correlated_mean(const std::vector<double>& series);
// Series of one correlation time sampled alike (runs that differ only in what leaves it, as the
// heated temperature's runs at several N or dt): each series' mean and error, from one tau of
// their averaged autocorrelation. A series of 30 correlation times estimates its own tau to
// about 80% (Sokal's sqrt(2 (2M + 1) / n), M = 5 tau); k of them pooled, to 80% / sqrt(k). The
// pooled errors are then steadier but 0.85 of the truth at 30 correlation times (the
// mean-subtracted autocovariances run low by about 2 tau / n per lag), 0.98 at 120.
std::vector<CorrelatedMean> correlated_means(const std::vector<std::vector<double>>& series);

// How many times a least-squares fit's error understates itself when its residuals, which it
// takes for independent, are correlated: sqrt(2 tau), with tau the residuals' integrated
// autocorrelation time in rows (correlated_mean), at least 1. A fit through n rows of noise of
// correlation time tau has about n / (2 tau) independent rows; exact where the fitted curve's
// slope varies little over tau. 1 below 8 residuals, too few to estimate tau.
double correlated_residuals_factor(const std::vector<double>& residuals);

}  // namespace granular::kinetic
