// Least-squares fits with confidence intervals (GSL), and the curve operations the laws need.
#pragma once

#include <functional>
#include <vector>

namespace granular::validate {

struct LineFit {
  double intercept = 0, slope = 0;
  double slope_error = 0, intercept_error = 0;  // one standard deviation
  double chi2_per_dof = 0;
  int points = 0;
};

// y = a + b x; with `sigma` (one per point) a weighted fit whose covariance is scaled by
// chi2/dof when that exceeds 1 (so that scatter beyond the error bars widens the interval).
LineFit fit_line(const std::vector<double>& x, const std::vector<double>& y,
                 const std::vector<double>& sigma = {});

// Haff's form T(t)/T(0) = (1 + t/t0)^(-alpha), fitted by GSL's trust-region nonlinear least
// squares in log space. Returns {alpha, alpha_error, t0}.
struct HaffFit {
  double alpha = 0, alpha_error = 0, t0 = 0;
};
HaffFit fit_haff(const std::vector<double>& t, const std::vector<double>& T_ratio);

// Mean over the rows with t in [from, to] of each of several runs, with the standard error
// from one integrated autocorrelation time of them all (kinetic::correlated_means): the runs of
// an ensemble differ only in their seeds, so they share it, and a run of a few correlation
// times (the quick campaign's T: 30 time units against about 4) cannot estimate its own. Block
// averages of such a window understated T's error by about half (README, validation). Throws
// std::invalid_argument, naming `what` and the window, where a run has fewer than 8 rows in it.
struct WindowMean {
  double mean = 0, error = 0;
  int samples = 0;  // rows in the window
};
struct TimeSeries {
  const std::vector<double>* t;
  const std::vector<double>* y;
};
std::vector<WindowMean> window_means(const std::vector<TimeSeries>& runs, double from, double to,
                                     const char* what);

// t_s: the time at which beta = -d ln T / d ln t, taken after its peak, falls to `level`.
// Smoothing (documented in the README): T(t) is resampled on 60 log-spaced times per decade by
// averaging the rows in each bin, ln T is smoothed by a centred 9-point moving average, and beta
// is the centred difference of the smoothed ln T against ln t. Returns a negative value if beta
// never falls to `level` after exceeding it.
inline constexpr double kCrossoverLevel = 0.01;
inline constexpr double kLogBinsPerDecade = 60;
// The resolution of a crossover time t_s on those bins, as a standard error: the crossing lies
// anywhere within the bin spacing, t_s (10^(1/60) - 1), so width / sqrt(12).
double crossover_resolution(double t_s);
double crossover_time(const std::vector<double>& t, const std::vector<double>& T,
                      double level = kCrossoverLevel);

// The smoothed log-slope that crossover_time reads: beta_i = -d ln T / d ln t at times t_i
// (signed), on the same log-spaced bins for every curve sampled at the same rows.
struct LogSlopeCurve {
  std::vector<double> t, beta;
};
LogSlopeCurve log_slope_curve(const std::vector<double>& t, const std::vector<double>& T);
// crossover_time from a curve already smoothed.
double crossover_time(const LogSlopeCurve& curve, double level = kCrossoverLevel);

// The standard error of the seed-averaged beta, from its scatter over the seeds' curves, as the
// root mean square over the bins with t in [from, to]. NaN with fewer than two curves.
double log_slope_noise(const std::vector<LogSlopeCurve>& seeds, double from, double to);

// Average of several curves y_k(t) sampled at the same t (seeds of one ensemble).
std::vector<double> average_curves(const std::vector<const std::vector<double>*>& curves);

}  // namespace granular::validate
