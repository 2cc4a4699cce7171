// What the law files share (laws*.cpp): the verdict rule, the runs' columns, a heated ensemble
// with its steady state, and the sections of check_laws. Internal to granular_validate.
#pragma once

#include <algorithm>
#include <cmath>
#include <map>
#include <string>
#include <vector>

#include "binary_collision.hpp"
#include "estimate.hpp"
#include "fits.hpp"
#include "laws.hpp"

namespace granular::validate {

// Passes where |measured - expected| <= 3 error + allowance.
LawResult judge(std::string law, std::string group, double measured, double error, double expected,
                double allowance, std::string note = "");

const std::vector<double>& col(const io::Columns& c, const char* name);

// Each run's `column` of one of its tables against that table's t.
std::vector<TimeSeries> series_of(const Ensemble& e, io::Columns RunData::*table,
                                  const char* column);

double end_time(const Ensemble& e);

// The ensemble's grains as the exact collision's pair, and that collision's self-diffusion
// coefficient and cooling constant at T for the ensemble's density, with Enskog's contact value
// at sigma = R1.
kinetic::FrictionalPair pair_of(const Ensemble& e);
double binary_self_diffusion_at(const Ensemble& e, double T);
double binary_cooling_constant_at(const Ensemble& e, double T);
// chi_CS at the ensemble's Barker-Henderson diameter d(T) over chi_CS at sigma = R1: the factor
// by which the exact collision's k (and 1/D) grow when the contact value is taken at the
// effective collision diameter (kinetic::barker_henderson_diameter) instead of the core's.
double barker_henderson_contact_ratio(const Ensemble& e, double T);

// The packing fraction up to which the kinetic theories apply (uncorrelated binary collisions,
// Enskog's chi): the exact collision's k and D, the DSMC comparisons and a2's independence of
// xi are checked only there.
inline constexpr double kKineticTheoryPhiMax = 0.15;

// A free-cooling ensemble's temperature at the middle of its k fit's window, sqrt(T0 * 0.1 T0),
// where the exact collision's k is taken.
double cooling_fit_mid_temperature(const Ensemble& e);

// The exact collision's k of each free-cooling ensemble with friction at phi <=
// kKineticTheoryPhiMax, at cooling_fit_mid_temperature.
using BinaryCoolingConstants = std::map<const Ensemble*, double>;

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
inline double ratio_error(const kinetic::Estimate& a, const kinetic::Estimate& b) {
  return std::abs(a.value / b.value) * std::hypot(a.error / a.value, b.error / b.value);
}

// A heated ensemble, its steady state, and the exact collision's D and k at its T_s where they
// apply (phi <= 0.15; D with an MSD, k with friction; else 0).
struct Heated {
  const Ensemble* e;
  SteadyState s;
  double D_binary = 0, k_binary = 0;
};

using CoolingReferences = std::map<std::string, CoolingReference>;

// The sections of check_laws, each adding its laws to `out`.
void add_balance_laws(const std::vector<Ensemble>& ensembles, std::vector<LawResult>& out);
void add_free_cooling_laws(const std::vector<Ensemble>& ensembles,
                           const CoolingReferences& references,
                           const BinaryCoolingConstants& binary_k, std::vector<LawResult>& out);
void add_steady_state_laws(const std::vector<Heated>& heated, const CoolingReferences& references,
                           std::vector<LawResult>& out);
void add_dsmc_laws(const std::vector<Heated>& heated, const LawOptions& options,
                   std::vector<LawResult>& out);
void add_xi_scaling_laws(const std::vector<Heated>& heated, const CoolingReferences& references,
                         std::vector<LawResult>& out);
void add_density_laws(const std::vector<Heated>& heated, std::vector<LawResult>& out);

}  // namespace granular::validate
