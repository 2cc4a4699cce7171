#include "fits.hpp"

#include "estimate.hpp"
#include "gsl_handles.hpp"

#include <algorithm>
#include <cmath>
#include <memory>
#include <stdexcept>

#include <fmt/format.h>
#include <gsl/gsl_blas.h>
#include <gsl/gsl_fit.h>
#include <gsl/gsl_multifit_nlinear.h>

namespace granular::validate {
namespace {

struct HaffData {
  const std::vector<double>* t;
  const std::vector<double>* T;
};

// Residual ln T_i + alpha ln(1 + t_i/t0), parameters (alpha, ln t0).
int haff_residual(const gsl_vector* p, void* data, gsl_vector* f) {
  const auto* d = static_cast<const HaffData*>(data);
  const double alpha = gsl_vector_get(p, 0), t0 = std::exp(gsl_vector_get(p, 1));
  for (std::size_t i = 0; i < d->t->size(); ++i)
    gsl_vector_set(f, i, std::log((*d->T)[i]) + alpha * std::log1p((*d->t)[i] / t0));
  return GSL_SUCCESS;
}

}  // namespace

LineFit fit_line(const std::vector<double>& x, const std::vector<double>& y,
                 const std::vector<double>& sigma) {
  const std::size_t n = x.size();
  if (n < 2 || y.size() != n) throw std::invalid_argument("line fit needs at least 2 points");
  double c0, c1, cov00, cov01, cov11, chisq;
  if (sigma.empty()) {
    gsl_fit_linear(x.data(), 1, y.data(), 1, n, &c0, &c1, &cov00, &cov01, &cov11, &chisq);
  } else {
    std::vector<double> w(n);
    for (std::size_t i = 0; i < n; ++i) w[i] = 1.0 / (sigma[i] * sigma[i]);
    gsl_fit_wlinear(x.data(), 1, w.data(), 1, y.data(), 1, n, &c0, &c1, &cov00, &cov01, &cov11,
                    &chisq);
    const double per_dof = n > 2 ? chisq / (n - 2) : 0.0;
    if (per_dof > 1) cov00 *= per_dof, cov11 *= per_dof;
  }
  return {c0,
          c1,
          std::sqrt(cov11),
          std::sqrt(cov00),
          n > 2 ? chisq / (n - 2) : 0.0,
          static_cast<int>(n)};
}

HaffFit fit_haff(const std::vector<double>& t, const std::vector<double>& T_ratio) {
  const std::size_t n = t.size();
  if (n < 4) throw std::invalid_argument("Haff fit needs at least 4 points");
  HaffData data{&t, &T_ratio};
  gsl_multifit_nlinear_parameters params = gsl_multifit_nlinear_default_parameters();
  kinetic::NonlinearFitHandle w(
      gsl_multifit_nlinear_alloc(gsl_multifit_nlinear_trust, &params, n, 2));
  gsl_multifit_nlinear_fdf fdf{};
  fdf.f = haff_residual;
  fdf.n = n;
  fdf.p = 2;
  fdf.params = &data;
  // Start from alpha = 2 and the t0 that matches the midpoint.
  const std::size_t mid = n / 2;
  const double guess_t0 = t[mid] / std::max(1e-6, std::pow(T_ratio[mid], -0.5) - 1.0);
  double start[2] = {2.0, std::log(std::max(guess_t0, 1e-6))};
  gsl_vector_view x0 = gsl_vector_view_array(start, 2);
  gsl_multifit_nlinear_init(&x0.vector, &fdf, w.get());
  int info = 0;
  gsl_multifit_nlinear_driver(500, 1e-12, 1e-12, 1e-12, nullptr, nullptr, &info, w.get());
  kinetic::MatrixHandle covar(gsl_matrix_alloc(2, 2));
  gsl_multifit_nlinear_covar(gsl_multifit_nlinear_jac(w.get()), 0.0, covar.get());
  double chi = 0;
  gsl_blas_ddot(gsl_multifit_nlinear_residual(w.get()), gsl_multifit_nlinear_residual(w.get()),
                &chi);
  const double s2 = chi / static_cast<double>(n - 2);
  const gsl_vector* p = gsl_multifit_nlinear_position(w.get());
  // The rows of one run are correlated (T relaxes over a collision time, tens of rows): the
  // covariance above, which takes them for independent, is widened by the residuals' own
  // correlation (tests/unit/test_correlated_fits.cpp).
  const gsl_vector* r = gsl_multifit_nlinear_residual(w.get());
  std::vector<double> residuals(n);
  for (std::size_t i = 0; i < n; ++i) residuals[i] = gsl_vector_get(r, i);
  const double widen = kinetic::correlated_residuals_factor(residuals);
  return {gsl_vector_get(p, 0), widen * std::sqrt(gsl_matrix_get(covar.get(), 0, 0) * s2),
          std::exp(gsl_vector_get(p, 1))};
}

std::vector<WindowMean> window_means(const std::vector<TimeSeries>& runs, double from, double to,
                                     const char* what) {
  std::vector<std::vector<double>> windows;
  for (const TimeSeries& r : runs) {
    std::vector<double> v;
    for (std::size_t i = 0; i < r.t->size(); ++i)
      if ((*r.t)[i] >= from && (*r.t)[i] <= to) v.push_back((*r.y)[i]);
    if (v.size() < 8)
      throw std::invalid_argument(fmt::format(
          "validate: {} has {} rows with t in [{:g}, {:g}]; its error needs at least 8: write "
          "it more often or run longer",
          what, v.size(), from, to));
    windows.push_back(std::move(v));
  }
  const auto means = kinetic::correlated_means(windows);
  std::vector<WindowMean> out;
  for (std::size_t k = 0; k < means.size(); ++k)
    out.push_back({means[k].value, means[k].error, static_cast<int>(windows[k].size())});
  return out;
}

LogSlopeCurve log_slope_curve(const std::vector<double>& t, const std::vector<double>& T) {
  LogSlopeCurve out;
  std::vector<double> lt, lT;
  double t_min = 0;
  for (double x : t)
    if (x > 0) {
      t_min = x;
      break;
    }
  if (t_min <= 0) return out;
  const double per_decade = kLogBinsPerDecade;
  // Log-spaced bins; average the rows in each.
  for (double lo = std::log10(t_min); lo < std::log10(t.back()); lo += 1.0 / per_decade) {
    const double a = std::pow(10.0, lo), b = std::pow(10.0, lo + 1.0 / per_decade);
    double sum_t = 0, sum_T = 0;
    int count = 0;
    for (std::size_t i = 0; i < t.size(); ++i)
      if (t[i] >= a && t[i] < b && T[i] > 0)
        sum_t += std::log(t[i]), sum_T += std::log(T[i]), ++count;
    if (count > 0) lt.push_back(sum_t / count), lT.push_back(sum_T / count);
  }
  const int half = 4;  // 9-point moving average
  if (lt.size() < 2 * half + 3) return out;
  std::vector<double> smooth(lT.size());
  for (std::size_t i = 0; i < lT.size(); ++i) {
    double s = 0;
    int c = 0;
    for (int k = -half; k <= half; ++k) {
      const long j = static_cast<long>(i) + k;
      if (j >= 0 && j < static_cast<long>(lT.size())) s += lT[j], ++c;
    }
    smooth[i] = s / c;
  }
  for (std::size_t i = 1; i + 1 < smooth.size(); ++i) {
    out.t.push_back(std::exp(lt[i]));
    out.beta.push_back(-(smooth[i + 1] - smooth[i - 1]) / (lt[i + 1] - lt[i - 1]));
  }
  return out;
}

double crossover_resolution(double t_s) {
  return t_s * (std::pow(10.0, 1.0 / kLogBinsPerDecade) - 1.0) / std::sqrt(12.0);
}

double crossover_time(const std::vector<double>& t, const std::vector<double>& T, double level) {
  return crossover_time(log_slope_curve(t, T), level);
}

double crossover_time(const LogSlopeCurve& c, double level) {
  double peak = 0;
  for (std::size_t i = 0; i < c.t.size(); ++i) {
    const double beta = std::abs(c.beta[i]);
    peak = std::max(peak, beta);
    if (peak > level && beta < level) return c.t[i];
  }
  return -1;
}

double log_slope_noise(const std::vector<LogSlopeCurve>& seeds, double from, double to) {
  if (seeds.size() < 2) return NAN;
  std::size_t bins = seeds.front().t.size();
  for (const LogSlopeCurve& c : seeds) bins = std::min(bins, c.t.size());
  const double n = static_cast<double>(seeds.size());
  double sum = 0;
  int used = 0;
  for (std::size_t i = 0; i < bins; ++i) {
    const double ti = seeds.front().t[i];
    if (ti < from || ti > to) continue;
    double mean = 0, var = 0;
    for (const LogSlopeCurve& c : seeds) mean += c.beta[i] / n;
    for (const LogSlopeCurve& c : seeds) var += (c.beta[i] - mean) * (c.beta[i] - mean);
    sum += var / (n - 1) / n, ++used;
  }
  return used == 0 ? NAN : std::sqrt(sum / used);
}

std::vector<double> average_curves(const std::vector<const std::vector<double>*>& curves) {
  std::size_t n = curves.front()->size();
  for (const auto* c : curves) n = std::min(n, c->size());
  std::vector<double> mean(n, 0.0);
  for (const auto* c : curves)
    for (std::size_t i = 0; i < n; ++i) mean[i] += (*c)[i] / curves.size();
  return mean;
}

}  // namespace granular::validate
