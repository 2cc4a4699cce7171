#include "diffusion_fit.hpp"

#include <algorithm>
#include <cmath>
#include <stdexcept>

#include <fmt/format.h>

namespace granular::validate {

DiffusionFit diffusion_from_msd(const std::vector<double>& t, const std::vector<double>& msd,
                                double from, std::int64_t particles) {
  if (t.size() != msd.size()) throw std::invalid_argument("msd: t and msd differ in length");
  if (particles < 1)
    throw std::invalid_argument(fmt::format("msd: particles = {}, must be >= 1", particles));
  std::vector<double> x, y;  // the window's rows, in time order (msd.csv's)
  for (std::size_t i = 0; i < t.size(); ++i)
    if (t[i] >= from) x.push_back(t[i]), y.push_back(msd[i]);
  const std::size_t n = x.size();
  if (n < 3)
    throw std::invalid_argument(
        fmt::format("msd: {} rows with t >= {:g}, the diffusion fit needs at least 3", n, from));
  double mean_t = 0, mean_m = 0;
  for (std::size_t i = 0; i < n; ++i) mean_t += x[i] / n, mean_m += y[i] / n;
  double sxx = 0, sxy = 0;
  for (std::size_t i = 0; i < n; ++i)
    sxx += (x[i] - mean_t) * (x[i] - mean_t), sxy += (x[i] - mean_t) * (y[i] - mean_m);
  if (!(sxx > 0)) throw std::invalid_argument("msd: the window's rows share one time");
  // slope = sum_i w_i M_i with w_i = (t_i - mean t) / Sxx, and Var = sum_ij w_i w_j C_ij with
  // C_ij = c_min(i,j), c_k = (2/3) M_k^2 / N: the double sum ordered by the smaller index is
  // sum_k c_k (w_k^2 + 2 w_k sum_{j > k} w_j), one backward pass.
  double variance = 0, later = 0;
  for (std::size_t k = n; k-- > 0;) {
    const double w = (x[k] - mean_t) / sxx;
    const double c = 2.0 / 3.0 * y[k] * y[k] / static_cast<double>(particles);
    variance += c * (w * w + 2.0 * w * later);
    later += w;
  }
  return {sxy / sxx / 6.0, std::sqrt(std::max(variance, 0.0)) / 6.0, static_cast<int>(n)};
}

}  // namespace granular::validate
