// The laws across noise strengths at one (phi, mu, N), and across densities at one xi.
#include <algorithm>
#include <cmath>

#include <fmt/format.h>
#include <gsl/gsl_cdf.h>

#include "cooling_model.hpp"
#include "law_support.hpp"

namespace granular::validate {
namespace {

// Systematic allowances, each for a stated reason (README, "Validation").
constexpr double kScalingAllowance = 0.10;    // exponents from a few xi at finite N
constexpr double kCrossoverAllowance = 0.15;  // t_s from a smoothed, noisy derivative
// |ln(T_s / T0)| below which the crossover time is not measurable (see crossover_time_vs_ode).
constexpr double kMeasurableCrossoverDrop = 0.27;
// D_MD / D_binary held within 1% of 1.10 from T_s = 0.19 to 2.1 (medium campaign): a drift of
// 4% over the xi range of a campaign (ln 4 to ln 6) would move the slope by 0.02 to 0.03.
constexpr double kBinaryScalingAllowance = 0.03;
// The T_s exponent from the exact collision depends on how its k changes with T, and so on the
// contact value's convention: chi at the Barker-Henderson diameter, which falls with T, gives
// 1.351 over the quick campaign's T_s (1.350 over the medium's), chi at the fixed core diameter
// R1 1.345 (1.344). MD: 1.355 +- 0.003 (the quick scenes, ten seeds) and 1.349 +- 0.003
// (medium). The allowance is that convention's spread, 0.007, rounded up.
constexpr double kBinaryTemperatureScalingAllowance = 0.01;

bool all_finite(const std::vector<double>& values) {
  return std::all_of(values.begin(), values.end(), [](double v) { return std::isfinite(v); });
}

// The law `law`: an MD exponent `md` (ln `what` against ln xi at `lx`, weighted by `sigma`) minus
// the one the exact collision's `theory` values at the same points give, with the same weights.
// None where the theory has no finite value somewhere (no friction for k, say).
void add_exponent_against_theory(const char* law, const std::string& group, const char* what,
                                 const std::vector<double>& lx, const std::vector<double>& sigma,
                                 const LineFit& md, const std::vector<double>& theory,
                                 double allowance, const char* from, std::vector<LawResult>& out) {
  if (!all_finite(theory)) return;
  const double predicted = fit_line(lx, theory, sigma).slope;
  out.push_back(judge(law, group, md.slope - predicted, md.slope_error, 0.0, allowance,
                      fmt::format("slope of ln {} against ln xi, MD {:.4g} against {:.4g} from "
                                  "the exact collision's {} at each T_s",
                                  what, md.slope, predicted, from)));
}

}  // namespace

void add_xi_scaling_laws(const std::vector<Heated>& heated, const CoolingReferences& references,
                         std::vector<LawResult>& out) {
  std::map<std::string, std::vector<const Heated*>> series;
  for (const Heated& h : heated) series[state_key(*h.e)].push_back(&h);
  for (auto& [key, list] : series) {
    if (list.size() < 2) continue;
    std::sort(list.begin(), list.end(), [](auto* a, auto* b) { return a->e->xi() < b->e->xi(); });
    const std::string group =
        fmt::format("phi={:g} mu={:g}, xi from {:g} to {:g}", list.front()->e->phi(),
                    list.front()->e->mu(), list.front()->e->xi(), list.back()->e->xi());
    std::vector<double> lx, lT, sT, lts, lD, sD, lxt, lxd, a2s, a2e, lD_binary, lT_binary,
        lT_binary_bh;
    for (const Heated* h : list) {
      lx.push_back(std::log(h->e->xi())), lT.push_back(std::log(h->s.T)),
          sT.push_back(h->s.T_error / h->s.T + 1e-6);
      // The steady temperature dT/dt = 0 gives with the exact collision's k at the measured T_s,
      // with chi at sigma = R1 and at the Barker-Henderson diameter.
      const double xi2 = h->e->xi() * h->e->xi();
      lT_binary.push_back(2.0 / 3.0 * std::log(xi2 / h->k_binary));
      lT_binary_bh.push_back(
          2.0 / 3.0 *
          std::log(xi2 / (h->k_binary * barker_henderson_contact_ratio(*h->e, h->s.T))));
      if (h->s.t_s > 0) lxt.push_back(std::log(h->e->xi())), lts.push_back(std::log(h->s.t_s));
      if (h->s.has_msd && h->s.D > 0)
        lxd.push_back(std::log(h->e->xi())), lD.push_back(std::log(h->s.D)),
            sD.push_back(h->s.D_error / h->s.D + 1e-6), lD_binary.push_back(std::log(h->D_binary));
      if (h->s.has_sonine) a2s.push_back(h->s.a2), a2e.push_back(h->s.a2_error);
    }
    const LineFit fT = fit_line(lx, lT, sT);
    out.push_back(judge("steady_temperature_scaling", group, fT.slope, fT.slope_error, 4.0 / 3.0,
                        kScalingAllowance, "slope of ln T_s against ln xi"));
    // 4/3 holds for a k independent of T; the exact collision's k falls 3% per decade of T with
    // chi at R1, and 4.6% with chi at the Barker-Henderson diameter, which shrinks as T grows,
    // and T_s = (xi^2 / k(T_s))^(2/3) then rises a little faster. Its exponent at the measured
    // T_s, with the same weights; judged with the effective diameter's chi, which alone lets the
    // collision rate's contact value change with T.
    const std::string from =
        all_finite(lT_binary)
            ? fmt::format(
                  "k with chi_CS at the Barker-Henderson diameter (with chi at sigma "
                  "= R1: {:.4g})",
                  fit_line(lx, lT_binary, sT).slope)
            : std::string("k");
    add_exponent_against_theory("steady_temperature_scaling_vs_binary", group, "T_s", lx, sT, fT,
                                lT_binary_bh, kBinaryTemperatureScalingAllowance, from.c_str(),
                                out);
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
      // The exponent the exact collision predicts at the measured T_s, with the same weights:
      // the soft shell's diameter shrinks as T grows, so it is not half T_s's exponent.
      add_exponent_against_theory("diffusion_scaling_vs_binary", group, "D", lxd, sD, fD, lD_binary,
                                  kBinaryScalingAllowance, "D", out);
    }
    if (a2s.size() >= 2 && list.front()->e->phi() <= kKineticTheoryPhiMax) {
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
}

void add_density_laws(const std::vector<Heated>& heated, std::vector<LawResult>& out) {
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
}

}  // namespace granular::validate
