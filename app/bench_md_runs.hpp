// What the MD benchmarks (bench_md.cpp, bench_accuracy.cpp) share: the three models they time,
// and interleaved timing of engine runs with the ratios taken within each round.
#pragma once

#include <vector>

#include "engine.hpp"

namespace granular::app {

// The conservative model (mu = 0, no heating), the full model (friction and heating), and the
// full model with the friction's work booked, as a scene that names thermo runs it; and
// frictional free cooling with the books (the paper's cooling runs, without heating), which
// `bench md` times at its largest N only, swept against the passes.
enum class Model { kConservative, kFull, kFullBooked, kCoolingBooked };

const char* model_name(Model m);
// The threads `granular run` takes for n particles on this benchmarks' two cores: one below
// kOneThreadBelow (cli_helpers.hpp), else two.
int threads_run_takes(std::size_t n);
md::Physics model_physics(Model model, double dt = 0.0005, double skin = 0.15);

// One timed configuration: `windows` times, a fresh engine from `start` on `threads` threads,
// timed over `steps` steps after 10 untimed ones; the rate is the windows' atom-steps over their
// summed time. Several windows rather than one longer run where a small N needs more steps to
// time: then every N is timed over the same stretch of simulated time from the same kind of
// start. A heated or frictional fluid cools from the start's T = 1 towards T_s, and its lists
// live longer as it does (N = 4000, phi = 0.40, full model: 19 builds in steps 110 to 1110, 7
// in steps 7110 to 8110), so one run of 7500 steps at N = 4000 had timed a cooler, cheaper
// fluid than 100 steps at N = 350000, and put that into the cost per atom-step against N and
// into full/conservative at small N (above 1 at N = 4000, phi = 0.40).
struct TimedRun {
  const md::Particles* start;
  const md::Box* box;
  md::Physics physics;
  int threads;
  int steps;
  int windows = 1;
  md::Engine::SweptSteps sweeping = md::Engine::SweptSteps::kBySize;
  md::Engine::PairedSteps pairing = md::Engine::PairedSteps::kOnOneThread;
};

// Atom-steps per second of each run in each of `rounds` rounds: rates[run][round]. The runs take
// turns within a round (forward in even rounds, backward in odd ones), so that the runs a ratio
// compares were timed seconds apart: this machine has slow phases in which every code slows by a
// quarter to a half, and runs timed one configuration after another put those phases into the
// ratios. A ratio is then taken within each round and its median over the rounds reported.
std::vector<std::vector<double>> interleaved_rates(const std::vector<TimedRun>& runs, int rounds);

// The skin an adaptive engine settles on from `start`: it runs until one build's choice is within
// 5% of the last one's (at most 12 builds). Timed from the first list's skin, 0.15, a fresh
// engine of N = 350000 spends most of its 100 steps on that list (about 67 steps at phi = 0.40),
// which a long run leaves behind at its first build (for 0.08 at T = 1, 0.04 near T_s); started
// from this skin, it times the lists a long run keeps. The choice does not depend on the thread
// count, so neither does this.
double settled_skin(const md::Particles& start, const md::Box& box, md::Physics physics);

// The median over the rounds of rates a[round] / b[round], and its smallest and largest.
struct RatioSpread {
  double median, low, high;
};
RatioSpread ratio_spread(const std::vector<double>& a, const std::vector<double>& b);

}  // namespace granular::app
