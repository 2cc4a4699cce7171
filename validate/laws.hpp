// The laws the validator checks (README, "Validation"): each has a measured value with an
// interval, the expected value, a tolerance and a verdict. Tolerances are 3 standard errors (the
// larger of the seeds' spread and the runs' own errors: autocorrelation times for time averages,
// correlated-row covariances for fits) plus a stated systematic allowance where the law is only
// approximate for this model.
#pragma once

#include <cmath>
#include <map>
#include <string>
#include <vector>

#include "run_data.hpp"

namespace granular::validate {

enum class Verdict { kPass, kFail, kInconclusive, kInfo };
const char* to_string(Verdict v);

struct LawResult {
  std::string law, group;
  double measured = 0, lower = 0, upper = 0;  // interval: measured +- 1 standard error
  double expected = 0, tolerance = 0;
  Verdict verdict = Verdict::kInfo;
  std::string note;
};

struct LawOptions {
  bool run_dsmc = true;  // compare low-phi a2, a3 with DSMC at e = sqrt(1 - mu)
  std::int64_t dsmc_particles = 20000;
  double dsmc_time = 300;  // mean free times
};

// Steady-state numbers of one heated ensemble (second half of the run), with seed errors.
struct SteadyState {
  double T = 0, T_error = 0, D = 0, D_error = 0, t_s = -1;
  double t_s_error = 0;  // standard error of t_s over seeds (0 with one seed)
  // Standard error of the seed-averaged beta over [t_s / 2, 2 t_s] (NaN with one seed): where it
  // exceeds the crossover level, the first dip below the level is set by the noise.
  double t_s_noise = NAN;
  double a2 = 0, a2_error = 0, a3 = 0, a3_error = 0, a4 = 0, a4_error = 0;
  bool has_sonine = false, has_msd = false;
};
SteadyState steady_state(const Ensemble& e);

// Ensembles at the same (phi, mu, N) share a state key; the free-cooling ensemble of a state
// gives its cooling constant k (T^-1/2 linear in t, averaged over seeds) and its tau.
std::string state_key(const Ensemble& e);
struct CoolingReference {
  double k = 0, k_error = 0, tau = 0;
};
std::map<std::string, CoolingReference> cooling_references(const std::vector<Ensemble>& ensembles);

std::vector<LawResult> check_laws(const std::vector<Ensemble>& ensembles,
                                  const LawOptions& options);

}  // namespace granular::validate
