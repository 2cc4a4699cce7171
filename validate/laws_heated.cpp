// The laws of each heated ensemble's steady state, and low-density MD against DSMC.
#include <cmath>

#include <fmt/format.h>

#include "cooling_model.hpp"
#include "dsmc.hpp"
#include "law_support.hpp"

namespace granular::validate {
namespace {

// Systematic allowances, each for a stated reason (README, "Validation").
constexpr double kOdeAllowance = 0.10;   // k fitted over the cooling decade, used at T_s
constexpr double kDsmcAllowance = 0.01;  // the paper's "comparable": friction is not IHS
constexpr double kStationarityAllowance = 0.02;
// D from the exact collision holds for the Boltzmann gas (the frictional DSMC diffuses within 1%
// of it), and MD approaches it as phi -> 0: 1.007 +- 0.006 at phi = 0.02 and 1.047 +- 0.007 at
// 0.05, but 1.174 +- 0.014 at 0.10 (N = 20000; 1.10 at N = 2000), correlated collisions that
// Enskog leaves out (README, validation). So it is judged up to phi = 0.05, allowing the 5% seen
// there, and reported above.
constexpr double kDiluteDiffusionPhi = 0.05;
constexpr double kBinaryDiffusionAllowance = 0.05;

}  // namespace

void add_steady_state_laws(const std::vector<Heated>& heated, const CoolingReferences& references,
                           std::vector<LawResult>& out) {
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
    // D against the exact collision's first Chapman-Enskog D at T_s (dilute: Enskog chi).
    if (h.D_binary > 0) {
      LawResult l = judge("diffusion_vs_binary", e.label, h.s.D / h.D_binary,
                          h.s.D_error / h.D_binary, 1.0, kBinaryDiffusionAllowance,
                          fmt::format("D_MD = {:.4g} +- {:.2g} against {:.4g} from the exact "
                                      "collision at T_s = {:.4g} (first Chapman-Enskog "
                                      "approximation, chi_CS)",
                                      h.s.D, h.s.D_error, h.D_binary, h.s.T));
      if (e.phi() > kDiluteDiffusionPhi) {
        l.verdict = Verdict::kInfo, l.tolerance = 0;
        l.note += fmt::format(
            "; phi > {:g}: reported, not judged (correlated collisions raise D "
            "above the Boltzmann gas's: 10% to 17% at phi = 0.10)",
            kDiluteDiffusionPhi);
      }
      out.push_back(l);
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
}

void add_dsmc_laws(const std::vector<Heated>& heated, const LawOptions& options,
                   std::vector<LawResult>& out) {
  for (const Heated& h : heated) {
    if (h.e->phi() > kKineticTheoryPhiMax || !h.s.has_sonine || h.e->mu() <= 0 || h.e->mu() >= 1)
      continue;
    kinetic::DsmcParams p;
    p.particles = options.dsmc_particles;
    p.restitution = std::sqrt(1 - h.e->mu());
    p.xi = h.e->xi();
    p.density = h.e->runs.front()->scene.number_density();
    p.time = options.dsmc_time;
    p.seed = 7;
    const auto d = kinetic::run_dsmc(p, {p.restitution});
    out.push_back(
        judge("md_a2_vs_dsmc_ihs", h.e->label, h.s.a2 - d.a2.value,
              std::hypot(h.s.a2_error, d.a2.error), 0.0, kDsmcAllowance,
              fmt::format(
                  "a2(MD) = {:.4g} +- {:.2g}; a2(DSMC, e = sqrt(1-mu) = {:.4f}) = {:.4g} +- {:.2g}",
                  h.s.a2, h.s.a2_error, p.restitution, d.a2.value, d.a2.error)));
    out.push_back(judge("md_a3_vs_dsmc_ihs", h.e->label, h.s.a3 - d.a3.value,
                        std::hypot(h.s.a3_error, d.a3.error), 0.0, kDsmcAllowance,
                        fmt::format("a3(MD) = {:.4g} +- {:.2g}; a3(DSMC) = {:.4g} +- {:.2g}",
                                    h.s.a3, h.s.a3_error, d.a3.value, d.a3.error)));
  }
}

}  // namespace granular::validate
