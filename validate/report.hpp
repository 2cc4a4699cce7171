// The validator's outputs: report.json (machine-readable, one entry per law), report.md (a
// readable table) and the paper's figures 1-8 as PNG and SVG.
#pragma once

#include <string>
#include <vector>

#include "laws.hpp"
#include "run_data.hpp"

namespace granular::validate {

void write_report(const std::string& dir, const std::vector<LawResult>& laws,
                  const std::vector<Ensemble>& ensembles);
void write_figures(const std::string& dir, const std::vector<Ensemble>& ensembles,
                   const std::vector<LawResult>& laws);
bool any_failed(const std::vector<LawResult>& laws);

}  // namespace granular::validate
