#include "binary_collision.hpp"
#include "gsl_handles.hpp"
#include "solver_failure.hpp"

#include <algorithm>
#include <cmath>
#include <memory>
#include <numbers>
#include <stdexcept>
#include <string>

#include <gsl/gsl_errno.h>
#include <gsl/gsl_integration.h>
#include <gsl/gsl_odeiv2.h>

namespace granular::kinetic {
namespace {

struct Motion {
  FrictionalPair pair;
  double g_eps;  // friction regularisation speed
};

// |(x, y)| for the O(1) lengths and speeds of a collision: std::hypot's guards against overflow
// and underflow made it 37% of a validation's samples (the quick campaign's), and they cannot
// trigger here.
double norm(double x, double y) {
  return std::sqrt(x * x + y * y);
}

// State (x, y, gx, gy): relative position and velocity in the collision plane. The relative
// coordinate accelerates at (F_i - F_j)/m = 2 F_i / m.
int relative_motion(double, const double s[], double ds[], void* params) {
  const auto* m = static_cast<const Motion*>(params);
  const FrictionalPair& p = m->pair;
  const double r = norm(s[0], s[1]);
  ds[0] = s[2];
  ds[1] = s[3];
  if (r >= p.R2) {
    ds[2] = ds[3] = 0;
    return GSL_SUCCESS;
  }
  if (r <= p.R1) return GSL_EBADFUNC;  // unreachable: the repulsion diverges first
  const double d = r - p.R1;
  const double F = 2.0 * p.V0 * (p.R2 - p.R1) * (p.R2 - r) / (d * d * d);
  // Where g passes through 0 (the turning point of a near-head-on collision) the friction
  // direction flips. Below g_eps = 1e-3 w the friction is scaled by g/g_eps, a continuous ramp
  // the error-controlled integrator can step through; the pair spends ~g_eps/|acceleration|
  // ~ 1e-5 time units there, which changes Delta E by ~1e-8 relative.
  const double g = norm(s[2], s[3]);
  const double friction = p.mu * F / std::max(g, m->g_eps);
  ds[2] = 2.0 * (F * s[0] / r - friction * s[2]);
  ds[3] = 2.0 * (F * s[1] / r - friction * s[3]);
  return GSL_SUCCESS;
}

template <class F>
double integrate(F f, double lo, double hi, double rtol) {
  IntegrationWorkspaceHandle w(gsl_integration_workspace_alloc(200));
  gsl_function fn{[](double x, void* p) { return (*static_cast<F*>(p))(x); }, &f};
  double result = 0, error = 0;
  gsl_integration_qags(&fn, lo, hi, 0, rtol, 200, w.get(), &result, &error);
  return result;
}

}  // namespace

CollisionOutcome collide_exactly(const FrictionalPair& pair, double w, double b, double rtol) {
  if (!(w > 0) || !(b >= 0 && b < pair.R2))
    throw std::invalid_argument("binary collision needs w > 0 and 0 <= b < R2; got w = " +
                                std::to_string(w) + ", b = " + std::to_string(b));
  if (!collisions_end(pair.mu))
    throw std::invalid_argument(
        "binary collision needs 0 <= mu < 1 (at mu >= 1 a pair stops "
        "inside the shell and never separates); got mu = " +
        std::to_string(pair.mu));
  report_gsl_errors_as_status();
  Motion motion{pair, 1e-3 * w};
  gsl_odeiv2_system system{relative_motion, nullptr, 4, &motion};
  const double x0 = -std::sqrt(pair.R2 * pair.R2 - b * b);
  double s[4] = {x0, b, w, 0.0};
  // Absolute tolerance rtol * min(1, w): a component that starts at 0 (g_y) would otherwise get a
  // zero error allowance and the step would collapse.
  const double scale = (pair.R2 - pair.R1) / w;  // time to cross the shell's width
  OdeDriverHandle driver(gsl_odeiv2_driver_alloc_y_new(&system, gsl_odeiv2_step_rk8pd, 1e-3 * scale,
                                                       rtol * std::min(1.0, w), rtol));
  gsl_odeiv2_driver_set_nmax(driver.get(), 1'000'000);
  CollisionOutcome out;
  out.closest_approach = pair.R2;
  double t = 0;
  const double dt_out = 0.01 * scale;
  for (int k = 1;; ++k) {
    if (k > 1'000'000) throw SolverFailure("binary collision: no exit after 1e6 output steps");
    if (const int status = gsl_odeiv2_driver_apply(driver.get(), &t, k * dt_out, s);
        status != GSL_SUCCESS)
      throw SolverFailure("binary collision: the integrator failed at w = " + std::to_string(w) +
                          ", b = " + std::to_string(b) + " (GSL status " + std::to_string(status) +
                          ", t = " + std::to_string(t) + ")");
    const double r = norm(s[0], s[1]);
    out.closest_approach = std::min(out.closest_approach, r);
    if (r >= pair.R2 && s[0] * s[2] + s[1] * s[3] > 0) break;  // outside and receding: done
  }
  out.contact_time = t;
  out.exit_gx = s[2], out.exit_gy = s[3];
  out.exit_x = s[0], out.exit_y = s[1];
  const double g2 = s[2] * s[2] + s[3] * s[3];
  out.exit_speed = std::sqrt(g2);
  out.energy_lost = 0.25 * (w * w - g2);
  out.deflection = std::abs(std::atan2(s[3], s[2]));
  return out;
}

namespace {

// integral_0^R2 2 pi b per(collision at (w, b)) db: a cross-section of one collision outcome.
template <class PerCollision>
double over_impacts(const FrictionalPair& pair, double w, double rtol, PerCollision per) {
  return integrate(
      [&](double b) { return 2.0 * std::numbers::pi * b * per(collide_exactly(pair, w, b, 1e-9)); },
      0.0, pair.R2 * (1 - 1e-9), rtol);
}

// integral_0^hi weight(x) e^{-x^2} cross_section(2 sqrt(T) x) dx: a moment over Maxwellian
// relative speeds w = 2 sqrt(T) x (reduced mass 1/2), its tail beyond hi negligible.
template <class Weight, class CrossSection>
double over_relative_speeds(double T, double hi, Weight weight, CrossSection cross_section) {
  return integrate(
      [&](double x) {
        return weight(x) * std::exp(-x * x) * cross_section(2.0 * std::sqrt(T) * x);
      },
      1e-4, hi, 1e-4);
}

}  // namespace

double energy_loss_cross_section(const FrictionalPair& pair, double w, double rtol) {
  return over_impacts(pair, w, rtol, [](const CollisionOutcome& o) { return o.energy_lost; });
}

double binary_cooling_constant(const FrictionalPair& pair, double n, double chi, double T) {
  // Maxwellian relative speeds, reduced mass 1/2: f(w) = 4 pi w^2 (4 pi T)^{-3/2} e^{-w^2/(4T)};
  // with w = 2 sqrt(T) x, <w sigma_E> = (8 sqrt(T)/sqrt(pi)) integral_0^inf x^3 e^{-x^2} sigma_E
  // dx.
  const double flux = over_relative_speeds(
      T, 5.5, [](double x) { return x * x * x; },
      [&](double w) { return energy_loss_cross_section(pair, w, 1e-5); });
  const double mean = 8.0 * std::sqrt(T) / std::sqrt(std::numbers::pi) * flux;
  return n * chi * mean / 3.0 / std::pow(T, 1.5);
}

double momentum_transfer_cross_section(const FrictionalPair& pair, double w, double rtol) {
  return over_impacts(pair, w, rtol,
                      [w](const CollisionOutcome& o) { return 1.0 - o.exit_gx / w; });
}

double binary_self_diffusion(const FrictionalPair& pair, double n, double chi, double T) {
  // mu_r = 1/2: Omega = sqrt(T / pi) integral_0^inf y^5 e^{-y^2} Q(2 y sqrt(T)) dy.
  const double moment = over_relative_speeds(
      T, 6.0, [](double y) { return std::pow(y, 5); },
      [&](double w) { return momentum_transfer_cross_section(pair, w, 1e-5); });
  const double omega = std::sqrt(T / std::numbers::pi) * moment;
  return 3.0 * T / (8.0 * n * chi * omega);
}

double barker_henderson_diameter(const FrictionalPair& pair, double T) {
  if (!(T > 0))
    throw std::invalid_argument("Barker-Henderson diameter needs T > 0; got T = " +
                                std::to_string(T));
  report_gsl_errors_as_status();
  // 1 - e^{-V/T} runs from 1 at R1, where V diverges (exp underflows to 0), to 0 at R2: smooth
  // and bounded, so qags meets a tight tolerance in a few dozen points.
  const double width = pair.R2 - pair.R1;
  return pair.R1 + integrate(
                       [&](double s) {
                         const double q = (width - s) / s;  // s = r - R1
                         return -std::expm1(-pair.V0 * q * q / T);
                       },
                       0.0, width, 1e-12);
}

}  // namespace granular::kinetic
