// Shared by `granular validate` and `granular campaign`.
#pragma once

#include <string>
#include <vector>

#include "laws.hpp"

namespace granular::app {

int validate_runs(const std::vector<std::string>& dirs, const std::string& report_dir,
                  const validate::LawOptions& options);

}  // namespace granular::app
