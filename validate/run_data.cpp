#include "run_data.hpp"

#include <filesystem>

#include <fmt/format.h>

namespace granular::validate {

namespace fs = std::filesystem;

RunData load_run(const std::string& dir) {
  RunData r;
  r.path = dir;
  r.scene = scene::load_scene(dir + "/scene.toml");
  r.complete = fs::exists(dir + "/summary.json");
  auto optional = [&](const char* file, io::Columns& into) {
    if (fs::exists(dir + "/" + file)) into = io::read_csv(dir + "/" + file);
  };
  optional("thermo.csv", r.thermo);
  optional("sonine.csv", r.sonine);
  optional("msd.csv", r.msd);
  optional("vdf.csv", r.vdf);
  return r;
}

std::vector<Ensemble> group_by_scene(const std::vector<RunData>& runs) {
  std::map<std::string, Ensemble> groups;
  for (const RunData& r : runs) {
    scene::Scene key = r.scene;
    key.system.seed = 0;
    const std::string text = scene::to_toml(key);
    Ensemble& e = groups[text];
    if (e.runs.empty())
      e.label = fmt::format("phi={:g} mu={:g} xi={:g} N={}", r.phi(), r.mu(), r.xi(),
                            r.scene.system.particles);
    e.runs.push_back(&r);
  }
  std::vector<Ensemble> out;
  for (auto& [k, e] : groups) out.push_back(std::move(e));
  return out;
}

}  // namespace granular::validate
