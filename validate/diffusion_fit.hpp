// The self-diffusion coefficient from a run's mean-square displacement, with an error that
// knows the displacement rows are not independent.
#pragma once

#include <cstdint>
#include <vector>

namespace granular::validate {

struct DiffusionFit {
  double D = 0, error = 0;  // one standard deviation
  int rows = 0;             // MSD rows in the fit
};

// D = slope / 6 of the least-squares line through the rows (t_i, M_i) with t_i >= from, where
// M(t) = <|r(t) - r(0)|^2> over `particles` particles from one time origin (msd.csv).
//
// The rows share every particle's displacement up to the earlier of them, so they scatter about
// a line far less than the slope is uncertain: the fit's residuals put the slope of ln D against
// ln xi in the quick campaign at +-0.004, while each run's D is uncertain by about 3%. The error
// is instead that of the slope as a linear form sum_i w_i M_i of rows whose covariance is, for
// independent particles whose displacements are Gaussian with independent increments,
//   Cov(M(s), M(t)) = Var|X(s)|^2 / N = (2/3) M(s)^2 / N    (s <= t),
// since X(t) = X(s) + Y with Y independent of X(s) adds nothing to the covariance. A velocity
// that persists for a time tau makes the increments correlated and adds a relative O(tau / s),
// a few per cent for the validator's windows (checked in tests/unit/test_diffusion_fit.cpp).
// Throws std::invalid_argument with fewer than 3 rows in the window or without particles.
DiffusionFit diffusion_from_msd(const std::vector<double>& t, const std::vector<double>& msd,
                                double from, std::int64_t particles);

}  // namespace granular::validate
