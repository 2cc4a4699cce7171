// The laws of every run's energy books and of free cooling.
#include <algorithm>
#include <cmath>

#include <fmt/format.h>

#include "binary_collision.hpp"
#include "enskog.hpp"
#include "law_support.hpp"

namespace granular::validate {
namespace {

// Systematic allowances, each for a stated reason (README, "Validation").
constexpr double kHaffAllowance = 0.15;     // k depends weakly on T: the T^{3/2} law is approximate
constexpr double kBalanceTolerance = 2e-3;  // 10x the measured residual at dt = 5e-4 (tests)
constexpr double kBinaryAllowance = 0.05;  // issue target; Enskog chi and sigma = R1 at phi <= 0.15

}  // namespace

void add_balance_laws(const std::vector<Ensemble>& ensembles, std::vector<LawResult>& out) {
  for (const Ensemble& e : ensembles)
    for (const RunData* r : e.runs) {
      if (!r->thermo.contains("W_friction")) {  // [observe] thermo_friction_work = false
        out.push_back({"energy_balance", r->path, NAN, NAN, NAN, 0.0, 0.0, Verdict::kInfo,
                       "not judged: thermo.csv has no W_friction (the scene sets [observe] "
                       "thermo_friction_work = false)"});
        continue;
      }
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
}

double cooling_fit_mid_temperature(const Ensemble& e) {
  return std::sqrt(0.1) * col(e.runs.front()->thermo, "T").front();
}

void add_free_cooling_laws(const std::vector<Ensemble>& ensembles,
                           const CoolingReferences& references,
                           const BinaryCoolingConstants& binary_k, std::vector<LawResult>& out) {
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
    if (const auto found = binary_k.find(&e); found != binary_k.end()) {
      const double T_mid = cooling_fit_mid_temperature(e), kb = found->second;
      out.push_back(judge(
          "cooling_constant_vs_binary", e.label, k.value / kb, k.error / kb, 1.0, kBinaryAllowance,
          fmt::format("k_MD = {:.4g}; exact binary collision k({:.3g}) = {:.4g} "
                      "with chi_CS(phi), sigma = R1 ({:.4g} with chi at the "
                      "Barker-Henderson diameter)",
                      k.value, T_mid, kb, kb * barker_henderson_contact_ratio(e, T_mid))));
    }
    out.push_back({"cooling_constant_vs_heuristic", e.label, k.value / heuristic,
                   (k.value - k.error) / heuristic, (k.value + k.error) / heuristic, 1.0, 0.0,
                   Verdict::kInfo,
                   fmt::format("k_MD = {:.4g} +- {:.2g} (T^-1/2 linear in t); paper heuristic "
                               "(mu/3) omega/sqrt(T0) = "
                               "{:.4g} with sigma = R1, chi_CS",
                               k.value, k.error, heuristic)});
  }
}

}  // namespace granular::validate
