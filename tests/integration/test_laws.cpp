// The validator's laws on synthetic ensembles whose truth is known: the comparisons with the
// reduced ODE must carry the error of the k they take from free cooling, and D is compared with
// the exact collision's at the measured T_s.
#include <gtest/gtest.h>

#include <cmath>
#include <numbers>
#include <string>
#include <vector>

#include "binary_collision.hpp"
#include "cooling_model.hpp"
#include "enskog.hpp"
#include "laws.hpp"

using namespace granular;
using namespace granular::validate;

namespace {

// A run of N = 2000 at phi = 0.10, mu = 0.1 whose T(t) is `T` on rows every 0.1 up to t = 60,
// with a deterministic ripple of 1e-4 (an exact curve leaves the fits' residuals at zero) and
// energy books that balance.
template <class Temperature>
RunData run(int seed, double xi, Temperature T) {
  RunData r;
  r.path = "synthetic_" + std::to_string(seed) + "_xi" + std::to_string(xi);
  r.scene.system.particles = 2000;
  r.scene.system.volume_fraction = 0.10;
  r.scene.system.seed = seed;
  r.scene.friction = scene::FrictionSpec{0.1};
  if (xi > 0) r.scene.heating = scene::HeatingSpec{xi};
  r.scene.run.time = 60.0;
  for (int i = 0; i <= 600; ++i) {
    const double t = 0.1 * i;
    r.thermo["t"].push_back(t);
    r.thermo["T"].push_back(T(t) * (1 + 1e-4 * ((i * 7 + seed) % 5 - 2)));
    r.thermo["E_total"].push_back(1.0);
    r.thermo["W_heating"].push_back(0.0);
    r.thermo["W_friction"].push_back(0.0);
  }
  r.complete = true;
  return r;
}

const LawResult& law(const std::vector<LawResult>& results, const std::string& name) {
  for (const LawResult& l : results)
    if (l.law == name) return l;
  throw std::runtime_error("no law " + name);
}

}  // namespace

// Two free-cooling seeds with k = 0.25 and 0.27 (k = 0.26 +- 0.01 over the seeds) and two
// heated seeds that follow the reduced ODE with k = 0.26 exactly. T_s(MD) / T_s(ODE) is then 1,
// and its error is all k's: T_s ~ k^(-2/3), so 2/3 of 0.01 / 0.26. Without it the interval was
// the heated runs' own, 1e-5 wide.
TEST(Laws, OdeComparisonCarriesTheCoolingConstantsError) {
  const double xi = 0.4, k = 0.26;
  auto haff = [](double k_seed) {
    return [k_seed](double t) { return std::pow(1 + 0.5 * k_seed * t, -2.0); };
  };
  const kinetic::ClosedForm ode({xi * xi, k}, 1.0);
  auto heated = [&](double t) { return ode.temperature(t); };
  const std::vector<RunData> runs{run(1, 0, haff(0.25)), run(2, 0, haff(0.27)), run(1, xi, heated),
                                  run(2, xi, heated)};
  LawOptions options;
  options.run_dsmc = false;
  const auto results = check_laws(group_by_scene(runs), options);

  const LawResult& ratio = law(results, "steady_temperature_vs_ode");
  EXPECT_NEAR(ratio.measured, 1.0, 0.01);  // k from the two seeds' fits, not exactly 0.26
  const auto k_fit = cooling_references(group_by_scene(runs)).begin()->second;
  EXPECT_NEAR(k_fit.k, k, 0.002);
  EXPECT_NEAR(k_fit.k_error, 0.01, 0.001);  // the seeds' spread
  const double expected = 2.0 / 3.0 * k_fit.k_error / k_fit.k;
  EXPECT_NEAR(0.5 * (ratio.upper - ratio.lower), expected, 0.1 * expected);
}

