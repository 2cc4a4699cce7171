#include "cli_helpers.hpp"

#include <cmath>
#include <filesystem>
#include <sstream>
#include <stdexcept>

#include <fmt/format.h>

#include "atomic_file.hpp"

namespace granular::app {

namespace fs = std::filesystem;

kinetic::FrictionalPair frictional_pair(const scene::Scene& s, std::string_view remedy) {
  const double mu = s.mu();
  if (!kinetic::collisions_end(mu))
    throw std::invalid_argument(fmt::format(
        "[friction] mu = {:g}: the exact binary collision needs mu < 1 (at mu >= 1 a pair comes "
        "to rest inside the shell and never separates, so there is no k or D); {}",
        mu, remedy));
  return {s.potential.V0, s.potential.R1, s.potential.R2, mu};
}

std::vector<double> parse_value_list(const std::string& text, const std::string& option) {
  auto number = [&](const std::string& s) {
    std::size_t used = 0;
    double v = 0;
    try {
      v = std::stod(s, &used);
    } catch (...) {
      used = 0;
    }
    if (used != s.size() || !std::isfinite(v))
      throw std::invalid_argument(fmt::format(
          "{} = '{}': '{}' is not a finite number (use a,b,c or lo:hi:n)", option, text, s));
    return v;
  };
  std::vector<double> values;
  if (text.find(':') != std::string::npos) {
    std::vector<std::string> parts;
    std::stringstream in(text);
    for (std::string p; std::getline(in, p, ':');) parts.push_back(p);
    if (parts.size() != 3)
      throw std::invalid_argument(fmt::format("{} = '{}': a range is lo:hi:n", option, text));
    const double lo = number(parts[0]), hi = number(parts[1]), n = number(parts[2]);
    if (!(lo > 0 && hi > lo && n >= 2 && n == std::floor(n)))
      throw std::invalid_argument(fmt::format(
          "{} = '{}': a log range needs 0 < lo < hi and an integer n >= 2", option, text));
    for (int i = 0; i < static_cast<int>(n); ++i)
      values.push_back(lo * std::pow(hi / lo, i / (n - 1)));
  } else {
    std::stringstream in(text);
    for (std::string p; std::getline(in, p, ',');) values.push_back(number(p));
  }
  if (values.empty()) throw std::invalid_argument(fmt::format("{} is empty", option));
  return values;
}

scene::Scene scene_or_default(const std::string& path) {
  return path.empty() ? scene::parse_scene(scene::default_scene_toml(), "<default scene>")
                      : scene::load_scene(path);
}

std::string scene_stem(const std::string& path) {
  return path.empty() ? "default" : fs::path(path).stem().string();
}

void prepare_output_directory(const std::string& dir, const std::string& marker_file) {
  std::error_code ec;
  if (fs::exists(dir, ec)) {
    if (!fs::is_directory(dir, ec))
      throw io::IoError(fmt::format("output '{}' exists and is not a directory", dir));
    if (!fs::is_empty(dir, ec) && !fs::exists(fs::path(dir) / marker_file))
      throw io::IoError(
          fmt::format("output directory '{}' is not empty and holds no {}; choose another -o", dir,
                      marker_file));
    return;
  }
  fs::create_directories(dir, ec);
  if (ec) throw io::IoError(fmt::format("cannot create '{}': {}", dir, ec.message()));
}

}  // namespace granular::app
