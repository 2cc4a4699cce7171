// Small pieces shared by the subcommands.
#pragma once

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

}  // namespace granular::app
