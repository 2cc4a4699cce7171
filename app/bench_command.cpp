// granular bench VERB: md, md-memory, core, accuracy (bench_md.cpp, bench_accuracy.cpp); ode, dsmc,
// sde (bench_kinetic.cpp).
#include "commands.hpp"

namespace granular::app {

void add_md_benchmarks(CLI::App& bench, std::function<void(std::function<int()>)> set);
void add_kinetic_benchmarks(CLI::App& bench, std::function<void(std::function<int()>)> set);

Command add_bench_command(CLI::App& cli) {
  auto* bench =
      cli.add_subcommand("bench", "Benchmarks: throughput as ratios, and error against wall time");
  bench->require_subcommand(1);
  auto chosen = std::make_shared<std::function<int()>>();
  auto set = [chosen](std::function<int()> f) { *chosen = std::move(f); };
  add_md_benchmarks(*bench, set);
  add_kinetic_benchmarks(*bench, set);
  return [chosen] { return (*chosen)(); };
}

}  // namespace granular::app
