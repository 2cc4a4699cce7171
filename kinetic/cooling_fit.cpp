#include "cooling_fit.hpp"

#include <cmath>
#include <stdexcept>

#include <gsl/gsl_fit.h>

#include "estimate.hpp"

namespace granular::kinetic {

CoolingFit fit_cooling_constant(const std::vector<double>& t, const std::vector<double>& T,
                                double min_ratio) {
  if (t.size() != T.size() || t.empty())
    throw std::invalid_argument("cooling fit: t and T must be non-empty and of equal length");
  std::vector<double> x, y;
  for (std::size_t i = 0; i < t.size(); ++i)
    if (t[i] > 0 && T[i] > 0 && T[i] <= T[0] && T[i] >= min_ratio * T[0])
      x.push_back(t[i]), y.push_back(1.0 / std::sqrt(T[i]));
  if (x.size() < 3)
    throw std::invalid_argument("cooling fit: fewer than 3 rows with T/T0 in [" +
                                std::to_string(min_ratio) + ", 1]; is this a free-cooling run?");
  double c0, c1, cov00, cov01, cov11, sumsq;
  gsl_fit_linear(x.data(), 1, y.data(), 1, x.size(), &c0, &c1, &cov00, &cov01, &cov11, &sumsq);
  // GSL's covariance takes the rows for independent; a run's are correlated over T's relaxation
  // time, and the error is widened by the residuals' correlation (estimate.hpp;
  // tests/unit/test_correlated_fits.cpp).
  std::vector<double> residuals(x.size());
  for (std::size_t i = 0; i < x.size(); ++i) residuals[i] = y[i] - (c0 + c1 * x[i]);
  return {2.0 * c1, 2.0 * correlated_residuals_factor(residuals) * std::sqrt(cov11), c0,
          static_cast<int>(x.size())};
}

}  // namespace granular::kinetic
