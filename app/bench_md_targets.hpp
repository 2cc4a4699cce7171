// The MD speed issue's targets, judged on one `bench md` run: for each target, the cases it
// covers (this run's medians), their range, and how many meet it. The figures are ratios within
// the run, so a slow phase of the shared machine moves them less than the rates; they still
// move between runs (bench/PERFORMANCE_LOG.md), so the tally reports and never fails.
#pragma once

#include <string>
#include <vector>

namespace granular::app {

class TargetTally {
 public:
  // A target "value >= bound" (at_least) or "value <= bound"; `target` names it in the CSV too,
  // so it holds no comma.
  void add(const std::string& target, double bound, bool at_least, double value);
  // One row per target: bound, cases, smallest and largest value, cases met; also as CSV.
  void print_and_write(const std::string& csv_path) const;

 private:
  struct Target {
    std::string name;
    double bound;
    bool at_least;
    std::vector<double> values;
  };
  std::vector<Target> targets_;
};

}  // namespace granular::app
