// The verdict rule, the ensembles' cooling references and steady states, and check_laws, which
// runs the sections of laws_cooling.cpp, laws_heated.cpp and laws_scaling.cpp.
#include "laws.hpp"

#include <algorithm>
#include <cmath>
#include <exception>
#include <functional>
#include <map>
#include <stdexcept>

#include <fmt/format.h>

#include "binary_collision.hpp"
#include "cooling_fit.hpp"
#include "diffusion_fit.hpp"
#include "enskog.hpp"
#include "estimate.hpp"
#include "fits.hpp"
#include "law_support.hpp"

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

LawResult judge(std::string law, std::string group, double measured, double error, double expected,
                double allowance, std::string note) {
  LawResult r{std::move(law),        std::move(group), measured,
              measured - error,      measured + error, expected,
              3 * error + allowance, Verdict::kPass,   std::move(note)};
  r.verdict = std::abs(measured - expected) <= r.tolerance ? Verdict::kPass : Verdict::kFail;
  return r;
}

const std::vector<double>& col(const io::Columns& c, const char* name) {
  return c.at(name);
}

std::vector<TimeSeries> series_of(const Ensemble& e, io::Columns RunData::*table,
                                  const char* column) {
  std::vector<TimeSeries> series;
  for (const RunData* r : e.runs) series.push_back({&col(r->*table, "t"), &col(r->*table, column)});
  return series;
}

double end_time(const Ensemble& e) {
  return e.runs.front()->scene.run.time;
}

kinetic::FrictionalPair pair_of(const Ensemble& e) {
  const scene::Scene& sc = e.runs.front()->scene;
  return {sc.potential.V0, sc.potential.R1, sc.potential.R2, e.mu()};
}
double binary_self_diffusion_at(const Ensemble& e, double T) {
  return kinetic::binary_self_diffusion(pair_of(e), e.runs.front()->scene.number_density(),
                                        kinetic::chi_carnahan_starling(e.phi()), T);
}
double binary_cooling_constant_at(const Ensemble& e, double T) {
  return kinetic::binary_cooling_constant(pair_of(e), e.runs.front()->scene.number_density(),
                                          kinetic::chi_carnahan_starling(e.phi()), T);
}

double barker_henderson_contact_ratio(const Ensemble& e, double T) {
  const kinetic::FrictionalPair pair = pair_of(e);
  const double d = kinetic::barker_henderson_diameter(pair, T) / pair.R1;
  return kinetic::chi_carnahan_starling(e.phi() * d * d * d) /
         kinetic::chi_carnahan_starling(e.phi());
}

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

namespace {

// Runs every job once on OpenMP's threads, then rethrows the first failed job's exception (in
// job order, whichever thread ran it).
void run_in_parallel(const std::vector<std::function<void()>>& jobs) {
  std::vector<std::exception_ptr> errors(jobs.size());
#pragma omp parallel for schedule(dynamic, 1)
  for (std::size_t k = 0; k < jobs.size(); ++k) {
    try {
      jobs[k]();
    } catch (...) {
      errors[k] = std::current_exception();
    }
  }
  for (const std::exception_ptr& e : errors)
    if (e) std::rethrow_exception(e);
}

// Whether the exact collision's k and D are compared with the ensemble: kinetic theory holds
// (phi <= kKineticTheoryPhiMax) and its collisions end (mu < 1). Where only the second fails the
// report says why those laws are missing.
bool exact_collision_applies(const Ensemble& e, std::vector<LawResult>& out) {
  if (e.phi() > kKineticTheoryPhiMax) return false;
  if (kinetic::collisions_end(e.mu())) return true;
  out.push_back({"exact_binary_collision", e.label, NAN, NAN, NAN, 0.0, 0.0, Verdict::kInfo,
                 fmt::format("not judged: at mu = {:g} >= 1 a pair comes to rest inside the shell "
                             "and never separates, so the exact collision gives no k or D",
                             e.mu())});
  return false;
}

}  // namespace

std::vector<LawResult> check_laws(const std::vector<Ensemble>& ensembles,
                                  const LawOptions& options) {
  std::vector<LawResult> out;
  add_balance_laws(ensembles, out);
  const auto references = cooling_references(ensembles);
  std::vector<Heated> heated;
  for (const Ensemble& e : ensembles)
    if (e.heated() && e.xi() > 0) heated.push_back({&e, steady_state(e)});
  // The exact collision's k and D take about half a second each (an ODE for every impact
  // parameter inside a double integral), most of a validation's time: they run as jobs on every
  // thread, each writing only its own slot.
  BinaryCoolingConstants binary_k;
  std::vector<std::function<void()>> jobs;
  for (const Ensemble& e : ensembles)
    if (!e.heated() && e.mu() > 0 && exact_collision_applies(e, out)) binary_k[&e] = 0;
  for (auto& [e, k] : binary_k)
    jobs.push_back(
        [e, &k] { k = binary_cooling_constant_at(*e, cooling_fit_mid_temperature(*e)); });
  for (Heated& h : heated) {
    if (!exact_collision_applies(*h.e, out)) continue;
    if (h.s.has_msd) jobs.push_back([&h] { h.D_binary = binary_self_diffusion_at(*h.e, h.s.T); });
    if (h.e->mu() > 0)
      jobs.push_back([&h] { h.k_binary = binary_cooling_constant_at(*h.e, h.s.T); });
  }
  run_in_parallel(jobs);
  add_free_cooling_laws(ensembles, references, binary_k, out);
  add_steady_state_laws(heated, references, out);
  add_xi_scaling_laws(heated, references, out);
  add_density_laws(heated, out);
  if (options.run_dsmc) add_dsmc_laws(heated, options, out);
  return out;
}

}  // namespace granular::validate
