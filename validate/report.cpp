#include "report.hpp"

#include <fmt/format.h>
#include <nlohmann/json.hpp>

#include "atomic_file.hpp"

namespace granular::validate {

bool any_failed(const std::vector<LawResult>& laws) {
  for (const auto& l : laws)
    if (l.verdict == Verdict::kFail) return true;
  return false;
}

void write_report(const std::string& dir, const std::vector<LawResult>& laws,
                  const std::vector<Ensemble>& ensembles) {
  nlohmann::json j;
  j["verdict"] = any_failed(laws) ? "fail" : "pass";
  j["ensembles"] = nlohmann::json::array();
  for (const auto& e : ensembles) {
    nlohmann::json runs = nlohmann::json::array();
    for (const RunData* r : e.runs) runs.push_back(r->path);
    j["ensembles"].push_back({{"label", e.label}, {"runs", runs}});
  }
  j["laws"] = nlohmann::json::array();
  for (const auto& l : laws)
    j["laws"].push_back({{"name", l.law},
                         {"group", l.group},
                         {"measured", l.measured},
                         {"interval", {l.lower, l.upper}},
                         {"expected", l.expected},
                         {"tolerance", l.tolerance},
                         {"verdict", to_string(l.verdict)},
                         {"pass", l.verdict != Verdict::kFail},
                         {"note", l.note}});
  io::write_file_atomically(dir + "/report.json", j.dump(2) + "\n");

  std::string md =
      fmt::format("# Validation report\n\nVerdict: **{}** ({} laws checked over {} ensembles)\n\n",
                  any_failed(laws) ? "FAIL" : "PASS", laws.size(), ensembles.size());
  md += "| law | group | measured | interval (1 sigma) | expected | tolerance | verdict | note |\n";
  md += "|---|---|---|---|---|---|---|---|\n";
  for (const auto& l : laws)
    md += fmt::format("| {} | {} | {:.4g} | [{:.4g}, {:.4g}] | {:.4g} | {:.3g} | {} | {} |\n",
                      l.law, l.group, l.measured, l.lower, l.upper, l.expected, l.tolerance,
                      to_string(l.verdict), l.note);
  md +=
      "\nFigures: fig1_cooling, fig3_steady_temperature, fig4_crossover, fig5_vdf, fig6_sonine, "
      "fig7_tagged, "
      "fig8_msd (.png and .svg; the data beside them as .csv).\n";
  io::write_file_atomically(dir + "/report.md", md);
}

}  // namespace granular::validate
