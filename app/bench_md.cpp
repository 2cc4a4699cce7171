// granular bench md | md-memory | accuracy: MD throughput as ratios, and accuracy against cost.
#include <algorithm>
#include <cmath>
#include <cstdio>

#include <fmt/format.h>
#include <omp.h>

#include <unistd.h>

#include <CLI/CLI.hpp>

#include "bench_support.hpp"
#include "cli_helpers.hpp"
#include "estimate.hpp"
#include "initial_state.hpp"
#include "plot.hpp"

namespace granular::app {
namespace {

// The conservative model (mu = 0, no heating), the full model (friction and heating), and the
// full model with the friction's work booked, as a scene that names thermo runs it.
enum class Model { kConservative, kFull, kFullBooked };

const char* model_name(Model m) {
  switch (m) {
    case Model::kConservative:
      return "conservative";
    case Model::kFull:
      return "full";
    case Model::kFullBooked:
      return "full+books";
  }
  return "";
}

md::Physics model_physics(Model model, double dt = 0.0005, double skin = 0.15) {
  md::Physics ph;
  ph.dt = dt;
  ph.skin = skin;
  if (model != Model::kConservative) ph.mu = 0.1, ph.xi = 0.25;
  ph.book_friction_work = model == Model::kFullBooked;
  return ph;
}

// One timed configuration: `steps` steps of a fresh engine from `start` on `threads` threads.
struct TimedRun {
  const md::Particles* start;
  const md::Box* box;
  md::Physics physics;
  int threads;
  int steps;
  md::Engine::SweptSteps sweeping = md::Engine::SweptSteps::kBySize;
};

// Atom-steps per second of each run in each of `rounds` rounds: rates[run][round]. The runs take
// turns within a round (forward in even rounds, backward in odd ones), so that the runs a ratio
// compares were timed seconds apart: this machine has slow phases in which every code slows by a
// quarter to a half, and runs timed one configuration after another put those phases into the
// ratios. A ratio is then taken within each round and its median over the rounds reported.
std::vector<std::vector<double>> interleaved_rates(const std::vector<TimedRun>& runs, int rounds) {
  std::vector<std::vector<double>> rates(runs.size());
  for (int round = 0; round < rounds; ++round) {
    fmt::print(stderr, "  round {} of {}\n", round + 1, rounds);
    for (std::size_t k = 0; k < runs.size(); ++k) {
      const std::size_t i = round % 2 ? runs.size() - 1 - k : k;
      const TimedRun& run = runs[i];
      omp_set_num_threads(run.threads);
      md::Engine engine(*run.start, *run.box, run.physics);
      engine.set_swept_steps(run.sweeping);
      engine.run_steps(10);  // first rebuilds and page faults out of the timing
      const double s = seconds_of([&] { engine.run_steps(run.steps); });
      rates[i].push_back(static_cast<double>(run.start->size()) * run.steps / s);
    }
  }
  return rates;
}

// The median over the rounds of rates a[round] / b[round], and its smallest and largest.
struct RatioSpread {
  double median, low, high;
};
RatioSpread ratio_spread(const std::vector<double>& a, const std::vector<double>& b) {
  std::vector<double> r;
  for (std::size_t k = 0; k < a.size(); ++k) r.push_back(a[k] / b[k]);
  return {median(r), *std::min_element(r.begin(), r.end()), *std::max_element(r.begin(), r.end())};
}

// Peak RSS of a child process that holds one engine of n particles (full model with its books,
// the most it holds; phi = 0.40).
double child_bytes_per_particle(std::size_t n) {
  const std::string cmd =
      fmt::format("/proc/{}/exe bench md-memory --particles {} 2>/dev/null", getpid(), n);
  FILE* pipe = popen(cmd.c_str(), "r");
  if (!pipe) return NAN;
  double bytes = NAN;
  if (std::fscanf(pipe, "%lf", &bytes) != 1) bytes = NAN;
  pclose(pipe);
  return bytes / static_cast<double>(n);
}

int bench_md(std::vector<double> sizes, int repeats, const std::string& dir) {
  std::sort(sizes.begin(), sizes.end());  // the cost is relative to the smallest
  BenchTable table({"phi", "N", "model", "threads", "atom_steps_per_s", "full/conservative",
                    "full/conservative_min", "full/conservative_max", "2T/1T", "2T/1T_min",
                    "2T/1T_max", "cost_vs_smallest_N"});
  const std::vector<Model> models = {Model::kConservative, Model::kFull, Model::kFullBooked};
  const std::vector<int> thread_counts = {1, 2};
  auto fmt_ratio = [](double r) { return fmt::format("{:.3f}", r); };
  // At the largest N, if the engine sweeps there, each run also with separate passes.
  const bool sweeps = sizes.back() >= static_cast<double>(md::Engine::kSweptStepsFrom);
  BenchTable sweep_table(
      {"phi", "N", "model", "threads", "swept/passes", "swept/passes_min", "swept/passes_max"});
  for (double phi : {0.10, 0.40}) {
    // Every N, model and thread count of one phi takes its turn in each round, so the ratios
    // across N are interleaved too. The starts: 2000 steps (t = 1, a few collisions per
    // particle) so that every N is timed as a collided fluid.
    std::vector<md::Box> boxes(sizes.size());
    std::vector<md::Particles> starts;
    for (std::size_t s = 0; s < sizes.size(); ++s)
      starts.push_back(melted_fluid(static_cast<std::size_t>(sizes[s]), phi, 1, 2000, boxes[s]));
    std::vector<TimedRun> runs;
    auto index = [&](std::size_t s, std::size_t m, std::size_t t) {
      return (s * models.size() + m) * thread_counts.size() + t;
    };
    for (std::size_t s = 0; s < sizes.size(); ++s)
      for (Model m : models)
        for (int t : thread_counts)
          runs.push_back({&starts[s], &boxes[s], model_physics(m), t,
                          std::max(100, static_cast<int>(3e7 / sizes[s]))});
    const std::size_t passes_from = runs.size(), largest = sizes.size() - 1;
    if (sweeps)
      for (std::size_t m = 0; m < models.size(); ++m)
        for (std::size_t t = 0; t < thread_counts.size(); ++t) {
          TimedRun passes = runs[index(largest, m, t)];
          passes.sweeping = md::Engine::SweptSteps::kNever;
          runs.push_back(passes);
        }
    fmt::print(stderr, "bench md: phi {:.2f}, {} rounds of {} runs\n", phi, repeats, runs.size());
    const auto rates = interleaved_rates(runs, repeats);
    for (std::size_t s = 0; s < sizes.size(); ++s)
      for (std::size_t m = 0; m < models.size(); ++m)
        for (std::size_t t = 0; t < thread_counts.size(); ++t) {
          const auto& own = rates[index(s, m, t)];
          std::vector<std::string> row = {
              fmt::format("{:.2f}", phi), fmt::format("{:.0f}", sizes[s]), model_name(models[m]),
              std::to_string(thread_counts[t]), fmt::format("{:.3g}", median(own))};
          auto add_spread = [&](bool applies, const std::vector<double>& base) {
            const RatioSpread r = applies ? ratio_spread(own, base) : RatioSpread{NAN, NAN, NAN};
            for (double v : {r.median, r.low, r.high}) row.push_back(applies ? fmt_ratio(v) : "");
          };
          add_spread(m > 0, rates[index(s, 0, t)]);
          add_spread(t > 0, rates[index(s, m, 0)]);
          row.push_back(fmt_ratio(ratio_spread(rates[index(0, m, t)], own).median));
          table.add(row);
          if (sweeps && s == largest) {
            const RatioSpread r =
                ratio_spread(own, rates[passes_from + m * thread_counts.size() + t]);
            sweep_table.add({fmt::format("{:.2f}", phi), fmt::format("{:.0f}", sizes[s]),
                             model_name(models[m]), std::to_string(thread_counts[t]),
                             fmt_ratio(r.median), fmt_ratio(r.low), fmt_ratio(r.high)});
          }
        }
  }
  table.print();
  table.write_csv(dir + "/md.csv");
  if (sweeps) {
    fmt::print(
        "steps as one sweep over the slabs (the default from N = {}) against separate passes, "
        "the same bits:\n",
        md::Engine::kSweptStepsFrom);
    sweep_table.print();
    sweep_table.write_csv(dir + "/md_sweep.csv");
  }
  const double n_max = sizes.back();
  fmt::print(
      "peak memory at N = {:.0f} (full model with books, phi = 0.40, own process): {:.0f} "
      "bytes/particle\n",
      n_max, child_bytes_per_particle(static_cast<std::size_t>(n_max)));
  fmt::print(
      "(atom_steps_per_s: the median over {} rounds, in each of which every configuration ran "
      "once; full/conservative, 2T/1T and cost_vs_smallest_N (time per atom-step relative to the "
      "smallest N): medians of the ratios within each round, with their extremes; full+books: "
      "the friction's work booked, as with [observe] thermo_every)\n-> {}/md.csv{}\n",
      repeats, dir, sweeps ? ", md_sweep.csv" : "");
  return 0;
}

// Only the production engine lives in this process: the lattice is built in place (no melt engine
// beside it), then stepped, so the peak is what a run of n particles holds.
int bench_md_memory(std::size_t n) {
  const md::Box box(std::cbrt(static_cast<double>(n) * M_PI / 6.0 / 0.40));
  md::Particles start = md::fcc_lattice(n, box, 1);
  md::assign_equal_speeds(start, 1.0, 1);
  md::Engine engine(std::move(start), box, model_physics(Model::kFullBooked));
  engine.run_steps(50);
  fmt::print("{:.0f}\n", peak_rss_bytes());
  return 0;
}

// T averaged over [from, to] of a heated frictional run, with its error from 20 block averages
// (blocks of 6 time units over [40, 160], against T's relaxation time 1/(1.5 k sqrt(T_s)), about
// 4 at phi = 0.10).
kinetic::Estimate steady_temperature(const md::Particles& start, const md::Box& box, double dt,
                                     double from, double to) {
  md::Engine engine(start, box, model_physics(Model::kFull, dt));
  engine.run_steps(std::llround(from / dt));
  const std::int64_t every = std::llround(0.1 / dt);
  std::vector<double> series;
  for (std::int64_t s = 0; s < std::llround((to - from) / dt); s += every) {
    engine.run_steps(every);
    series.push_back(2.0 * engine.kinetic_energy() / 3.0);
  }
  return kinetic::block_average(series, 20);
}

int bench_accuracy(int particles, const std::string& dir) {
  omp_set_num_threads(2);
  md::Box box;
  const md::Particles dense = melted_fluid(static_cast<std::size_t>(particles), 0.40, 2, 2000, box);
  md::Box dilute_box;
  const md::Particles dilute =
      melted_fluid(static_cast<std::size_t>(particles), 0.10, 3, 2000, dilute_box);
  const std::vector<double> dts = {0.002, 0.001, 0.0005, 0.00025, 0.000125};
  constexpr double kAverageFrom = 40.0, kAverageTo = 160.0;
  std::vector<double> drift, wall;
  std::vector<kinetic::Estimate> Ts;
  for (double dt : dts) {
    md::Engine engine(dense, box, model_physics(Model::kConservative, dt));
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
    Ts.push_back(steady_temperature(dilute, dilute_box, dt, kAverageFrom, kAverageTo));
    fmt::print(stderr, "bench accuracy: dt {} done\n", dt);
  }
  BenchTable table({"dt", "energy_excursion_per_time_phi040", "T_s", "T_s_error",
                    "T_s_rel_error_vs_smallest_dt", "its_1_sigma", "wall_s_per_time_phi040"});
  // The fastest dt whose T_s lies within 1% of the smallest dt's, and whether the runs resolve
  // that: each T_s is a run of its own (the kicks differ with dt), so the difference carries
  // both errors.
  std::string fastest = "none";
  bool resolved = false;
  const kinetic::Estimate& reference = Ts.back();
  for (std::size_t i = 0; i < dts.size(); ++i) {
    const double err = Ts[i].value / reference.value - 1.0;
    const double sigma = std::hypot(Ts[i].error / Ts[i].value, reference.error / reference.value);
    table.add({fmt::format("{}", dts[i]), fmt::format("{:.3g}", drift[i]),
               fmt::format("{:.5f}", Ts[i].value), fmt::format("{:.5f}", Ts[i].error),
               fmt::format("{:+.4f}", err), fmt::format("{:.4f}", sigma),
               fmt::format("{:.4g}", wall[i])});
    if (fastest == "none" && std::abs(err) < 0.01) {
      fastest = fmt::format("{}", dts[i]);
      resolved = std::abs(err) + 2.0 * sigma < 0.01;
    }
  }
  table.print();
  table.write_csv(dir + "/accuracy_dt.csv");
  fmt::print(
      "fastest dt with T_s within 1% of dt = {}: {} ({}; T_s averaged over t in [{}, {}], N = {}, "
      "phi = 0.10, its error from 20 block averages)\n",
      dts.back(), fastest,
      fastest == "none" ? "no dt"
      : resolved        ? "resolved: within 1% by two sigma"
                        : "not resolved: two sigma of the difference reach past 1%",
      kAverageFrom, kAverageTo, particles);
  BenchTable skins({"skin", "atom_steps_per_s_phi040", "relative_to_0.15", "relative_to_0.15_min",
                    "relative_to_0.15_max"});
  const std::vector<double> skin_values = {0.05, 0.1, 0.15, 0.2, 0.3, 0.4};
  std::vector<TimedRun> runs;
  for (double s : skin_values)
    runs.push_back({&dense, &box, model_physics(Model::kFull, 0.0005, s), 2, 2000});
  const auto rates = interleaved_rates(runs, 5);
  for (std::size_t i = 0; i < skin_values.size(); ++i) {
    const RatioSpread r = ratio_spread(rates[i], rates[2]);
    skins.add({fmt::format("{}", skin_values[i]), fmt::format("{:.3g}", median(rates[i])),
               fmt::format("{:.3f}", r.median), fmt::format("{:.3f}", r.low),
               fmt::format("{:.3f}", r.high)});
  }
  skins.print();
  skins.write_csv(dir + "/accuracy_skin.csv");
  validate::make_figure(
      dir, "accuracy_dt",
      "set datafile separator ','\nset logscale xy\nset xlabel 'wall seconds per unit of simulated "
      "time'\n"
      "set ylabel 'error'\nset key top right\n"
      "plot 'accuracy_dt.csv' u 7:2 w lp pt 7 t 'energy excursion per unit time (phi = 0.40, mu = "
      "0)', "
      "'' u 7:(abs($5)+1e-6):6 w yerrorlines pt 5 t '|T_s error| against the smallest dt, 1 sigma "
      "(phi = 0.10)'");
  fmt::print("-> {}/accuracy_dt.csv, accuracy_skin.csv, accuracy_dt.png\n", dir);
  return 0;
}

// The divergent core: the smallest head-on relative speed w_max at which one velocity-Verlet
// step carries a pair inside R1 (head-on is the worst case), for each dt. In a Maxwellian gas the
// normal relative speed at collision has P(g_n > w) = exp(-w^2 / (4T)) (flux-weighted, reduced
// mass m/2), so a run of C collisions stays clear of the core with 99% probability up to
// T_safe = w_max^2 / (4 ln(100 C)).
bool head_on_enters_core(double w, double dt) {
  md::Particles p(2);
  p.x = {5.0, 6.1}, p.y = {5.0, 5.0}, p.z = {5.0, 5.0};
  p.vx = {0.5 * w, -0.5 * w};
  md::Physics physics;
  physics.dt = dt;
  try {
    md::Engine engine(std::move(p), md::Box(12.0), physics);
    engine.run_steps(std::llround(1.0 / (w * dt)) + 100);
  } catch (const md::NumericalError&) {
    return true;
  }
  return false;
}

int bench_core(const std::string& dir) {
  BenchTable table({"dt", "w_max_head_on", "T_safe_1e6_collisions", "T_safe_1e9_collisions"});
  for (double dt : {0.002, 0.001, 0.0005, 0.00025, 0.000125}) {
    double lo = 1.0, hi = 1e4;  // bisect on w: lo never enters, hi does
    while (!head_on_enters_core(hi, dt)) hi *= 2;
    for (int it = 0; it < 40 && hi / lo > 1.001; ++it) {
      const double mid = std::sqrt(lo * hi);
      (head_on_enters_core(mid, dt) ? hi : lo) = mid;
    }
    table.add({fmt::format("{}", dt), fmt::format("{:.4g}", lo),
               fmt::format("{:.3g}", lo * lo / (4 * std::log(1e8))),
               fmt::format("{:.3g}", lo * lo / (4 * std::log(1e11)))});
  }
  table.print();
  table.write_csv(dir + "/core_safety.csv");
  fmt::print(
      "(a run of C collisions avoids the core with 99% probability below T_safe = w_max^2 / (4 "
      "ln(100 C)))\n");
  return 0;
}

}  // namespace

void add_md_benchmarks(CLI::App& bench, std::function<void(std::function<int()>)> set) {
  auto* md = bench.add_subcommand("md",
                                  "MD atom-steps/s: phi, N, conservative vs full model (with and "
                                  "without books), 1 and 2 threads");
  auto sizes = std::make_shared<std::string>("4000,32000,350000");
  auto repeats = std::make_shared<int>(5);
  auto out = std::make_shared<std::string>("runs/bench");
  md->add_option("--sizes", *sizes, "particle numbers, a,b,c");
  md->add_option("--repeats", *repeats,
                 "rounds, in each of which every configuration runs once (medians are reported)")
      ->check(CLI::Range(1, 99));
  md->add_option("-o,--output", *out, "output directory");
  md->callback([=] {
    set([=] {
      prepare_bench_directory(*out);
      return bench_md(parse_value_list(*sizes, "--sizes"), *repeats, *out);
    });
  });
  auto* memory = bench.add_subcommand("md-memory", "peak RSS of one engine (used by bench md)");
  auto n = std::make_shared<std::size_t>(350000);
  memory->add_option("--particles", *n, "particles");
  memory->callback([=] { set([=] { return bench_md_memory(*n); }); });
  auto* core = bench.add_subcommand(
      "core", "the divergent core: the temperature up to which each dt is safe");
  core->add_option("-o,--output", *out, "output directory");
  core->callback([=] {
    set([=] {
      prepare_bench_directory(*out);
      return bench_core(*out);
    });
  });
  auto* accuracy = bench.add_subcommand(
      "accuracy", "MD error against wall time: dt and the neighbour-list skin");
  auto particles = std::make_shared<int>(4000);
  accuracy->add_option("--particles", *particles, "particles");
  accuracy->add_option("-o,--output", *out, "output directory");
  accuracy->callback([=] {
    set([=] {
      prepare_bench_directory(*out);
      return bench_accuracy(*particles, *out);
    });
  });
}

}  // namespace granular::app
