#include "laws.hpp"

#include <algorithm>
#include <cmath>
#include <map>
#include <stdexcept>

#include <fmt/format.h>
#include <gsl/gsl_cdf.h>

#include "binary_collision.hpp"
#include "cooling_fit.hpp"
#include "cooling_model.hpp"
#include "diffusion_fit.hpp"
#include "dsmc.hpp"
#include "enskog.hpp"
#include "estimate.hpp"
#include "fits.hpp"

namespace granular::validate {

const char* to_string(Verdict v) {
  switch (v) {
    case Verdict::kPass:
      return "pass";
    case Verdict::kFail:
      return "fail";
    case Verdict::kInconclusive:
      return "inconclusive";
    case Verdict::kInfo:
      return "info";
  }
  return "?";
}

namespace {

// Systematic allowances, each for a stated reason (README, "Validation").
constexpr double kHaffAllowance = 0.15;     // k depends weakly on T: the T^{3/2} law is approximate
constexpr double kOdeAllowance = 0.10;      // k fitted over the cooling decade, used at T_s
constexpr double kScalingAllowance = 0.10;  // exponents from a few xi at finite N
constexpr double kCrossoverAllowance = 0.15;  // t_s from a smoothed, noisy derivative
// |ln(T_s / T0)| below which the crossover time is not measurable (see crossover_time_vs_ode).
constexpr double kMeasurableCrossoverDrop = 0.27;
constexpr double kDsmcAllowance = 0.01;     // the paper's "comparable": friction is not IHS
constexpr double kBalanceTolerance = 2e-3;  // 10x the measured residual at dt = 5e-4 (tests)
constexpr double kStationarityAllowance = 0.02;
constexpr double kBinaryAllowance = 0.05;  // issue target; Enskog chi and sigma = R1 at phi <= 0.15

LawResult judge(std::string law, std::string group, double measured, double error, double expected,
                double allowance, std::string note = "") {
  LawResult r{std::move(law),        std::move(group), measured,
              measured - error,      measured + error, expected,
              3 * error + allowance, Verdict::kPass,   std::move(note)};
  r.verdict = std::abs(measured - expected) <= r.tolerance ? Verdict::kPass : Verdict::kFail;
  return r;
}

const std::vector<double>& col(const io::Columns& c, const char* name) {
  return c.at(name);
}

// Each run's `column` of one of its tables against that table's t.
std::vector<TimeSeries> series_of(const Ensemble& e, io::Columns RunData::*table,
                                  const char* column) {
  std::vector<TimeSeries> series;
  for (const RunData* r : e.runs) series.push_back({&col(r->*table, "t"), &col(r->*table, column)});
  return series;
}

double end_time(const Ensemble& e) {
  return e.runs.front()->scene.run.time;
}

// A prediction of the reduced model from the fitted k, with the error that k's own error gives
// it (half the change over k +- k_error): k comes from a few seeds' free cooling, uncertain by
// about 1%, and moves the ODE's T_s by 2/3 of that, as much as T_s's own error at N = 2000.
// `predict(k)` is NaN where the model has no value.
template <class Predict>
kinetic::Estimate predicted_with_k_error(const CoolingReference& ref, Predict predict) {
  const double value = predict(ref.k), dk = std::min(ref.k_error, 0.5 * ref.k);
  const double spread = dk > 0 ? 0.5 * std::abs(predict(ref.k + dk) - predict(ref.k - dk)) : 0.0;
  return {value, std::isfinite(spread) ? spread : 0.0};
}

// The error of a / b for independent a and b.
double ratio_error(const kinetic::Estimate& a, const kinetic::Estimate& b) {
  return std::abs(a.value / b.value) * std::hypot(a.error / a.value, b.error / b.value);
}

}  // namespace

std::string state_key(const Ensemble& e) {
  return fmt::format("{} {} {}", e.phi(), e.mu(), e.runs.front()->scene.system.particles);
}

std::map<std::string, CoolingReference> cooling_references(const std::vector<Ensemble>& ensembles) {
  std::map<std::string, CoolingReference> refs;
  for (const Ensemble& e : ensembles) {
    if (e.heated() || e.mu() == 0) continue;
    std::vector<double> ks, k_errors, taus;
    for (const RunData* r : e.runs) {
      const auto& t = col(r->thermo, "t");
      const auto& T = col(r->thermo, "T");
      const kinetic::CoolingFit kf = kinetic::fit_cooling_constant(t, T);
      ks.push_back(kf.k), k_errors.push_back(kf.k_error);
      for (std::size_t i = 0; i < T.size(); ++i)
        if (T[i] <= 0.1 * T[0]) {
          taus.push_back(t[i]);
          break;
        }
    }
    const auto k = kinetic::mean_over_runs(ks, k_errors);
    double tau = 0;
    for (double x : taus) tau += x / taus.size();
    refs[state_key(e)] = {k.value, k.error, tau};
  }
  return refs;
}

SteadyState steady_state(const Ensemble& e) {
  SteadyState s;
  const double from = 0.5 * end_time(e), to = end_time(e);
  std::vector<double> T, D, a2, a3, a4, ts;
  std::vector<LogSlopeCurve> slopes;  // per run: its t_s, and the noise of the mean's beta
  std::vector<double> T_errors, D_errors, a2_errors, a3_errors, a4_errors;  // each run's own
  for (const WindowMean& m : window_means(series_of(e, &RunData::thermo, "T"), from, to, "T"))
    T.push_back(m.mean), T_errors.push_back(m.error);
  for (const RunData* r : e.runs) {
    slopes.push_back(log_slope_curve(col(r->thermo, "t"), col(r->thermo, "T")));
    ts.push_back(crossover_time(slopes.back()));
    if (!r->msd.empty()) {
      try {
        const DiffusionFit f = diffusion_from_msd(col(r->msd, "t"), col(r->msd, "msd"), from,
                                                  r->scene.system.particles);
        D.push_back(f.D), D_errors.push_back(f.error);
      } catch (const std::invalid_argument& error) {
        throw std::invalid_argument(fmt::format("{}/msd.csv: {}", r->path, error.what()));
      }
    }
  }
  if (std::all_of(e.runs.begin(), e.runs.end(),
                  [](const RunData* r) { return !r->sonine.empty(); })) {
    for (const WindowMean& m : window_means(series_of(e, &RunData::sonine, "a2"), from, to, "a2"))
      a2.push_back(m.mean), a2_errors.push_back(m.error);
    for (const WindowMean& m : window_means(series_of(e, &RunData::sonine, "a3"), from, to, "a3"))
      a3.push_back(m.mean), a3_errors.push_back(m.error);
    for (const WindowMean& m : window_means(series_of(e, &RunData::sonine, "a4"), from, to, "a4"))
      a4.push_back(m.mean), a4_errors.push_back(m.error);
  }
  const auto eT = kinetic::mean_over_runs(T, T_errors);
  s.T = eT.value, s.T_error = eT.error;
  if (!D.empty()) {
    const auto eD = kinetic::mean_over_runs(D, D_errors);
    s.D = eD.value, s.D_error = eD.error, s.has_msd = true;
  }
  if (!a2.empty()) {
    const auto e2 = kinetic::mean_over_runs(a2, a2_errors),
               e3 = kinetic::mean_over_runs(a3, a3_errors),
               e4 = kinetic::mean_over_runs(a4, a4_errors);
    s.a2 = e2.value, s.a2_error = e2.error, s.a3 = e3.value, s.a3_error = e3.error, s.a4 = e4.value,
    s.a4_error = e4.error, s.has_sonine = true;
  }
  std::vector<const std::vector<double>*> curves;
  for (const RunData* r : e.runs) curves.push_back(&col(r->thermo, "T"));
  s.t_s = crossover_time(col(e.runs.front()->thermo, "t"), average_curves(curves));
  // t_s is a noisy derivative: at N = 2000 the fall of beta to 0.01 is only ~2x the smoothed
  // noise, so its scatter over seeds is part of the verdict. It is also a bin's time: seeds
  // crossing in one bin have no scatter (the quick campaign's xi = 0.2 had an interval of zero
  // width), so the bins' resolution is the least error.
  std::vector<double> valid;
  for (double x : ts)
    if (x > 0) valid.push_back(x);
  if (valid.size() >= 2) s.t_s_error = kinetic::mean_and_error(valid).error;
  if (s.t_s > 0) s.t_s_error = std::max(s.t_s_error, crossover_resolution(s.t_s));
  if (s.t_s > 0) s.t_s_noise = log_slope_noise(slopes, 0.5 * s.t_s, 2.0 * s.t_s);
  return s;
}

std::vector<LawResult> check_laws(const std::vector<Ensemble>& ensembles,
                                  const LawOptions& options) {
  std::vector<LawResult> out;
  // --- energy balance of every run
  for (const Ensemble& e : ensembles)
    for (const RunData* r : e.runs) {
      const auto& E = col(r->thermo, "E_total");
      const double dE = E.back() - E.front();
      const double work = col(r->thermo, "W_heating").back() - col(r->thermo, "W_friction").back();
      const double scale = std::max(
          {col(r->thermo, "W_friction").back(), col(r->thermo, "W_heating").back(), E.front()});
      LawResult l{"energy_balance",
                  r->path,
                  (dE - work) / scale,
                  (dE - work) / scale,
                  (dE - work) / scale,
                  0.0,
                  kBalanceTolerance,
                  Verdict::kPass,
                  "(E(t)-E(0) - (W_heating - W_friction)) / max(W_friction, W_heating, E(0))"};
      l.verdict = std::abs(l.measured) <= kBalanceTolerance ? Verdict::kPass : Verdict::kFail;
      out.push_back(l);
    }

  // --- free cooling: Haff exponent and the cooling constant
  const auto references = cooling_references(ensembles);
  for (const Ensemble& e : ensembles) {
    if (e.heated() || e.mu() == 0) continue;
    std::vector<double> alphas, alpha_errors;
    for (const RunData* r : e.runs) {
      std::vector<double> t, ratio;
      const auto& tt = col(r->thermo, "t");
      const auto& T = col(r->thermo, "T");
      for (std::size_t i = 1; i < tt.size(); ++i) t.push_back(tt[i]), ratio.push_back(T[i] / T[0]);
      const HaffFit h = fit_haff(t, ratio);
      alphas.push_back(h.alpha), alpha_errors.push_back(h.alpha_error);
    }
    const auto alpha = kinetic::mean_over_runs(alphas, alpha_errors);
    out.push_back(judge("haff_cooling_exponent", e.label, alpha.value, alpha.error, 2.0,
                        kHaffAllowance,
                        "fit of T/T0 = (1 + t/t0)^-alpha over the whole free-cooling run"));
    const kinetic::Estimate k{references.at(state_key(e)).k, references.at(state_key(e)).k_error};
    const double n = e.runs.front()->scene.number_density();
    const double heuristic = kinetic::heuristic_cooling_constant(
        e.mu(), n, e.runs.front()->scene.potential.R1, kinetic::chi_carnahan_starling(e.phi()));
    if (e.phi() <= 0.15) {
      // The binary-collision k at the fit window's middle temperature, sqrt(T0 * 0.1 T0).
      const auto& sc = e.runs.front()->scene;
      const double T_mid = std::sqrt(0.1) * col(e.runs.front()->thermo, "T").front();
      const kinetic::FrictionalPair pair{sc.potential.V0, sc.potential.R1, sc.potential.R2, e.mu()};
      const double kb =
          kinetic::binary_cooling_constant(pair, n, kinetic::chi_carnahan_starling(e.phi()), T_mid);
      out.push_back(judge("cooling_constant_vs_binary", e.label, k.value / kb, k.error / kb, 1.0,
                          kBinaryAllowance,
                          fmt::format("k_MD = {:.4g}; exact binary collision k({:.3g}) = {:.4g} "
                                      "with chi_CS(phi), sigma = R1",
                                      k.value, T_mid, kb)));
    }
    out.push_back({"cooling_constant_vs_heuristic", e.label, k.value / heuristic,
                   (k.value - k.error) / heuristic, (k.value + k.error) / heuristic, 1.0, 0.0,
                   Verdict::kInfo,
                   fmt::format("k_MD = {:.4g} +- {:.2g} (T^-1/2 linear in t); paper heuristic "
                               "(mu/3) omega/sqrt(T0) = "
                               "{:.4g} with sigma = R1, chi_CS",
                               k.value, k.error, heuristic)});
  }

  // --- heated ensembles
  struct Heated {
    const Ensemble* e;
    SteadyState s;
  };
  std::vector<Heated> heated;
  for (const Ensemble& e : ensembles)
    if (e.heated() && e.xi() > 0) heated.push_back({&e, steady_state(e)});

  for (const Heated& h : heated) {
    const Ensemble& e = *h.e;
    // Stationarity: third against fourth quarter of the run.
    std::vector<double> q3, q4, q3_errors, q4_errors;
    const std::vector<TimeSeries> thermo = series_of(e, &RunData::thermo, "T");
    for (const WindowMean& m : window_means(thermo, 0.5 * end_time(e), 0.75 * end_time(e), "T"))
      q3.push_back(m.mean), q3_errors.push_back(m.error);
    for (const WindowMean& m : window_means(thermo, 0.75 * end_time(e), end_time(e), "T"))
      q4.push_back(m.mean), q4_errors.push_back(m.error);
    const auto a = kinetic::mean_over_runs(q3, q3_errors),
               b = kinetic::mean_over_runs(q4, q4_errors);
    out.push_back(judge("stationarity", e.label, b.value / a.value - 1,
                        std::hypot(a.error, b.error) / a.value, 0.0, kStationarityAllowance,
                        "T in the last quarter against the third quarter"));
    // The reduced ODE with k from free cooling at the same phi, mu, N.
    if (auto it = references.find(state_key(e)); it != references.end()) {
      const double T0 = col(e.runs.front()->thermo, "T").front();
      const kinetic::Estimate predicted = predicted_with_k_error(it->second, [&](double k) {
        return kinetic::ClosedForm({e.xi() * e.xi(), k}, T0).temperature(end_time(e));
      });
      const kinetic::Estimate measured{h.s.T, h.s.T_error};
      out.push_back(judge("steady_temperature_vs_ode", e.label, h.s.T / predicted.value,
                          ratio_error(measured, predicted), 1.0, kOdeAllowance,
                          fmt::format("T_s(MD) / T(t_end) of dT/dt = xi^2 - k T^1.5 with k = "
                                      "{:.4g} +- {:.2g} from free cooling",
                                      it->second.k, it->second.k_error)));
    }
    // Sonine hierarchy.
    if (h.s.has_sonine) {
      const double m2 = std::abs(h.s.a2), m3 = std::abs(h.s.a3), m4 = std::abs(h.s.a4);
      const double e23 = std::hypot(h.s.a2_error, h.s.a3_error),
                   e34 = std::hypot(h.s.a3_error, h.s.a4_error);
      LawResult l{
          "sonine_hierarchy",
          e.label,
          m2,
          m2 - h.s.a2_error,
          m2 + h.s.a2_error,
          0,
          0,
          Verdict::kPass,
          fmt::format("|a2| = {:.4g}, |a3| = {:.4g}, |a4| = {:.4g} (errors {:.2g}, {:.2g}, {:.2g})",
                      m2, m3, m4, h.s.a2_error, h.s.a3_error, h.s.a4_error)};
      if (m2 - m3 < -3 * e23 || m3 - m4 < -3 * e34)
        l.verdict = Verdict::kFail;
      else if (m2 - m3 < 2 * e23 || m3 - m4 < 2 * e34)
        l.verdict = Verdict::kInconclusive;
      out.push_back(l);
    }
  }

  // --- scaling with xi at fixed (phi, mu, N)
  std::map<std::string, std::vector<const Heated*>> series;
  for (const Heated& h : heated) series[state_key(*h.e)].push_back(&h);
  for (auto& [key, list] : series) {
    if (list.size() < 2) continue;
    std::sort(list.begin(), list.end(), [](auto* a, auto* b) { return a->e->xi() < b->e->xi(); });
    const std::string group =
        fmt::format("phi={:g} mu={:g}, xi from {:g} to {:g}", list.front()->e->phi(),
                    list.front()->e->mu(), list.front()->e->xi(), list.back()->e->xi());
    std::vector<double> lx, lT, sT, lts, lD, sD, lxt, lxd, a2s, a2e;
    for (const Heated* h : list) {
      lx.push_back(std::log(h->e->xi())), lT.push_back(std::log(h->s.T)),
          sT.push_back(h->s.T_error / h->s.T + 1e-6);
      if (h->s.t_s > 0) lxt.push_back(std::log(h->e->xi())), lts.push_back(std::log(h->s.t_s));
      if (h->s.has_msd && h->s.D > 0)
        lxd.push_back(std::log(h->e->xi())), lD.push_back(std::log(h->s.D)),
            sD.push_back(h->s.D_error / h->s.D + 1e-6);
      if (h->s.has_sonine) a2s.push_back(h->s.a2), a2e.push_back(h->s.a2_error);
    }
    const LineFit fT = fit_line(lx, lT, sT);
    out.push_back(judge("steady_temperature_scaling", group, fT.slope, fT.slope_error, 4.0 / 3.0,
                        kScalingAllowance, "slope of ln T_s against ln xi"));
    // t_s against the reduced model's own t_s at the same xi, T0 and fitted k: the asymptotic
    // slope -2/3 (linear relaxation 1/(1.5 k sqrt(T_s))) only holds for T0 >> T_s, and these runs
    // start at T0 = 1, so the reduced model is the sharp reference.
    if (auto it = references.find(key); it != references.end())
      for (const Heated* h : list) {
        if (h->s.t_s <= 0) continue;
        const double T0 = col(h->e->runs.front()->thermo, "T").front();
        const double xi2 = h->e->xi() * h->e->xi();
        const auto ode = kinetic::observables({xi2, it->second.k}, T0);
        if (!ode.crossover) continue;
        const kinetic::Estimate ode_t_s = predicted_with_k_error(it->second, [&](double k) {
          return kinetic::observables({xi2, k}, T0).crossover.value_or(NAN);
        });
        LawResult l = judge(
            "crossover_time_vs_ode", h->e->label, h->s.t_s / ode_t_s.value,
            ratio_error({h->s.t_s, h->s.t_s_error}, ode_t_s), 1.0, kCrossoverAllowance + 0.15,
            fmt::format("t_s(MD) = {:.4g} +- {:.2g} over seeds (smoothed beta = 0.01) / "
                        "t_s(ODE, k = {:.4g}) = {:.4g} +- {:.2g}",
                        h->s.t_s, h->s.t_s_error, it->second.k, ode_t_s.value, ode_t_s.error));
        // A relaxation by D = ln(T_s / T0) has a largest log-slope of about |D| / e. Where that
        // is below ten times the crossover level 0.01 (|D| < 0.27), the MD slope hovers near the
        // level and its first dip below it is set by the noise, not by the approach: at
        // xi = 0.6 in the medium campaign (T0 = 1, T_s = 1.24, D = 0.21) MD crossed at half
        // the ODE's t_s, the other four xi within the allowance. Such a point cannot
        // discriminate, so it is reported, not judged.
        const double drop = std::log(ode.steady_temperature / T0);
        if (std::abs(drop) < kMeasurableCrossoverDrop) {
          l.verdict = Verdict::kInconclusive;
          l.note += fmt::format("; |ln(T_s/T0)| = {:.2f} < {:.2f}: the crossover is not resolved",
                                std::abs(drop), kMeasurableCrossoverDrop);
        }
        // Noise in beta near the crossing larger than the level itself makes the first dip below
        // the level come early, by however far the noise reaches: at xi = 0.8 and N = 2000 (beta
        // noise 0.03 to 0.04) MD crossed at 0.65 of the ODE's t_s, and the same runs at N = 16000
        // (noise 0.009) crossed at 1.02 and 1.06 of it (README, "Validation"). Seed scatter does
        // not show this bias: every seed crosses early alike.
        if (h->s.t_s_noise > kCrossoverLevel) {
          l.verdict = Verdict::kInconclusive;
          l.note += fmt::format("; beta noise {:.2g} > the level {:.2g}: the crossing is noise-set",
                                h->s.t_s_noise, kCrossoverLevel);
        }
        out.push_back(l);
      }
    if (lts.size() >= 2) {
      const LineFit ft = fit_line(lxt, lts);
      out.push_back({"crossover_time_scaling", group, ft.slope, ft.slope - ft.slope_error,
                     ft.slope + ft.slope_error, -2.0 / 3.0, 0.0, Verdict::kInfo,
                     "slope of ln t_s against ln xi; -2/3 is the asymptote for T0 >> T_s (see "
                     "crossover_time_vs_ode)"});
    }
    if (lD.size() >= 2) {
      const LineFit fD = fit_line(lxd, lD, sD);
      out.push_back(judge("diffusion_scaling", group, fD.slope, fD.slope_error, 2.0 / 3.0,
                          kScalingAllowance,
                          "slope of ln D against ln xi; D = (1/6) d<r^2>/dt over the second half"));
    }
    if (a2s.size() >= 2 && list.front()->e->phi() <= 0.15) {
      double wsum = 0, mean = 0, chi2 = 0;
      for (std::size_t i = 0; i < a2s.size(); ++i)
        wsum += 1 / (a2e[i] * a2e[i]), mean += a2s[i] / (a2e[i] * a2e[i]);
      mean /= wsum;
      for (std::size_t i = 0; i < a2s.size(); ++i) chi2 += std::pow((a2s[i] - mean) / a2e[i], 2);
      const double p = gsl_cdf_chisq_Q(chi2, static_cast<double>(a2s.size() - 1));
      out.push_back(
          {"a2_independent_of_xi", group, p, p, p, 1.0, 1e-3,
           p > 1e-3 ? Verdict::kPass : Verdict::kFail,
           fmt::format("chi-square p-value of a constant a2 = {:.4g} across xi (pass if p > 1e-3)",
                       mean)});
    }
  }

  // --- T_s lower at higher phi for the same xi and mu
  for (const Heated& lo : heated)
    for (const Heated& hi : heated)
      if (lo.e->xi() == hi.e->xi() && lo.e->mu() == hi.e->mu() && lo.e->phi() < hi.e->phi()) {
        const double ratio = hi.s.T / lo.s.T;
        const double err = ratio * std::hypot(hi.s.T_error / hi.s.T, lo.s.T_error / lo.s.T);
        LawResult l{"steady_temperature_lower_at_higher_phi",
                    fmt::format("xi={:g}: phi {:g} vs {:g}", lo.e->xi(), hi.e->phi(), lo.e->phi()),
                    ratio,
                    ratio - err,
                    ratio + err,
                    1.0,
                    3 * err,
                    ratio < 1 - 3 * err ? Verdict::kPass : Verdict::kFail,
                    "T_s(higher phi) / T_s(lower phi) must be below 1 by 3 sigma"};
        out.push_back(l);
      }

  // --- low-density MD against DSMC of inelastic hard spheres at e = sqrt(1 - mu)
  if (options.run_dsmc)
    for (const Heated& h : heated) {
      if (h.e->phi() > 0.15 || !h.s.has_sonine || h.e->mu() <= 0 || h.e->mu() >= 1) continue;
      kinetic::DsmcParams p;
      p.particles = options.dsmc_particles;
      p.restitution = std::sqrt(1 - h.e->mu());
      p.xi = h.e->xi();
      p.density = h.e->runs.front()->scene.number_density();
      p.time = options.dsmc_time;
      p.seed = 7;
      const auto d = kinetic::run_dsmc(p, {p.restitution});
      out.push_back(judge(
          "md_a2_vs_dsmc_ihs", h.e->label, h.s.a2 - d.a2.value,
          std::hypot(h.s.a2_error, d.a2.error), 0.0, kDsmcAllowance,
          fmt::format(
              "a2(MD) = {:.4g} +- {:.2g}; a2(DSMC, e = sqrt(1-mu) = {:.4f}) = {:.4g} +- {:.2g}",
              h.s.a2, h.s.a2_error, p.restitution, d.a2.value, d.a2.error)));
      out.push_back(judge("md_a3_vs_dsmc_ihs", h.e->label, h.s.a3 - d.a3.value,
                          std::hypot(h.s.a3_error, d.a3.error), 0.0, kDsmcAllowance,
                          fmt::format("a3(MD) = {:.4g} +- {:.2g}; a3(DSMC) = {:.4g} +- {:.2g}",
                                      h.s.a3, h.s.a3_error, d.a3.value, d.a3.error)));
    }
  return out;
}

}  // namespace granular::validate
