#include "csv_reader.hpp"

#include <sstream>

#include <fmt/format.h>

#include "atomic_file.hpp"

namespace granular::io {

Columns read_csv(const std::string& path, const std::vector<std::string>& required) {
  std::istringstream in(read_file(path));
  std::string line;
  if (!std::getline(in, line))
    throw IoError(fmt::format("'{}' is empty: expected a header row", path));
  std::vector<std::string> names;
  std::stringstream header(line);
  for (std::string name; std::getline(header, name, ',');) names.push_back(name);
  Columns columns;
  for (const auto& n : names) columns[n];
  for (int line_no = 2; std::getline(in, line); ++line_no) {
    if (line.empty()) continue;
    std::stringstream row(line);
    std::size_t c = 0;
    for (std::string cell; std::getline(row, cell, ','); ++c) {
      if (c >= names.size())
        throw IoError(fmt::format("{}:{}: more cells than header columns", path, line_no));
      try {
        columns[names[c]].push_back(std::stod(cell));
      } catch (...) {
        throw IoError(fmt::format("{}:{}: '{}' is not a number", path, line_no, cell));
      }
    }
    if (c != names.size())
      throw IoError(fmt::format("{}:{}: {} cells, header has {}", path, line_no, c, names.size()));
  }
  for (const auto& r : required)
    if (!columns.count(r)) throw IoError(fmt::format("'{}' has no column '{}'", path, r));
  return columns;
}

}  // namespace granular::io
