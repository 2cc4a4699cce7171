// Small pieces shared by the subcommands.
#pragma once

#include <cstdint>
#include <string>
#include <vector>

#include "scene.hpp"

namespace granular::app {

// "0.1,0.2,0.5" or a log-spaced range "lo:hi:n"; throws std::invalid_argument naming `option`.
std::vector<double> parse_value_list(const std::string& text, const std::string& option);

// The scene named on the command line, or the embedded default when `path` is empty.
scene::Scene scene_or_default(const std::string& path);
std::string scene_stem(const std::string& path);

// An output directory for derived results (prediction, DSMC, SDE, bench): created if absent;
// accepted if empty or already holding `marker_file` from an earlier run of the same verb;
// refused otherwise, before anything is written.
void prepare_output_directory(const std::string& dir, const std::string& marker_file);

// Particles below which `run` (and `bench accuracy`) takes one thread unless told otherwise. A step
// of a small system is a few tens of microseconds, and a second thread costs more in meeting the
// first at each of the step's passes than it saves: on a 2-core machine two threads ran 0.66x to
// 0.84x as fast as one at N = 2000 and 0.84x to 0.90x at N = 4000 (0.10 <= phi <= 0.40, with and
// without friction and heating; only the dense frictionless gas gained there, 1.21x), and 1.24x
// to 1.41x at N = 8000 (interleaved runs, medians of 4 to 6). The bits do not depend on the count.
constexpr std::int64_t kOneThreadBelow = 4000;

}  // namespace granular::app
