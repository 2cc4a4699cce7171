#include "bench_md_ceiling.hpp"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <thread>

#include <fmt/format.h>
#include <omp.h>

#include <sched.h>
#include <unistd.h>

#include "bench_md_runs.hpp"
#include "bench_support.hpp"

namespace granular::app {
namespace {

using Clock = std::chrono::steady_clock;

// Waits until `peers` processes have marked themselves ready in `dir` (this one included), so
// that their timed windows start within a millisecond of each other; false after a minute, or
// at once where this one cannot mark itself.
bool wait_for_peers(const std::string& dir, int peers, int index) {
  std::ofstream mark(fmt::format("{}/ready.{}", dir, index));
  if (!mark.put('1').flush()) return false;
  const auto give_up = Clock::now() + std::chrono::minutes(1);
  while (Clock::now() < give_up) {
    int ready = 0;
    for (int k = 0; k < peers; ++k)
      ready += std::filesystem::exists(fmt::format("{}/ready.{}", dir, k));
    if (ready == peers) return true;
    std::this_thread::sleep_for(std::chrono::microseconds(200));
  }
  return false;
}

// The rates of solo processes side by side, one per CPU of `cpus`; NaN where one failed.
std::vector<double> side_by_side(std::size_t n, double phi, const std::vector<int>& cpus,
                                 double seconds) {
  const int peers = static_cast<int>(cpus.size());
  std::vector<double> rates(cpus.size(), NAN);
  char pattern[] = "/tmp/granular_ceiling_XXXXXX";
  if (!mkdtemp(pattern)) return rates;
  const std::string dir = pattern;
  std::vector<FILE*> children;
  for (int k = 0; k < peers; ++k)
    children.push_back(popen(fmt::format("/proc/{}/exe bench md-solo --particles {} --phi {} "
                                         "--cpu {} --seconds {} --ready-dir '{}' --peers {} "
                                         "--index {} 2>/dev/null",
                                         getpid(), n, phi, cpus[k], seconds, dir, peers, k)
                                 .c_str(),
                             "r"));
  for (std::size_t k = 0; k < children.size(); ++k) {
    if (!children[k]) continue;
    if (std::fscanf(children[k], "%lf", &rates[k]) != 1) rates[k] = NAN;
    pclose(children[k]);
  }
  std::filesystem::remove_all(dir);
  return rates;
}

}  // namespace

int bench_md_solo(std::size_t n, double phi, int cpu, const std::string& ready_dir, int peers,
                  int index, double seconds) {
  if (cpu >= 0) {
    cpu_set_t set;
    CPU_ZERO(&set);
    CPU_SET(cpu, &set);
    if (sched_setaffinity(0, sizeof(set), &set) != 0) {
      fmt::print(stderr, "bench md-solo: --cpu {} cannot be taken\n", cpu);
      return 1;
    }
  }
  omp_set_num_threads(1);
  md::Box box;
  md::Particles start = melted_fluid(n, phi, 1, 2000, box);  // bench md's start
  md::Engine engine(std::move(start), box, model_physics(Model::kConservative));
  engine.run_steps(20);
  if (!wait_for_peers(ready_dir, peers, index)) {
    fmt::print(stderr,
               "bench md-solo: --ready-dir '{}' could not be marked, or a peer was not ready "
               "within a minute\n",
               ready_dir);
    return 1;
  }
  const auto begin = Clock::now();
  const auto end =
      begin + std::chrono::duration_cast<Clock::duration>(std::chrono::duration<double>(seconds));
  std::int64_t steps = 0;
  while (Clock::now() < end) {
    engine.run_steps(10);
    steps += 10;
  }
  const double elapsed = std::chrono::duration<double>(Clock::now() - begin).count();
  fmt::print("{:.6g}\n", static_cast<double>(n) * static_cast<double>(steps) / elapsed);
  return 0;
}

double CeilingRound::both_over_one() const {
  return (beside[0] + beside[1]) / (0.5 * (alone[0] + alone[1]));
}

double CeilingRound::even_split_over_one() const {
  return 2.0 * std::min(beside[0], beside[1]) / (0.5 * (alone[0] + alone[1]));
}

std::vector<int> first_two_cpus() {
  cpu_set_t set;
  std::vector<int> cpus;
  if (sched_getaffinity(0, sizeof(set), &set) != 0) return cpus;
  for (int c = 0; c < CPU_SETSIZE && cpus.size() < 2; ++c)
    if (CPU_ISSET(c, &set)) cpus.push_back(c);
  return cpus;
}

std::vector<CeilingRound> two_cpu_ceiling(std::size_t n, double phi, const std::vector<int>& cpus,
                                          int rounds, double seconds) {
  std::vector<CeilingRound> found(static_cast<std::size_t>(rounds));
  for (int r = 0; r < rounds; ++r) {
    CeilingRound& round = found[static_cast<std::size_t>(r)];
    auto alone = [&](int k) { round.alone[k] = side_by_side(n, phi, {cpus[k]}, seconds)[0]; };
    auto beside = [&] {
      const auto rates = side_by_side(n, phi, cpus, seconds);
      round.beside[0] = rates[0], round.beside[1] = rates[1];
    };
    if (r % 2 == 0) {
      alone(0), alone(1), beside();
    } else {
      beside(), alone(1), alone(0);
    }
  }
  return found;
}

CeilingTable::CeilingTable(std::vector<int> cpus)
    : cpus_(std::move(cpus)),
      table_({"phi", "N", "model", "cpu_a_alone", "cpu_b_alone", "cpu_a_beside", "cpu_b_beside",
              "both/one", "both/one_min", "both/one_max", "even_split/one", "engine_2T/1T"}) {}

void CeilingTable::measure(double phi, std::size_t n, int rounds, double engine_two_over_one) {
  fmt::print(stderr, "bench md: phi {:.2f}, one-thread processes on CPUs {} and {}, N = {}\n", phi,
             cpus_[0], cpus_[1], n);
  const auto found = two_cpu_ceiling(n, phi, cpus_, rounds, 1.0);
  auto over_rounds = [&](double (*value)(const CeilingRound&)) {
    std::vector<double> v;
    for (const CeilingRound& r : found) v.push_back(value(r));
    return v;
  };
  auto rate = [&](double (*value)(const CeilingRound&)) {
    return fmt::format("{:.3g}", median(over_rounds(value)));
  };
  auto ratio = [](double r) { return fmt::format("{:.3f}", r); };
  const auto both = over_rounds([](const CeilingRound& r) { return r.both_over_one(); });
  table_.add(
      {fmt::format("{:.2f}", phi), std::to_string(n), model_name(Model::kConservative),
       rate([](const CeilingRound& r) { return r.alone[0]; }),
       rate([](const CeilingRound& r) { return r.alone[1]; }),
       rate([](const CeilingRound& r) { return r.beside[0]; }),
       rate([](const CeilingRound& r) { return r.beside[1]; }), ratio(median(both)),
       ratio(*std::min_element(both.begin(), both.end())),
       ratio(*std::max_element(both.begin(), both.end())),
       ratio(median(over_rounds([](const CeilingRound& r) { return r.even_split_over_one(); }))),
       ratio(engine_two_over_one)});
}

void CeilingTable::print_and_write(const std::string& path) const {
  fmt::print(
      "one-thread processes pinned to CPUs {} (a) and {} (b), alone and side by side (nothing "
      "shared: the machine as loaded in this run); both/one: the two beside each other against "
      "the mean alone, what a split that follows the CPUs' speeds could reach; even_split/one: "
      "twice the slower beside the other against that mean, what an even split can reach; "
      "atom-steps/s and ratios are medians over the rounds:\n",
      cpus_[0], cpus_[1]);
  table_.print();
  table_.write_csv(path);
}

void add_md_solo_command(CLI::App& bench, const std::function<void(std::function<int()>)>& set) {
  auto* solo = bench.add_subcommand(
      "md-solo", "one one-thread engine timed beside its peers (used by bench md's ceiling)");
  struct Options {
    std::size_t particles = 32000;
    double phi = 0.10, seconds = 1.0;
    int cpu = -1, peers = 1, index = 0;
    std::string ready_dir;
  };
  auto o = std::make_shared<Options>();
  solo->add_option("--particles", o->particles, "particles");
  solo->add_option("--phi", o->phi, "volume fraction")->check(CLI::Range(0.01, 0.5));
  solo->add_option("--cpu", o->cpu, "the CPU to run on (-1: any)")->check(CLI::Range(-1, 4095));
  solo->add_option("--seconds", o->seconds, "the timed window")->check(CLI::Range(0.01, 600.0));
  solo->add_option("--ready-dir", o->ready_dir, "where the peers mark themselves ready")
      ->required();
  solo->add_option("--peers", o->peers, "processes side by side")->check(CLI::Range(1, 64));
  solo->add_option("--index", o->index, "this one's number among them")->check(CLI::Range(0, 63));
  solo->callback([=] {
    set([=] {
      return bench_md_solo(o->particles, o->phi, o->cpu, o->ready_dir, o->peers, o->index,
                           o->seconds);
    });
  });
}

}  // namespace granular::app