// Heated runs at xi = 0.4 and 0.8 that follow the ODE and diffuse with 1.1 times the exact
// collision's D at their T_s (the MSD an exact line): diffusion_vs_binary must read 1.1 at both,
// and the exponent against the exact collision's must read 0; T_s's exponent is compared with
// the one the exact collision's k(T) gives. All of them depend on the laws taking the ensemble's
// own T_s, density and pair.
TEST(Laws, DiffusionAndTemperatureAreComparedWithTheExactCollisionAtTheMeasuredTemperature) {
  const double k = 0.26;
  auto haff = [k](double t) { return std::pow(1 + 0.5 * k * t, -2.0); };
  std::vector<RunData> runs{run(1, 0, haff), run(2, 0, haff)};
  const double n = 6 * 0.10 / std::numbers::pi, chi = kinetic::chi_carnahan_starling(0.10);
  std::vector<double> measured_T_s;  // seed 1's; both seeds run the same T(t)
  for (double xi : {0.4, 0.8}) {
    const kinetic::ClosedForm ode({xi * xi, k}, 1.0);
    for (int seed : {1, 2}) {
      RunData r = run(seed, xi, [&](double t) { return ode.temperature(t); });
      double sum = 0;
      int rows = 0;
      for (std::size_t i = 0; i < r.thermo["t"].size(); ++i)
        if (r.thermo["t"][i] >= 30.0) sum += r.thermo["T"][i], ++rows;
      const double D = 1.1 * kinetic::binary_self_diffusion({}, n, chi, sum / rows);
      if (seed == 1) measured_T_s.push_back(sum / rows);
      for (int i = 0; i <= 120; ++i)
        r.msd["t"].push_back(0.5 * i), r.msd["msd"].push_back(6 * D * 0.5 * i);
      runs.push_back(std::move(r));
    }
  }
  LawOptions options;
  options.run_dsmc = false;
  const auto results = check_laws(group_by_scene(runs), options);
  int compared = 0;
  for (const LawResult& l : results) {
    if (l.law != "diffusion_vs_binary") continue;
    EXPECT_NEAR(l.measured, 1.1, 2e-3) << l.group;
    EXPECT_EQ(l.verdict, Verdict::kInfo) << "phi = 0.10 is above the dilute limit it is judged in";
    ++compared;
  }
  EXPECT_EQ(compared, 2);
  EXPECT_NEAR(law(results, "diffusion_scaling_vs_binary").measured, 0.0, 2e-3);
  // T_s's exponent against the one the exact collision's k gives at the measured T_s, with
  // Enskog's chi at the Barker-Henderson diameter d(T): with two xi a factor 2 apart,
  // (2/3) (2 ln 2 - ln(k(T_0.8) / k(T_0.4))) / ln 2.
  const kinetic::FrictionalPair pair;
  const double T4 = measured_T_s.at(0), T8 = measured_T_s.at(1);
  auto k_at = [&](double T, bool effective_diameter) {
    const double d = effective_diameter ? kinetic::barker_henderson_diameter(pair, T) : pair.R1;
    return kinetic::binary_cooling_constant(pair, n,
                                            kinetic::chi_carnahan_starling(0.10 * d * d * d), T);
  };
  auto exponent = [&](bool effective_diameter) {
    const double k4 = k_at(T4, effective_diameter), k8 = k_at(T8, effective_diameter);
    return 2.0 / 3.0 * (2 * std::log(2.0) - std::log(k8 / k4)) / std::log(2.0);
  };
  const double predicted = exponent(true);
  EXPECT_NEAR(law(results, "steady_temperature_scaling_vs_binary").measured,
              std::log(T8 / T4) / std::log(2.0) - predicted, 1e-6);
  // k falls with T, faster where the contact value follows the shrinking diameter.
  EXPECT_GT(exponent(false), 4.0 / 3.0);
  EXPECT_GT(predicted, exponent(false) + 0.003);
}

// The energy balance is judged from thermo.csv's W_friction; a run whose scene left that column
// out (thermo_friction_work = false) is reported, not judged, and the rest still are. A balance
// off by 1% (five times the tolerance) fails where the column is there.
TEST(Laws, EnergyBalanceIsNotJudgedWithoutTheFrictionWork) {
  auto haff = [](double t) { return std::pow(1 + 0.13 * t, -2.0); };
  std::vector<RunData> runs{run(1, 0, haff), run(2, 0, haff)};
  runs[0].thermo.erase("W_friction");
  runs[1].thermo["E_total"].back() = 1.01;
  LawOptions options;
  options.run_dsmc = false;
  const auto results = check_laws(group_by_scene(runs), options);
  std::vector<const LawResult*> balances;
  for (const LawResult& l : results)
    if (l.law == "energy_balance") balances.push_back(&l);
  ASSERT_EQ(balances.size(), 2u);
  EXPECT_EQ(balances[0]->group, runs[0].path);
  EXPECT_EQ(balances[0]->verdict, Verdict::kInfo);
  EXPECT_NE(balances[0]->note.find("thermo_friction_work = false"), std::string::npos);
  EXPECT_EQ(balances[1]->verdict, Verdict::kFail);
  EXPECT_NEAR(balances[1]->measured, 0.01, 1e-12);
  EXPECT_NO_THROW(law(results, "haff_cooling_exponent"));  // the cooling laws still ran
}

// At mu >= 1 the exact collision has no outcome (a pair stops inside the shell for good): the
// validator must say so and go on with the other laws, not compute k and D from it (kinetic
// refuses, and before that refusal the integrals had run for minutes). The same ensembles at
// mu = 0.1 are compared with it, so the difference is the gate and not the data.
TEST(Laws, TheExactCollisionIsNotJudgedWhereItsCollisionsNeverEnd) {
  const double xi = 0.4, k = 0.26;
  auto haff = [k](double t) { return std::pow(1 + 0.5 * k * t, -2.0); };
  const kinetic::ClosedForm ode({xi * xi, k}, 1.0);
  auto heated = [&](double t) { return ode.temperature(t); };
  for (double mu : {0.1, 1.5}) {
    std::vector<RunData> runs{run(1, 0, haff), run(2, 0, haff), run(1, xi, heated),
                              run(2, xi, heated)};
    for (RunData& r : runs) r.scene.friction->mu = mu;
    LawOptions options;
    options.run_dsmc = false;
    const auto results = check_laws(group_by_scene(runs), options);
    int info = 0, binary = 0;
    for (const LawResult& l : results) {
      if (l.law == "exact_binary_collision") {
        ++info;
        EXPECT_EQ(l.verdict, Verdict::kInfo);
        EXPECT_NE(l.note.find("never separates"), std::string::npos) << l.note;
      }
      if (l.law == "cooling_constant_vs_binary") ++binary;
    }
    EXPECT_EQ(info, mu < 1 ? 0 : 2) << "one row for each ensemble, cooling and heated";
    EXPECT_EQ(binary, mu < 1 ? 1 : 0);
    EXPECT_NO_THROW(law(results, "steady_temperature_vs_ode")) << "the other laws still run";
  }
}
