// granular bench accuracy (bench_accuracy.cpp): what the MD's accuracy costs in time; tables,
// CSV files and figures into `dir`.
#pragma once

#include <string>
#include <vector>

namespace granular::app {

// dt's energy excursion and the skin at `particles` particles (phi 0.40), dt's effect on the
// heated T_s at `heated_particles` (phi 0.10), and the particle count over `sizes`.
int bench_accuracy(int particles, int heated_particles, const std::vector<double>& sizes,
                   const std::string& dir);

}  // namespace granular::app
