// Reads the numeric CSV files of a run directory (header row, then numbers).
#pragma once

#include <map>
#include <string>
#include <vector>

namespace granular::io {

using Columns = std::map<std::string, std::vector<double>>;

// Throws IoError naming the file and line on a malformed row; `required` columns must exist.
Columns read_csv(const std::string& path, const std::vector<std::string>& required = {});

}  // namespace granular::io
