// granular bench accuracy: what the MD's accuracy costs in time.
//   1. dt: the energy excursion (phi 0.40, mu = 0) and the heated T_s against the smallest dt's
//      (phi 0.10, full model), each against the wall time per unit of simulated time;
//   2. the neighbour-list skin against speed;
//   3. the particle count: T_s and the Sonine coefficient a2 with their errors against the wall
//      time of a run, and the wall time each N needs to resolve a2.
#include "bench_accuracy.hpp"

#include <algorithm>
#include <cmath>
#include <string>
#include <utility>
#include <vector>

#include <fmt/format.h>
#include <omp.h>

#include "bench_md_runs.hpp"
#include "bench_support.hpp"
#include "cli_helpers.hpp"
#include "estimate.hpp"
#include "plot.hpp"
#include "sonine.hpp"

namespace granular::app {
namespace {

// The averaging window of the heated runs: T relaxes with time 1/(1.5 k sqrt(T_s)), about 4 at
// phi = 0.10, so t = 40 is ten relaxation times from T0 = 1, and [40, 160] holds 30 of them.
// That is enough for errors from T's autocorrelation, pooled over runs that share it
// (kinetic::correlated_means: 0.85 to 0.88 of the truth there on AR(1) series), not for 20 block
// averages of 6 time units, which gave 0.58 of the spread of 16 seeds at N = 1000 (README,
// performance).
constexpr double kAverageFrom = 40.0, kAverageTo = 160.0, kSampleEvery = 0.1;

// A heated frictional run from `start`: T and a2 in snapshots every kSampleEvery over
// [kAverageFrom, kAverageTo], and the wall time of the burn-in and of the averaging.
struct SteadyRun {
  std::vector<double> T, a2;
  double burn_in_seconds = 0, averaging_seconds = 0;
};
SteadyRun steady_run(const md::Particles& start, const md::Box& box, double dt) {
  md::Engine engine(start, box, model_physics(Model::kFull, dt));
  SteadyRun run;
  run.burn_in_seconds = seconds_of([&] { engine.run_steps(std::llround(kAverageFrom / dt)); });
  const std::int64_t every = std::llround(kSampleEvery / dt);
  run.averaging_seconds = seconds_of([&] {
    for (std::int64_t s = 0; s < std::llround((kAverageTo - kAverageFrom) / dt); s += every) {
      engine.run_steps(every);  // returns whole-step velocities with zero mean
      const md::Particles& p = engine.particles();
      kinetic::VelocityMoments moments;
      for (std::size_t i = 0; i < p.size(); ++i)
        moments.add(p.vx[i] * p.vx[i] + p.vy[i] * p.vy[i] + p.vz[i] * p.vz[i]);
      run.T.push_back(moments.temperature());
      run.a2.push_back(moments.sonine().a2);
    }
  });
  return run;
}

// The means of one observable of several runs, with errors from one correlation time of all of
// them: the runs differ in dt or N, which leave T's relaxation time and a2's as they are, and a
// single run of 30 correlation times estimates its own only to about 80%.
std::vector<kinetic::CorrelatedMean> pooled_means(const std::vector<SteadyRun>& runs,
                                                  std::vector<double> SteadyRun::*observable) {
  std::vector<std::vector<double>> series;
  for (const SteadyRun& r : runs) series.push_back(r.*observable);
  return kinetic::correlated_means(series);
}

// "T 4.2" and so on: each pooled correlation time in units of time, flagged where the runs
// were too short to find its window (the error is then a lower bound).
std::string correlation_times(
    const std::vector<std::pair<std::string, kinetic::CorrelatedMean>>& estimates) {
  std::string out;
  for (const auto& [name, m] : estimates)
    out += fmt::format("{}{} {:.2f}{}", out.empty() ? "" : ", ", name, m.tau * kSampleEvery,
                       m.window_found ? "" : " (too short a run: the error is a lower bound)");
  return out;
}

// The relative difference a/b - 1 of two independent runs, and its sigma from both errors.
struct RelativeDifference {
  double value, sigma;
};
RelativeDifference relative_difference(const kinetic::CorrelatedMean& a,
                                       const kinetic::CorrelatedMean& b) {
  return {a.value / b.value - 1.0, std::hypot(a.error / a.value, b.error / b.value)};
}

void accuracy_against_dt(const md::Particles& dense, const md::Box& dense_box,
                         const md::Particles& dilute, const md::Box& dilute_box,
                         const std::string& dir) {
  const std::vector<double> dts = {0.002, 0.001, 0.0005, 0.00025, 0.000125};
  std::vector<double> drift, wall;
  std::vector<SteadyRun> heated;
  for (double dt : dts) {
    md::Engine engine(dense, dense_box, model_physics(Model::kConservative, dt));
    const double E0 = engine.kinetic_energy() + engine.potential_energy();
    double worst = 0;
    const double w = seconds_of([&] {
      for (int k = 0; k < 20; ++k) {
        engine.run_steps(std::llround(0.5 / dt));
        worst = std::max(worst, std::abs(engine.kinetic_energy() + engine.potential_energy() - E0));
      }
    });
    drift.push_back(worst / E0 / 10.0);
    wall.push_back(w / 10.0);
    heated.push_back(steady_run(dilute, dilute_box, dt));
    fmt::print(stderr, "bench accuracy: dt {} done\n", dt);
  }
  const auto Ts = pooled_means(heated, &SteadyRun::T);
  BenchTable table({"dt", "energy_excursion_per_time_phi040", "T_s", "T_s_error",
                    "T_s_rel_error_vs_smallest_dt", "its_1_sigma", "wall_s_per_time_phi040"});
  // The fastest dt whose T_s lies within 1% of the smallest dt's, and whether the runs resolve
  // that: each T_s is a run of its own (the kicks differ with dt), so the difference carries
  // both errors.
  std::string fastest = "none";
  bool resolved = false;
  for (std::size_t i = 0; i < dts.size(); ++i) {
    const RelativeDifference d = relative_difference(Ts[i], Ts.back());
    table.add({fmt::format("{}", dts[i]), fmt::format("{:.3g}", drift[i]),
               fmt::format("{:.5f}", Ts[i].value), fmt::format("{:.5f}", Ts[i].error),
               fmt::format("{:+.4f}", d.value), fmt::format("{:.4f}", d.sigma),
               fmt::format("{:.4g}", wall[i])});
    if (fastest == "none" && std::abs(d.value) < 0.01) {
      fastest = fmt::format("{}", dts[i]);
      resolved = std::abs(d.value) + 2.0 * d.sigma < 0.01;
    }
  }
  table.print();
  table.write_csv(dir + "/accuracy_dt.csv");
  fmt::print(
      "fastest dt with T_s within 1% of dt = {}: {} ({}; T_s averaged over t in [{}, {}], N = {}, "
      "phi = 0.10, its error from the integrated autocorrelation time pooled over the dt: {})\n",
      dts.back(), fastest,
      fastest == "none" ? "no dt"
      : resolved        ? "resolved: within 1% by two sigma"
                        : "not resolved: two sigma of the difference reach past 1%",
      kAverageFrom, kAverageTo, dilute.size(), correlation_times({{"T", Ts.front()}}));
  validate::make_figure(
      dir, "accuracy_dt",
      "set datafile separator ','\nset logscale xy\nset xlabel 'wall seconds per unit of simulated "
      "time'\n"
      "set ylabel 'error'\nset key top right\n"
      "plot 'accuracy_dt.csv' u 7:2 w lp pt 7 t 'energy excursion per unit time (phi = 0.40, mu = "
      "0)', "
      "'' u 7:(abs($5)+1e-6):6 w yerrorlines pt 5 t '|T_s error| against the smallest dt, 1 sigma "
      "(phi = 0.10)'");
}

// The fixed skins against 0.15, and the adaptive skin (skin_choice.hpp) that `granular run`
// takes by default, from a first list of 0.15, with its builds' cost inside the timing; on the
// threads `granular run` takes for this N. (Below kParallelPassFrom particles a build runs
// mostly on one thread, so on two a build costs more against a step and the best skin is
// larger than the adaptive one, whose choice may not depend on the thread count.)
void skin_against_speed(const md::Particles& dense, const md::Box& box, const std::string& dir) {
  const int threads = threads_run_takes(dense.size());
  BenchTable skins({"skin", "atom_steps_per_s_phi040", "relative_to_0.15", "relative_to_0.15_min",
                    "relative_to_0.15_max"});
  const std::vector<double> skin_values = {0.05, 0.1, 0.15, 0.2, 0.3, 0.4};
  std::vector<TimedRun> runs;
  for (double s : skin_values)
    runs.push_back({&dense, &box, model_physics(Model::kFull, 0.0005, s), threads, 2000});
  runs.push_back(runs[2]);
  runs.back().physics.adaptive_skin = true;
  const auto rates = interleaved_rates(runs, 5);
  for (std::size_t i = 0; i < runs.size(); ++i) {
    const RatioSpread r = ratio_spread(rates[i], rates[2]);
    skins.add({i < skin_values.size() ? fmt::format("{}", skin_values[i]) : "auto",
               fmt::format("{:.3g}", median(rates[i])), fmt::format("{:.3f}", r.median),
               fmt::format("{:.3f}", r.low), fmt::format("{:.3f}", r.high)});
  }
  skins.print();
  fmt::print("(phi = 0.40, full model, N = {}, {} thread{}, 2000 steps from the relaxed start)\n",
             dense.size(), threads, threads > 1 ? "s" : "");
  skins.write_csv(dir + "/accuracy_skin.csv");
}

// The errors of T_s and a2 fall as 1/sqrt(N t) where samples decorrelate (a snapshot holds N
// velocities; a2's snapshot sigma is 0.73/sqrt(N), kinetic/sonine.hpp), so at a cost per
// atom-step that does not depend on N every N buys the same error per wall second of
// averaging; the burn-in to the steady state, a fixed simulated time, costs more at larger N,
// and a small system runs each atom-step dearer (fewer particles to share a step's fixed costs,
// one thread below kOneThreadBelow as `granular run` chooses). The table shows which N reaches
// a given error soonest, and T_s against the largest N's shows any finite-size bias.
void error_against_particle_count(std::vector<double> sizes, const std::string& dir) {
  constexpr double kA2Target = 1e-3, kDt = 0.0005;
  std::sort(sizes.begin(), sizes.end());  // T_s is compared with the largest N's
  BenchTable table({"particles", "threads", "wall_s", "atom_steps_per_s", "T_s", "T_s_err",
                    "T_s_rel_vs_largest_N", "its_1_sigma", "a2", "a2_err",
                    "wall_s_for_a2_err_1e-3"});
  std::vector<SteadyRun> runs;
  std::vector<int> threads;
  for (double size : sizes) {
    const auto n = static_cast<std::size_t>(size);
    threads.push_back(threads_run_takes(n));
    omp_set_num_threads(threads.back());
    md::Box box;
    const md::Particles start = melted_fluid(n, 0.10, 3, 2000, box);
    runs.push_back(steady_run(start, box, kDt));
    fmt::print(stderr, "bench accuracy: N {} done\n", n);
  }
  const auto Ts = pooled_means(runs, &SteadyRun::T), a2s = pooled_means(runs, &SteadyRun::a2);
  std::size_t cheapest = 0;
  std::vector<double> needed;
  for (std::size_t k = 0; k < sizes.size(); ++k) {
    const SteadyRun& r = runs[k];
    const double wall = r.burn_in_seconds + r.averaging_seconds;
    // The burn-in once, the averaging for as long as the error takes.
    needed.push_back(r.burn_in_seconds +
                     r.averaging_seconds * std::pow(a2s[k].error / kA2Target, 2));
    if (needed[k] < needed[cheapest]) cheapest = k;
    const RelativeDifference d = relative_difference(Ts[k], Ts.back());
    table.add({fmt::format("{:.0f}", sizes[k]), std::to_string(threads[k]),
               fmt::format("{:.2f}", wall),
               fmt::format("{:.3g}", sizes[k] * kAverageTo / kDt / wall),
               fmt::format("{:.5f}", Ts[k].value), fmt::format("{:.5f}", Ts[k].error),
               fmt::format("{:+.4f}", d.value), fmt::format("{:.4f}", d.sigma),
               fmt::format("{:+.5f}", a2s[k].value), fmt::format("{:.5f}", a2s[k].error),
               fmt::format("{:.1f}", needed[k])});
  }
  table.print();
  table.write_csv(dir + "/accuracy_particles.csv");
  fmt::print(
      "(phi = 0.10, full model, dt = {}; averages over t in [{}, {}] after a burn-in from T0 = "
      "1; errors from the integrated autocorrelation times pooled over the N: {}; "
      "wall_s_for_a2_err_1e-3: the burn-in and the averaging lengthened by (a2_err / "
      "1e-3)^2)\ncheapest N to resolve a2 to +-1e-3: {:.0f} ({:.1f} s)\n",
      kDt, kAverageFrom, kAverageTo, correlation_times({{"T", Ts.front()}, {"a2", a2s.front()}}),
      sizes[cheapest], needed[cheapest]);
  validate::make_figure(
      dir, "accuracy_particles",
      "set datafile separator ','\nset logscale xy\nset xlabel 'wall seconds of the run'\n"
      "set ylabel 'error bar'\nset key top right\nset grid\n"
      "plot 'accuracy_particles.csv' u 3:10 w lp pt 7 t 'a_2', "
      "'' u 3:10:(stringcolumn(1)) w labels offset 0,1 notitle, "
      "'' u 3:($6/$5) w lp pt 5 t 'T_s (relative)'");
}

}  // namespace

int bench_accuracy(int particles, int heated_particles, const std::vector<double>& sizes,
                   const std::string& dir) {
  omp_set_num_threads(2);
  md::Box box;
  const md::Particles dense = melted_fluid(static_cast<std::size_t>(particles), 0.40, 2, 2000, box);
  md::Box dilute_box;
  const md::Particles dilute =
      melted_fluid(static_cast<std::size_t>(heated_particles), 0.10, 3, 2000, dilute_box);
  accuracy_against_dt(dense, box, dilute, dilute_box, dir);
  skin_against_speed(dense, box, dir);
  error_against_particle_count(sizes, dir);
  fmt::print(
      "-> {}/accuracy_dt.csv, accuracy_skin.csv, accuracy_particles.csv, accuracy_dt.png, "
      "accuracy_particles.png\n",
      dir);
  return 0;
}

}  // namespace granular::app
