// Shared pieces of the benchmarks: a results table printed and written as CSV, medians of
// repeats, peak memory, and the small MD set-ups the MD benchmarks time.
#pragma once

#include <functional>
#include <string>
#include <vector>

#include "engine.hpp"

namespace granular::app {

class BenchTable {
 public:
  explicit BenchTable(std::vector<std::string> columns) : columns_(std::move(columns)) {}
  void add(std::vector<std::string> row);
  void print() const;
  void write_csv(const std::string& path) const;

 private:
  std::vector<std::string> columns_;
  std::vector<std::vector<std::string>> rows_;
};

// A benchmark output directory, shared by every `granular bench` verb (marked by BENCH).
void prepare_bench_directory(const std::string& dir);

double median(std::vector<double> v);
double seconds_of(const std::function<void()>& work);

// Particle numbers for a benchmark's `option` ("4000,32000"): whole numbers from
// kFewestBenchParticles to 1e8; throws std::invalid_argument naming the option and the value.
inline constexpr int kFewestBenchParticles = 100;
std::vector<double> particle_counts(const std::string& text, const std::string& option);
// A benchmark's --skin: a fixed skin in (0, 2], or "auto" for the adaptive one (skin_choice.hpp)
// from the engine's default first list. Throws std::invalid_argument naming the option, the value
// and what is allowed.
struct BenchSkin {
  double first = md::Physics{}.skin;
  bool adaptive = false;
};
BenchSkin bench_skin(const std::string& text, const std::string& option);

// A melted fcc fluid of n particles at phi and T = 1, after `melt_steps` elastic steps.
md::Particles melted_fluid(std::size_t n, double phi, std::uint64_t seed, int melt_steps,
                           md::Box& box);

}  // namespace granular::app
