#include "bench_md_runs.hpp"

#include <algorithm>
#include <cmath>
#include <cstdint>

#include <fmt/format.h>
#include <omp.h>

#include "bench_support.hpp"
#include "cli_helpers.hpp"

namespace granular::app {

const char* model_name(Model m) {
  switch (m) {
    case Model::kConservative:
      return "conservative";
    case Model::kFull:
      return "full";
    case Model::kFullBooked:
      return "full+books";
    case Model::kCoolingBooked:
      return "cooling+books";
  }
  return "";
}

int threads_run_takes(std::size_t n) {
  return n < static_cast<std::size_t>(kOneThreadBelow) ? 1 : 2;
}

md::Physics model_physics(Model model, double dt, double skin) {
  md::Physics ph;
  ph.dt = dt;
  ph.skin = skin;
  if (model != Model::kConservative) ph.mu = 0.1;
  if (model == Model::kFull || model == Model::kFullBooked) ph.xi = 0.25;
  ph.book_friction_work = model == Model::kFullBooked || model == Model::kCoolingBooked;
  return ph;
}

std::vector<std::vector<double>> interleaved_rates(const std::vector<TimedRun>& runs, int rounds) {
  std::vector<std::vector<double>> rates(runs.size());
  for (int round = 0; round < rounds; ++round) {
    fmt::print(stderr, "  round {} of {}\n", round + 1, rounds);
    for (std::size_t k = 0; k < runs.size(); ++k) {
      const std::size_t i = round % 2 ? runs.size() - 1 - k : k;
      const TimedRun& run = runs[i];
      omp_set_num_threads(run.threads);
      double seconds = 0.0;
      for (int window = 0; window < run.windows; ++window) {
        md::Engine engine(*run.start, *run.box, run.physics);
        engine.set_swept_steps(run.sweeping);
        engine.set_paired_steps(run.pairing);
        engine.run_steps(10);  // first rebuilds and page faults out of the timing
        seconds += seconds_of([&] { engine.run_steps(run.steps); });
      }
      rates[i].push_back(static_cast<double>(run.start->size()) * run.steps * run.windows /
                         seconds);
    }
  }
  return rates;
}

double settled_skin(const md::Particles& start, const md::Box& box, md::Physics physics) {
  physics.adaptive_skin = true;
  md::Engine engine(start, box, physics);
  // A list that outlives this many steps has settled as far as a timed run of 100 steps sees.
  constexpr int kLongestLife = 2000, kMostBuilds = 12;
  double last = engine.neighbor_list().skin();
  for (int build = 0; build < kMostBuilds; ++build) {
    const std::int64_t builds = engine.neighbor_list().builds();
    for (int steps = 0; engine.neighbor_list().builds() == builds; steps += 10) {
      if (steps >= kLongestLife) return last;
      engine.run_steps(10);
    }
    const double skin = engine.neighbor_list().skin();
    if (std::abs(skin / last - 1.0) < 0.05) return skin;
    last = skin;
  }
  return last;
}

RatioSpread ratio_spread(const std::vector<double>& a, const std::vector<double>& b) {
  std::vector<double> r;
  for (std::size_t k = 0; k < a.size(); ++k) r.push_back(a[k] / b[k]);
  return {median(r), *std::min_element(r.begin(), r.end()), *std::max_element(r.begin(), r.end())};
}

}  // namespace granular::app
