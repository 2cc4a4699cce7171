// granular bench dsmc: what the DSMC's accuracy costs in time (e = 0.8, white noise, one core).
//   1. the a2 error bar against wall time, for N = 1e4 and 1e5 and three run lengths each;
//   2. the step's bias, dt from 0.01 to 1 mean free time, in the symmetric and the plain
//      end-of-step readout (DsmcParams::symmetric_readout);
//   3. where the time goes: collisions/s and candidates per collision by heating and sampling.
#include <cmath>

#include <fmt/format.h>

#include "bench_support.hpp"
#include "dsmc.hpp"
#include "plot.hpp"
#include "sonine.hpp"

namespace granular::app {
namespace {

constexpr double kRestitution = 0.8;

kinetic::DsmcParams heated_gas(std::int64_t particles, double dt, double time) {
  kinetic::DsmcParams p;
  p.particles = particles;
  p.restitution = kRestitution;
  p.xi = 0.25;
  p.dt = dt;
  p.time = time;
  p.burn_in = 20;
  return p;
}

// The error bar falls as 1/sqrt(wall time) once a run is long against a2's correlation time (a
// few mean free times), whatever N: the figure shows both N on one line, and the time to reach
// +-2e-4 follows from any point.
void error_against_wall_time(const std::string& dir) {
  BenchTable table({"particles", "dt_mft", "time_mft", "wall_s", "collisions_per_s", "a2", "a2_err",
                    "T_s", "T_s_err", "wall_s_for_a2_err_2e-4"});
  for (const std::int64_t n : {10000, 100000})
    for (const double collisions : {5e6, 2e7, 8e7}) {
      // Collisions per mean free time: N/2.
      const double time = 20 + 2 * collisions / static_cast<double>(n);
      const auto r = kinetic::run_dsmc(heated_gas(n, 0.01, time), {kRestitution});
      const double needed = r.wall_seconds * std::pow(r.a2.error / 2e-4, 2);
      table.add({std::to_string(n), "0.01", fmt::format("{:.0f}", time),
                 fmt::format("{:.2f}", r.wall_seconds),
                 fmt::format("{:.3g}", r.collisions / r.wall_seconds),
                 fmt::format("{:.5f}", r.a2.value), fmt::format("{:.5f}", r.a2.error),
                 fmt::format("{:.5f}", r.temperature.value),
                 fmt::format("{:.5f}", r.temperature.error), fmt::format("{:.2f}", needed)});
      fmt::print(stderr, "bench dsmc: N {} time {:.0f} done\n", n, time);
    }
  table.print();
  table.write_csv(dir + "/dsmc_error_vs_wall.csv");
  validate::make_figure(
      dir, "dsmc_error_vs_wall",
      "set datafile separator ','\nset logscale xy\nset xlabel 'wall time (s, one core)'\n"
      "set ylabel 'error bar of a_2'\nset format y '%g'\nset key top right\nset grid\n"
      "plot 'dsmc_error_vs_wall.csv' u ($1 == 10000 ? $4 : 1/0):7 w lp pt 7 t 'N = 10^4', "
      "'' u ($1 == 100000 ? $4 : 1/0):7 w lp pt 5 t 'N = 10^5', 2e-4 w l dt 2 t '2e-4'");
  fmt::print("-> {}/dsmc_error_vs_wall.csv, dsmc_error_vs_wall.png\n", dir);
}

// The same statistics (N = 1e4, 4000 mean free times) at every step: the bias against the
// finest step's symmetric readout, in sigma of the difference. The plain readout's T_s sits
// xi^2 dt / 2 low (the sawtooth's half height); the symmetric one's bias is O(dt^2).
void step_bias(const std::string& dir) {
  BenchTable table({"dt_mft", "readout", "wall_s", "collisions_per_s", "a2", "a2_err", "a2_bias",
                    "T_s", "T_s_err", "T_s_rel_bias", "T_s_bias_sigma"});
  kinetic::DsmcResult reference;
  for (const double dt : {0.01, 0.05, 0.2, 1.0})
    for (const bool symmetric : {true, false}) {
      kinetic::DsmcParams p = heated_gas(10000, dt, 4000);
      p.sample_every = std::max(1.0, dt);
      p.symmetric_readout = symmetric;
      const auto r = kinetic::run_dsmc(p, {kRestitution});
      if (dt == 0.01 && symmetric) reference = r;
      const double dT = r.temperature.value - reference.temperature.value;
      const double sigma = std::hypot(r.temperature.error, reference.temperature.error);
      table.add({fmt::format("{}", dt), symmetric ? "symmetric" : "end-of-step",
                 fmt::format("{:.2f}", r.wall_seconds),
                 fmt::format("{:.3g}", r.collisions / r.wall_seconds),
                 fmt::format("{:.5f}", r.a2.value), fmt::format("{:.5f}", r.a2.error),
                 fmt::format("{:+.5f}", r.a2.value - reference.a2.value),
                 fmt::format("{:.5f}", r.temperature.value),
                 fmt::format("{:.5f}", r.temperature.error),
                 fmt::format("{:+.5f}", dT / reference.temperature.value),
                 fmt::format("{:+.1f}", sigma > 0 ? dT / sigma : 0.0)});
      fmt::print(stderr, "bench dsmc: dt {} {} done\n", dt, symmetric ? "symmetric" : "plain");
    }
  table.print();
  table.write_csv(dir + "/dsmc_step_bias.csv");
  validate::make_figure(
      dir, "dsmc_step_bias",
      "set datafile separator ','\nset logscale x\nset xlabel 'dt (mean free times)'\n"
      "set ylabel 'relative bias of T_s'\nset key bottom left\nset grid\n"
      "plot 'dsmc_step_bias.csv' u (strcol(2) eq 'symmetric' ? $1 : 1/0):10:($9/$8) w yerrorbars "
      "pt 7 t 'symmetric readout', '' u (strcol(2) eq 'end-of-step' ? $1 : 1/0):10:($9/$8) w "
      "yerrorbars pt 5 t 'end of step'");
  fmt::print("(e = {}, white noise, N = 1e4, 4000 mean free times; second Sonine a2 = {:.5f})\n",
             kRestitution, kinetic::second_sonine_white_noise(kRestitution).a2);
  fmt::print("-> {}/dsmc_step_bias.csv, dsmc_step_bias.png\n", dir);
}

// Where the time goes (N = 1e5, dt = 0.01): the lazy white noise draws three normals per
// molecule at every candidate; free cooling (HCS) draws none. Samples cost a pass over the gas.
void cost_by_heating(const std::string& dir) {
  BenchTable table({"heating", "sample_every_mft", "collisions_per_s", "candidates_per_collision"});
  for (const bool heated : {true, false})
    for (const double every : {1.0, 5.0}) {
      kinetic::DsmcParams p = heated_gas(100000, 0.01, 400);  // >= 40 samples at every = 5
      p.heating = heated ? kinetic::DsmcHeating::kWhiteNoise : kinetic::DsmcHeating::kNone;
      p.sample_every = every;
      const auto r = kinetic::run_dsmc(p, {kRestitution});
      table.add({heated ? "white-noise" : "none (HCS)", fmt::format("{}", every),
                 fmt::format("{:.3g}", r.collisions / r.wall_seconds),
                 fmt::format("{:.2f}", static_cast<double>(r.candidates) / r.collisions)});
    }
  table.print();
  table.write_csv(dir + "/dsmc_cost.csv");
  fmt::print("-> {}/dsmc_cost.csv\n", dir);
}

}  // namespace

int bench_dsmc(const std::string& dir) {
  error_against_wall_time(dir);
  step_bias(dir);
  cost_by_heating(dir);
  return 0;
}

}  // namespace granular::app
