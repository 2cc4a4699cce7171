// The validator's laws on synthetic ensembles whose truth is known: the comparisons with the
// reduced ODE must carry the error of the k they take from free cooling.
#include <gtest/gtest.h>

#include <cmath>
#include <string>
#include <vector>

#include "cooling_model.hpp"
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
