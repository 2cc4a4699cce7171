// A run directory as the validator sees it, and the grouping of runs into ensembles of seeds.
#pragma once

#include <map>
#include <optional>
#include <string>
#include <vector>

#include "csv_reader.hpp"
#include "scene.hpp"

namespace granular::validate {

struct RunData {
  std::string path;
  scene::Scene scene;
  io::Columns thermo, sonine, msd, vdf;  // empty when the run did not observe them
  bool complete = false;

  double xi() const { return scene.heating ? scene.heating->xi : 0.0; }
  double mu() const { return scene.mu(); }
  double phi() const { return scene.system.volume_fraction; }
};

// Reads scene.toml and whichever CSV files exist; throws io::IoError / SceneError otherwise.
RunData load_run(const std::string& dir);

// Runs that differ only in their seed form one ensemble.
struct Ensemble {
  std::string label;  // e.g. "phi=0.1 mu=0.1 xi=0.25 N=2000"
  std::vector<const RunData*> runs;
  double phi() const { return runs.front()->phi(); }
  double mu() const { return runs.front()->mu(); }
  double xi() const { return runs.front()->xi(); }
  bool heated() const { return runs.front()->scene.heating.has_value(); }
};

std::vector<Ensemble> group_by_scene(const std::vector<RunData>& runs);

}  // namespace granular::validate
