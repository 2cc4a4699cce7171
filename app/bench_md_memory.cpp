#include "bench_md_memory.hpp"

#include <cmath>
#include <cstdio>
#include <filesystem>
#include <string>

#include <fmt/format.h>
#include <unistd.h>

#include "bench_md_runs.hpp"
#include "engine.hpp"
#include "initial_state.hpp"
#include "memory_budget.hpp"
#include "scene.hpp"
#include "simulation.hpp"

namespace granular::app {

double child_bytes_per_particle(std::size_t n, bool run) {
  const std::string cmd = fmt::format("/proc/{}/exe bench md-memory --particles {}{} 2>/dev/null",
                                      getpid(), n, run ? " --run" : "");
  FILE* pipe = popen(cmd.c_str(), "r");
  if (!pipe) return NAN;
  double bytes = NAN;
  if (std::fscanf(pipe, "%lf", &bytes) != 1) bytes = NAN;
  pclose(pipe);
  return bytes / static_cast<double>(n);
}

// `granular run` of the paper's heated scene at phi = 0.40 (data/scenes/paper_heated_phi040.toml)
// with its times cut: a relaxation long enough to melt the lattice, every observable, a
// checkpoint and a frame, in a directory removed afterwards.
int bench_run_memory(std::size_t n) {
  const scene::Scene s = scene::parse_scene(fmt::format(R"(version = 1
[system]
particles = {}
volume_fraction = 0.40
[friction]
mu = 0.10
[heating]
xi = 0.25
[init]
relax_time = 1.0
[run]
time = 0.5
checkpoint_every = 0.25
[observe]
thermo_every = 0.05
sonine_every = 0.25
msd_every = 0.25
vdf = {{ from = 0.25, every = 0.25, bins = 100 }}
tagged = {{ count = 5, every = 0.25 }}
trajectory = {{ every = 0.5 }}
)",
                                                        n),
                                            "<bench md-memory --run>");
  const std::string dir = fmt::format("{}/granular-md-memory-{}",
                                      std::filesystem::temp_directory_path().string(), getpid());
  std::filesystem::create_directories(dir);
  {
    md::Simulation sim(s, dir);
    sim.run([](const md::Progress&) {});
  }
  std::filesystem::remove_all(dir);
  fmt::print("{:.0f}\n", md::peak_resident_bytes());
  return 0;
}

// Only the production engine lives in this process: the lattice is built in place (no melt engine
// beside it), then stepped, so the peak is what one engine of n particles holds.
int bench_md_memory(std::size_t n) {
  const md::Box box(std::cbrt(static_cast<double>(n) * M_PI / 6.0 / 0.40));
  md::Particles start = md::fcc_lattice(n, box, 1);
  md::assign_equal_speeds(start, 1.0, 1);
  md::Engine engine(std::move(start), box, model_physics(Model::kFullBooked));
  engine.run_steps(50);
  fmt::print("{:.0f}\n", md::peak_resident_bytes());
  return 0;
}

}  // namespace granular::app
