// Small pieces shared by the subcommands.
#pragma once

#include <cstdint>
#include <string>
#include <string_view>
#include <vector>

#include "binary_collision.hpp"
#include "scene.hpp"

namespace granular::app {

// "0.1,0.2,0.5" or a log-spaced range "lo:hi:n"; throws std::invalid_argument naming `option`.
std::vector<double> parse_value_list(const std::string& text, const std::string& option);

// The scene named on the command line, or the embedded default when `path` is empty.
scene::Scene scene_or_default(const std::string& path);
std::string scene_stem(const std::string& path);

// The scene's grains as the exact binary collision's pair (mu = 0 without [friction]). Where
// their collisions never end (mu >= 1, kinetic::collisions_end) throws std::invalid_argument
// naming [friction] mu, what is allowed, and `remedy`: before the caller writes anything, and
// before it spends minutes in integrals whose pairs never leave the shell.
kinetic::FrictionalPair frictional_pair(const scene::Scene& s, std::string_view remedy);

// An output directory for derived results (prediction, DSMC, SDE, bench): created if absent;
// accepted if empty or already holding `marker_file` from an earlier run of the same verb;
// refused otherwise, before anything is written.
void prepare_output_directory(const std::string& dir, const std::string& marker_file);

// Particles below which `run` (and `bench accuracy`) takes one thread unless told otherwise. A
// step of a small system is a few tens of microseconds, and a second thread costs more in
// meeting the first at each of the step's passes than it saves. Two threads against one on this
// 2-core machine (one engine switched between the two, medians of 7; books = friction, heating
// and the thermo's books, as a scene with thermo runs; the adaptive skin scenes take): 0.69x
// and 0.73x at N = 4000 (phi 0.10, 0.40), 0.94x and 0.85x to 0.89x at 6000, 0.98x and 1.07x at
// 6500, 1.02x to 1.07x and 1.14x at 7000, 1.15x and 1.19x at 8000. With the skin fixed at 0.15
// (an earlier round) they had broken even at 6000 (0.93x to 1.03x): the adaptive skin builds
// the list more often, and builds share out less well than the pair loop. The dense
// frictionless gas gains below (1.13x at 6000, phi 0.40). The heated frictional gas is the
// model's main use, so the bound is where it breaks even. The bits do not depend on the count.
constexpr std::int64_t kOneThreadBelow = 7000;

}  // namespace granular::app
