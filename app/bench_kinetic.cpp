// granular bench ode | dsmc | sde: what accuracy costs in time for the kinetic-level solvers
// (dsmc in bench_dsmc.cpp).
#include <cmath>

#include <fmt/format.h>
#include <omp.h>

#include <unistd.h>

#include <CLI/CLI.hpp>

#include "bench_dsmc.hpp"
#include "bench_support.hpp"
#include "cooling_model.hpp"
#include "dry_friction_sde.hpp"
#include "plot.hpp"
#include "temperature_solvers.hpp"

namespace granular::app {
namespace {

// Work-precision (as in the SciML diagrams): for each solver and rtol, the worst relative error
// against the closed form over a heated and a Haff curve (40 log-spaced times each), and the
// wall time per solve (median of repeats).
int bench_ode(const std::string& dir) {
  struct Case {
    kinetic::CoolingModel m;
    double T0, t_end;
  };
  const std::vector<Case> cases = {
      {{0.0625, 0.2}, 1.0, 200.0}, {{0.0, 0.2}, 1.0, 1e4}, {{1e-3, 0.2}, 10.0, 1e3}};
  BenchTable table({"solver", "rtol", "max_rel_error", "microseconds_per_solve"});
  for (const auto& name : kinetic::temperature_solver_names())
    for (int p = 3; p <= 12; ++p) {
      const double rtol = std::pow(10.0, -p);
      const auto solver = kinetic::make_temperature_solver(name, rtol);
      double worst = 0;
      std::vector<double> times_us;
      for (int rep = 0; rep < 5; ++rep) {
        double total = 0;
        for (const Case& c : cases) {
          std::vector<double> t;
          for (int i = 0; i < 40; ++i) t.push_back(c.t_end * std::pow(1e-4, (39 - i) / 39.0));
          std::vector<double> T;
          total += seconds_of([&] { T = solver->solve(c.m, c.T0, t); });
          const kinetic::ClosedForm exact(c.m, c.T0);
          for (std::size_t i = 0; i < t.size(); ++i)
            worst = std::max(worst, std::abs(T[i] / exact.temperature(t[i]) - 1));
        }
        times_us.push_back(total / cases.size() * 1e6);
      }
      table.add({name, fmt::format("{:.0e}", rtol), fmt::format("{:.3g}", worst + 1e-17),
                 fmt::format("{:.4g}", median(times_us))});
      if (name == "closed-form") break;  // tolerance-free
    }
  table.print();
  table.write_csv(dir + "/ode_work_precision.csv");
  validate::make_figure(
      dir, "ode_work_precision",
      "set datafile separator ','\nset logscale xy\nset xlabel 'max relative error against the "
      "closed form'\n"
      "set ylabel 'microseconds per solve'\nset key top right\n"
      "plot for [s in 'cvode-bdf cvode-adams odeint-dopri5 odeint-rosenbrock4 closed-form'] "
      "'ode_work_precision.csv' u (strcol(1) eq s ? $3 : 1/0):4 w lp pt 7 t s");
  fmt::print("-> {}/ode_work_precision.csv, ode_work_precision.png\n", dir);
  return 0;
}

// SDE: the bias of each scheme against dt, at fixed statistics (Delta = D = 1).
int bench_sde(const std::string& dir) {
  BenchTable table({"dims", "scheme", "dt", "mean_v2", "err", "rel_bias", "mean_speed", "err",
                    "rel_bias", "wall_s"});
  for (int dims : {1, 3})
    for (auto scheme : {kinetic::SdeScheme::kEulerMaruyama, kinetic::SdeScheme::kProximalSplitting})
      for (double dt : {0.04, 0.02, 0.01, 0.005, 0.0025}) {
        kinetic::SdeRunSpec run;
        run.walkers = 20000;
        run.dt = dt;
        run.sample_time = 40;
        run.block = 5;
        run.scheme = scheme;
        const kinetic::DryFrictionSde model{dims, 1.0, 1.0};
        kinetic::SdeStatistics s;
        const double wall = seconds_of([&] { s = kinetic::simulate(model, run); });
        const auto x = kinetic::exact(model);
        table.add({std::to_string(dims),
                   scheme == kinetic::SdeScheme::kEulerMaruyama ? "euler-maruyama" : "proximal",
                   fmt::format("{}", dt), fmt::format("{:.5f}", s.mean_v2.value),
                   fmt::format("{:.5f}", s.mean_v2.error),
                   fmt::format("{:+.4f}", s.mean_v2.value / x.mean_v2 - 1),
                   fmt::format("{:.5f}", s.mean_speed.value),
                   fmt::format("{:.5f}", s.mean_speed.error),
                   fmt::format("{:+.4f}", s.mean_speed.value / x.mean_speed - 1),
                   fmt::format("{:.2f}", wall)});
      }
  table.print();
  table.write_csv(dir + "/sde_bias.csv");
  fmt::print("-> {}/sde_bias.csv\n", dir);
  return 0;
}

}  // namespace

void add_kinetic_benchmarks(CLI::App& bench, std::function<void(std::function<int()>)> set) {
  auto out = std::make_shared<std::string>("runs/bench");
  struct Verb {
    const char* name;
    const char* help;
    int (*run)(const std::string&);
  };
  for (const Verb& v :
       {Verb{"ode", "work-precision of the temperature-ODE solvers", bench_ode},
        Verb{"dsmc", "DSMC collisions/s and the a2 error bar and step bias against wall time",
             bench_dsmc},
        Verb{"sde", "dry-friction SDE: bias against dt for each scheme", bench_sde}}) {
    auto* cmd = bench.add_subcommand(v.name, v.help);
    cmd->add_option("-o,--output", *out, "output directory");
    cmd->callback([=] {
      set([=] {
        prepare_bench_directory(*out);
        return v.run(*out);
      });
    });
  }
}

}  // namespace granular::app
