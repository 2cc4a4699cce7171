// What two busy vCPUs give on this machine, measured beside `bench md`'s 2T/1T: one-thread
// engines in processes of their own, each pinned to one of the first two CPUs this process may
// use, first alone on each CPU, then side by side. Nothing is shared between them (no barrier, no
// cache line), so they show the machine as loaded then: each CPU's speed alone and beside the
// other. The two CPUs have run at different speeds (one at 0.63 to 0.77 of the other, README,
// performance); a two-thread engine that splits its work evenly waits for the slower one.
#pragma once

#include <cstddef>
#include <functional>
#include <string>
#include <vector>

#include <CLI/CLI.hpp>

#include "bench_support.hpp"

namespace granular::app {

// One process's part (`bench md-solo`): the conservative model from `bench md`'s melted start, on
// one thread, on CPU `cpu` (none if < 0), stepped for `seconds` once all `peers` processes have
// marked themselves ready in `ready_dir` (this one as number `index`); prints its atom-steps per
// second. Exit 1 where `ready_dir` cannot be marked, a peer was not ready within a minute, or
// the CPU cannot be taken.
int bench_md_solo(std::size_t n, double phi, int cpu, const std::string& ready_dir, int peers,
                  int index, double seconds);

// One round's rates (atom-steps/s; NaN where a child failed): each CPU alone, and both side by
// side.
struct CeilingRound {
  double alone[2];
  double beside[2];
  // The two side by side against the mean of the two alone: what a split that follows the CPUs'
  // speeds could reach; and twice the slower one beside the other against that mean: what an
  // even split can reach.
  double both_over_one() const;
  double even_split_over_one() const;
};

// The first two CPUs this process may run on; fewer where it may run on fewer.
std::vector<int> first_two_cpus();

// `rounds` rounds on `cpus`, each over `seconds` per configuration, in turns (alone, alone,
// beside; then backward), as `bench md` runs its configurations.
std::vector<CeilingRound> two_cpu_ceiling(std::size_t n, double phi, const std::vector<int>& cpus,
                                          int rounds, double seconds);

// `bench md`'s table of them (md_ceiling.csv): per phi the medians over the rounds of each CPU's
// rate alone and beside the other, both/one and even_split/one, and the engine's 2T/1T.
class CeilingTable {
 public:
  explicit CeilingTable(std::vector<int> cpus);
  void measure(double phi, std::size_t n, int rounds, double engine_two_over_one);
  void print_and_write(const std::string& path) const;

 private:
  std::vector<int> cpus_;
  BenchTable table_;
};

// `granular bench md-solo`, the processes' own verb.
void add_md_solo_command(CLI::App& bench, const std::function<void(std::function<int()>)>& set);

}  // namespace granular::app
