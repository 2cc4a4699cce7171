#include "bench_support.hpp"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <stdexcept>

#include <fmt/format.h>

#include "atomic_file.hpp"
#include "cli_helpers.hpp"
#include "initial_state.hpp"

namespace granular::app {

void BenchTable::add(std::vector<std::string> row) {
  rows_.push_back(std::move(row));
}

void BenchTable::print() const {
  std::vector<std::size_t> width(columns_.size());
  for (std::size_t c = 0; c < columns_.size(); ++c) {
    width[c] = columns_[c].size();
    for (const auto& r : rows_) width[c] = std::max(width[c], r[c].size());
  }
  auto line = [&](const std::vector<std::string>& cells) {
    std::string s;
    for (std::size_t c = 0; c < cells.size(); ++c) s += fmt::format("{:>{}}  ", cells[c], width[c]);
    fmt::print("{}\n", s);
  };
  line(columns_);
  for (const auto& r : rows_) line(r);
}

void BenchTable::write_csv(const std::string& path) const {
  std::string out;
  for (std::size_t c = 0; c < columns_.size(); ++c) out += (c ? "," : "") + columns_[c];
  out += "\n";
  for (const auto& r : rows_) {
    for (std::size_t c = 0; c < r.size(); ++c) out += (c ? "," : "") + r[c];
    out += "\n";
  }
  io::write_file_atomically(path, out);
}

void prepare_bench_directory(const std::string& dir) {
  prepare_output_directory(dir, "BENCH");
  io::write_file_atomically(dir + "/BENCH", "granular benchmark results\n");
}

double median(std::vector<double> v) {
  std::sort(v.begin(), v.end());
  const std::size_t n = v.size();
  return n % 2 ? v[n / 2] : 0.5 * (v[n / 2 - 1] + v[n / 2]);
}

double seconds_of(const std::function<void()>& work) {
  const auto start = std::chrono::steady_clock::now();
  work();
  return std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
}

std::vector<double> particle_counts(const std::string& text, const std::string& option) {
  std::vector<double> counts = parse_value_list(text, option);
  for (double n : counts)
    if (n != std::floor(n) || n < kFewestBenchParticles || n > 1e8)
      throw std::invalid_argument(
          fmt::format("{} = '{}': {} is not a particle number (whole numbers from {} to 1e8)",
                      option, text, n, kFewestBenchParticles));
  return counts;
}

BenchSkin bench_skin(const std::string& text, const std::string& option) {
  if (text == "auto") return {md::Physics{}.skin, true};
  const auto refuse = [&] {
    return std::invalid_argument(
        fmt::format("{} = '{}': must be a skin in (0, 2] or 'auto'", option, text));
  };
  std::vector<double> values;
  try {
    values = parse_value_list(text, option);
  } catch (const std::invalid_argument&) {
    throw refuse();
  }
  if (values.size() != 1 || !(values[0] > 0.0 && values[0] <= 2.0)) throw refuse();
  return {values[0], false};
}

md::Particles melted_fluid(std::size_t n, double phi, std::uint64_t seed, int melt_steps,
                           md::Box& box) {
  box = md::Box(std::cbrt(static_cast<double>(n) * M_PI / 6.0 / phi));
  return md::relaxed_lattice(n, box, 1.0, seed, md::Physics{}, melt_steps);
}

}  // namespace granular::app
