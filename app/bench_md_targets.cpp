#include "bench_md_targets.hpp"

#include <algorithm>

#include <fmt/format.h>

#include "bench_support.hpp"

namespace granular::app {

void TargetTally::add(const std::string& target, double bound, bool at_least, double value) {
  auto it = std::find_if(targets_.begin(), targets_.end(),
                         [&](const Target& t) { return t.name == target; });
  if (it == targets_.end()) it = targets_.insert(targets_.end(), {target, bound, at_least, {}});
  it->values.push_back(value);
}

void TargetTally::print_and_write(const std::string& csv_path) const {
  BenchTable table({"target", "bound", "cases", "lowest", "highest", "met"});
  for (const Target& t : targets_) {
    const auto [low, high] = std::minmax_element(t.values.begin(), t.values.end());
    const auto met = std::count_if(t.values.begin(), t.values.end(), [&](double v) {
      return t.at_least ? v >= t.bound : v <= t.bound;
    });
    table.add({t.name, fmt::format("{}{:g}", t.at_least ? ">= " : "<= ", t.bound),
               std::to_string(t.values.size()), fmt::format("{:.3f}", *low),
               fmt::format("{:.3f}", *high), std::to_string(met)});
  }
  fmt::print(
      "against the issue's targets (this run's medians; LAMMPS: bench/lammps/compare.sh):\n");
  table.print();
  table.write_csv(csv_path);
}

}  // namespace granular::app
