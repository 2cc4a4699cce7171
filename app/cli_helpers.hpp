// Small pieces shared by the subcommands.
#pragma once

#include <cstdint>
#include <string>
#include <vector>

#include "binary_collision.hpp"
#include "scene.hpp"

namespace granular::app {

// "0.1,0.2,0.5" or a log-spaced range "lo:hi:n"; throws std::invalid_argument naming `option`.
std::vector<double> parse_value_list(const std::string& text, const std::string& option);

// The scene named on the command line, or the embedded default when `path` is empty.
scene::Scene scene_or_default(const std::string& path);
std::string scene_stem(const std::string& path);

// The scene's grains as the exact binary collision's pair (mu = 0 without [friction]).
inline kinetic::FrictionalPair frictional_pair(const scene::Scene& s) {
  return {s.potential.V0, s.potential.R1, s.potential.R2, s.friction ? s.friction->mu : 0.0};
}

// An output directory for derived results (prediction, DSMC, SDE, bench): created if absent;
// accepted if empty or already holding `marker_file` from an earlier run of the same verb;
// refused otherwise, before anything is written.
void prepare_output_directory(const std::string& dir, const std::string& marker_file);

// Particles below which `run` (and `bench accuracy`) takes one thread unless told otherwise. A
// step of a small system is a few tens of microseconds, and a second thread costs more in
// meeting the first at each of the step's passes than it saves. Two threads against one on this
// 2-core machine (interleaved runs, medians of 5; books = friction, heating and the thermo's
// books, as a scene with thermo runs): with friction and heating 0.76x to 0.79x at N = 4000,
// phi = 0.10, and 1.01x at phi = 0.40; 0.94x to 1.03x at N = 6000; 1.24x at N = 8000; the dense
// frictionless gas alone gains below, 1.29x at N = 4000 and 1.49x at 6000 (an earlier round:
// 0.66x to 0.84x at N = 2000 for every model). The heated frictional gas is the model's main
// use, so the bound is where it breaks even. The bits do not depend on the count.
constexpr std::int64_t kOneThreadBelow = 6000;

}  // namespace granular::app
