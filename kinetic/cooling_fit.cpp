#include "cooling_fit.hpp"

#include <cmath>
#include <stdexcept>

#include <gsl/gsl_fit.h>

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
  return {2.0 * c1, 2.0 * std::sqrt(cov11), c0, static_cast<int>(x.size())};
}

}  // namespace granular::kinetic
