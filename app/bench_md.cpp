// granular bench md | md-memory | core: MD throughput as ratios, peak memory, and the divergent
// core's safe temperature per dt; `bench accuracy` is registered here too (bench_accuracy.cpp).
#include <algorithm>
#include <cmath>
#include <cstdio>

#include <fmt/format.h>

#include <unistd.h>

#include <CLI/CLI.hpp>

#include "ars_blocks.hpp"
#include "bench_accuracy.hpp"
#include "bench_md_ceiling.hpp"
#include "bench_md_memory.hpp"
#include "bench_md_runs.hpp"
#include "bench_md_targets.hpp"
#include "bench_support.hpp"
#include "cli_helpers.hpp"
#include "heating_group.hpp"
#include "initial_state.hpp"
#include "openmp_runtime.hpp"
#include "simd_lanes.hpp"

namespace granular::app {
namespace {

int bench_md(std::vector<double> sizes, int repeats, const BenchSkin& skin,
             const std::string& dir) {
  std::sort(sizes.begin(), sizes.end());  // the cost is relative to the smallest
  BenchTable table({"phi", "N", "model", "threads", "atom_steps_per_s", "first_skin",
                    "full/conservative", "full/conservative_min", "full/conservative_max", "2T/1T",
                    "2T/1T_min", "2T/1T_max", "cost_vs_smallest_N"});
  const std::vector<Model> models = {Model::kConservative, Model::kFull, Model::kFullBooked};
  const std::vector<int> thread_counts = {1, 2};
  auto fmt_ratio = [](double r) { return fmt::format("{:.3f}", r); };
  // The targets: full/conservative and 2T/1T from N = 32000, the cost flat from the
  // smallest N to the largest, the memory.
  constexpr double kTargetsFrom = 32000;
  // Every N is timed over the same simulated time, 100 steps after 10 (TimedRun): about what
  // 3e7 atom-steps, a configuration's share, are at N = 350000.
  constexpr int kWindowSteps = 100;
  TargetTally targets;
  // At the largest N, if the engine sweeps there, each run also with separate passes.
  const bool sweeps = sizes.back() >= static_cast<double>(md::Engine::kSweptStepsFrom);
  BenchTable sweep_table(
      {"phi", "N", "model", "threads", "swept/passes", "swept/passes_min", "swept/passes_max"});
  // There also the conservative model two steps to a sweep against one, on each thread count
  // (by default pairs run on one thread only: Engine::PairedSteps).
  BenchTable pair_table({"phi", "N", "model", "threads", "paired/one_step", "paired/one_step_min",
                         "paired/one_step_max"});
  // The cost a user meets: each N at the thread count `granular run` takes for it (one below
  // kOneThreadBelow, else the most timed here), against the smallest N at its own.
  BenchTable run_cost_table({"phi", "N", "model", "threads", "cost_vs_smallest_N",
                             "cost_vs_smallest_N_min", "cost_vs_smallest_N_max"});
  // At the smallest N from kTargetsFrom, one-thread processes pinned to the two CPUs, alone and
  // side by side: the ceiling the machine gives 2T/1T in this run (bench_md_ceiling.hpp).
  const std::vector<int> cpus = first_two_cpus();
  const auto ceiling_at =
      cpus.size() < 2
          ? sizes.end()
          : std::find_if(sizes.begin(), sizes.end(), [&](double n) { return n >= kTargetsFrom; });
  CeilingTable ceiling_table(cpus);
  auto run_threads = [&](double n) {  // as an index into thread_counts
    const int threads = threads_run_takes(static_cast<std::size_t>(n));
    return static_cast<std::size_t>(std::find(thread_counts.begin(), thread_counts.end(), threads) -
                                    thread_counts.begin());
  };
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
      for (Model m : models) {
        md::Physics ph = model_physics(m, 0.0005, skin.first);
        if (skin.adaptive) {
          ph.skin = settled_skin(starts[s], boxes[s], ph);
          ph.adaptive_skin = true;
        }
        // About 3e7 atom-steps a configuration, in windows of kWindowSteps (TimedRun).
        const int windows =
            std::max(1, static_cast<int>(std::lround(3e7 / kWindowSteps / sizes[s])));
        for (int t : thread_counts)
          runs.push_back({&starts[s], &boxes[s], ph, t, kWindowSteps, windows});
      }
    const std::size_t passes_from = runs.size(), largest = sizes.size() - 1;
    if (sweeps)
      for (std::size_t m = 0; m < models.size(); ++m)
        for (std::size_t t = 0; t < thread_counts.size(); ++t) {
          TimedRun passes = runs[index(largest, m, t)];
          passes.sweeping = md::Engine::SweptSteps::kNever;
          runs.push_back(passes);
        }
    const std::size_t pairs_from = runs.size();  // paired then one-step, per thread count
    if (sweeps)
      for (std::size_t t = 0; t < thread_counts.size(); ++t)
        for (auto pairing : {md::Engine::PairedSteps::kAlways, md::Engine::PairedSteps::kNever}) {
          TimedRun run = runs[index(largest, 0, t)];
          run.pairing = pairing;
          runs.push_back(run);
        }
    // And frictional free cooling with its books, swept then with passes, per thread count: the
    // other way a step finishes blocks in its sweep (Engine::advance_booked_swept).
    const std::size_t cooling_from = runs.size();
    if (sweeps) {
      md::Physics cooling = model_physics(Model::kCoolingBooked, 0.0005, skin.first);
      if (skin.adaptive) {
        cooling.skin = settled_skin(starts[largest], boxes[largest], cooling);
        cooling.adaptive_skin = true;
      }
      for (int t : thread_counts)
        for (auto sweeping : {md::Engine::SweptSteps::kBySize, md::Engine::SweptSteps::kNever}) {
          TimedRun run = runs[index(largest, 0, 0)];
          run.physics = cooling;
          run.threads = t;
          run.sweeping = sweeping;
          runs.push_back(run);
        }
    }
    fmt::print(stderr, "bench md: phi {:.2f}, {} rounds of {} runs\n", phi, repeats, runs.size());
    const auto rates = interleaved_rates(runs, repeats);
    double conservative_2t_at_ceiling = NAN;
    for (std::size_t s = 0; s < sizes.size(); ++s)
      for (std::size_t m = 0; m < models.size(); ++m)
        for (std::size_t t = 0; t < thread_counts.size(); ++t) {
          const auto& own = rates[index(s, m, t)];
          std::vector<std::string> row = {fmt::format("{:.2f}", phi),
                                          fmt::format("{:.0f}", sizes[s]),
                                          model_name(models[m]),
                                          std::to_string(thread_counts[t]),
                                          fmt::format("{:.3g}", median(own)),
                                          fmt::format("{:.3f}", runs[index(s, m, t)].physics.skin)};
          auto add_spread = [&](bool applies, const std::vector<double>& base) {
            const RatioSpread r = applies ? ratio_spread(own, base) : RatioSpread{NAN, NAN, NAN};
            for (double v : {r.median, r.low, r.high}) row.push_back(applies ? fmt_ratio(v) : "");
            return r.median;
          };
          const double over_conservative = add_spread(m > 0, rates[index(s, 0, t)]);
          const double over_one_thread = add_spread(t > 0, rates[index(s, m, 0)]);
          if (m == 0 && t > 0 && ceiling_at != sizes.end() && sizes[s] == *ceiling_at)
            conservative_2t_at_ceiling = over_one_thread;
          const double cost = ratio_spread(rates[index(0, m, t)], own).median;
          row.push_back(fmt_ratio(cost));
          table.add(row);
          if (sizes[s] >= kTargetsFrom && m > 0)
            targets.add(
                fmt::format("{}/conservative (N >= {:g})", model_name(models[m]), kTargetsFrom),
                0.7, true, over_conservative);
          if (sizes[s] >= kTargetsFrom && t > 0)
            targets.add(fmt::format("2T/1T (N >= {:g})", kTargetsFrom), 1.7, true, over_one_thread);
          if (s == largest && s > 0 && t == 0)
            targets.add(
                fmt::format("cost per atom-step N = {:g} / N = {:g} (1T)", sizes[s], sizes[0]),
                1.25, false, cost);
          if (t == run_threads(sizes[s])) {
            const RatioSpread c = ratio_spread(rates[index(0, m, run_threads(sizes[0]))], own);
            run_cost_table.add({fmt::format("{:.2f}", phi), fmt::format("{:.0f}", sizes[s]),
                                model_name(models[m]), std::to_string(thread_counts[t]),
                                fmt_ratio(c.median), fmt_ratio(c.low), fmt_ratio(c.high)});
          }
          if (sweeps && s == largest) {
            const RatioSpread r =
                ratio_spread(own, rates[passes_from + m * thread_counts.size() + t]);
            sweep_table.add({fmt::format("{:.2f}", phi), fmt::format("{:.0f}", sizes[s]),
                             model_name(models[m]), std::to_string(thread_counts[t]),
                             fmt_ratio(r.median), fmt_ratio(r.low), fmt_ratio(r.high)});
          }
          if (sweeps && s == largest && m == 0) {
            const RatioSpread r =
                ratio_spread(rates[pairs_from + 2 * t], rates[pairs_from + 2 * t + 1]);
            pair_table.add({fmt::format("{:.2f}", phi), fmt::format("{:.0f}", sizes[s]),
                            model_name(models[m]), std::to_string(thread_counts[t]),
                            fmt_ratio(r.median), fmt_ratio(r.low), fmt_ratio(r.high)});
          }
        }
    if (ceiling_at != sizes.end())
      ceiling_table.measure(phi, static_cast<std::size_t>(*ceiling_at), repeats,
                            conservative_2t_at_ceiling);
    for (std::size_t t = 0; sweeps && t < thread_counts.size(); ++t) {
      const RatioSpread r =
          ratio_spread(rates[cooling_from + 2 * t], rates[cooling_from + 2 * t + 1]);
      sweep_table.add({fmt::format("{:.2f}", phi), fmt::format("{:.0f}", sizes[largest]),
                       model_name(Model::kCoolingBooked), std::to_string(thread_counts[t]),
                       fmt_ratio(r.median), fmt_ratio(r.low), fmt_ratio(r.high)});
    }
  }
  if (skin.adaptive)
    fmt::print(
        "list skin: adaptive, each engine's first list at the skin that an adaptive engine from "
        "the same start settled on (first_skin)\n");
  else
    fmt::print("list skin: {:g}\n", skin.first);
  fmt::print("OpenMP runtime: {}\n", md::openmp_runtime_name());
  fmt::print("kernels: pair rows and list scan {}; heating loop {}; random blocks {}\n",
             md::vector_kernels_form(), md::heating_loop_form(), random_blocks_engine());
  table.print();
  table.write_csv(dir + "/md.csv");
  if (sweeps) {
    fmt::print(
        "steps as one sweep over the slabs (the default from N = {}) against separate passes, "
        "the same bits:\n",
        md::Engine::kSweptStepsFrom);
    sweep_table.print();
    sweep_table.write_csv(dir + "/md_sweep.csv");
    fmt::print(
        "there, two unheated steps to a sweep (swept_pair.cpp; the default on one thread) against "
        "one, the same bits:\n");
    pair_table.print();
    pair_table.write_csv(dir + "/md_pairs.csv");
  }
  if (ceiling_at != sizes.end()) ceiling_table.print_and_write(dir + "/md_ceiling.csv");
  fmt::print(
      "cost per atom-step at the threads `granular run` takes (one below N = {}), against the "
      "smallest N at its own:\n",
      kOneThreadBelow);
  run_cost_table.print();
  run_cost_table.write_csv(dir + "/md_run_cost.csv");
  const double n_max = sizes.back();
  const double engine_bytes = child_bytes_per_particle(static_cast<std::size_t>(n_max), false);
  const double run_bytes = child_bytes_per_particle(static_cast<std::size_t>(n_max), true);
  fmt::print(
      "peak memory at N = {:.0f}, phi = 0.40, each in its own process: one engine (full model "
      "with books, from the lattice, skin 0.15) {:.0f} bytes/particle; a run of the paper's "
      "heated scene (relaxed, every observable, a checkpoint and a frame) {:.0f}\n",
      n_max, engine_bytes, run_bytes);
  if (n_max >= 350000) {  // the N; a small engine's peak is mostly the process's own
    targets.add(fmt::format("peak bytes per particle, one engine (N = {:g})", n_max), 200, false,
                engine_bytes);
    targets.add(fmt::format("peak bytes per particle, a run (N = {:g})", n_max), 200, false,
                run_bytes);
  }
  targets.print_and_write(dir + "/md_targets.csv");
  fmt::print(
      "(atom_steps_per_s: the median over {} rounds, in each of which every configuration ran "
      "once, each N over the same {} steps after 10 from its melted start, in as many fresh "
      "engines as make about 3e7 atom-steps; full/conservative, 2T/1T and cost_vs_smallest_N "
      "(time per atom-step relative to the smallest N): medians of the ratios within each round, "
      "with their extremes; full+books: "
      "the friction's work booked, as with [observe] thermo_every)\n-> {}/md.csv, "
      "md_run_cost.csv, md_targets.csv{}{}\n",
      repeats, kWindowSteps, dir, ceiling_at != sizes.end() ? ", md_ceiling.csv" : "",
      sweeps ? ", md_sweep.csv, md_pairs.csv" : "");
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
  auto skin = std::make_shared<std::string>("0.15");
  md->add_option("--sizes", *sizes, "particle numbers, a,b,c");
  md->add_option("--skin", *skin,
                 "the list's skin: 0.15 (the issue's and the LAMMPS comparison's), another in "
                 "(0, 2], or auto (adaptive, as scenes take by default)");
  md->add_option("--repeats", *repeats,
                 "rounds, in each of which every configuration runs once (medians are reported)")
      ->check(CLI::Range(1, 99));
  md->add_option("-o,--output", *out, "output directory");
  md->callback([=] {
    set([=] {
      const auto counts = particle_counts(*sizes, "--sizes");  // before anything is written
      const BenchSkin chosen = bench_skin(*skin, "--skin");
      prepare_bench_directory(*out);
      return bench_md(counts, *repeats, chosen, *out);
    });
  });
  auto* memory = bench.add_subcommand(
      "md-memory", "peak RSS of one engine, or with --run of a whole run (used by bench md)");
  auto n = std::make_shared<std::size_t>(350000);
  auto run = std::make_shared<bool>(false);
  memory->add_option("--particles", *n, "particles");
  memory->add_flag("--run", *run,
                   "a run of the paper's heated scene, cut short, in a temporary directory");
  memory->callback([=] { set([=] { return *run ? bench_run_memory(*n) : bench_md_memory(*n); }); });
  add_md_solo_command(bench, set);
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
      "accuracy", "MD error against wall time: dt, the neighbour-list skin and the particle count");
  auto particles = std::make_shared<int>(4000);
  accuracy
      ->add_option("--particles", *particles,
                   "particles of the dt table's energy excursion and of the skin table")
      ->check(CLI::Range(kFewestBenchParticles, 100000000));
  // A 1% bias in T_s is resolved by two sigma only where a run's T_s is good to about 0.3%: at
  // N = 4000 one run of 120 time units gives 0.35% (README, performance).
  auto heated_particles = std::make_shared<int>(16000);
  accuracy
      ->add_option("--heated-particles", *heated_particles,
                   "particles of the dt table's heated T_s runs")
      ->check(CLI::Range(kFewestBenchParticles, 100000000));
  auto accuracy_sizes = std::make_shared<std::string>("1000,2000,4000,8000,16000");
  accuracy->add_option("--sizes", *accuracy_sizes, "particle numbers of the particle-count table");
  accuracy->add_option("-o,--output", *out, "output directory");
  accuracy->callback([=] {
    set([=] {
      const auto counts =
          particle_counts(*accuracy_sizes, "--sizes");  // before anything is written
      prepare_bench_directory(*out);
      return bench_accuracy(*particles, *heated_particles, counts, *out);
    });
  });
}

}  // namespace granular::app
