// granular run SCENE.toml [-o RUNDIR] [--threads N] | granular run --resume RUNDIR
#include <atomic>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <optional>

#include <fmt/format.h>
#include <omp.h>
#include <unistd.h>

#include "atomic_file.hpp"
#include "cli_helpers.hpp"
#include "commands.hpp"
#include "exit_codes.hpp"
#include "memory_budget.hpp"
#include "run_directory.hpp"
#include "scene.hpp"
#include "simulation.hpp"
#include "stop_signal.hpp"

namespace granular::app {
namespace {

std::string format_duration(double s) {
  if (s >= 3600)
    return fmt::format("{}h{:02}m", static_cast<int>(s / 3600), static_cast<int>(s / 60) % 60);
  if (s >= 60) return fmt::format("{}m{:02}s", static_cast<int>(s / 60), static_cast<int>(s) % 60);
  return fmt::format("{:.0f}s", s);
}

// On a terminal: one line rewritten in place. Otherwise a plain log line every 10 s.
std::function<void(const md::Progress&)> progress_printer() {
  const bool tty = ::isatty(STDERR_FILENO);
  auto last_log = std::make_shared<double>(-1e9);
  return [tty, last_log](const md::Progress& p) {
    const double frac = p.time / p.end_time;
    const double done = p.time - p.start_time;  // in this invocation: a resume's began later
    const double eta = done > 0 ? p.wall_seconds * (p.end_time - p.time) / done : 0;
    const std::string line =
        fmt::format("{}t = {:.4g} / {:.4g} ({:3.0f}%)  ETA {}  {:.3g} atom-steps/s  {}T",
                    p.relaxing ? "relaxing: " : "", p.time, p.end_time, 100 * frac,
                    format_duration(eta), p.atom_steps_per_second, p.threads);
    if (tty) {
      fmt::print(stderr, "\r{:<78}", line);
    } else if (p.wall_seconds - *last_log >= 10.0) {
      *last_log = p.wall_seconds;
      fmt::print(stderr, "granular: {}\n", line);
    }
  };
}

void print_summary_table(const md::Simulation& sim, const md::RunOutcome& outcome,
                         const std::string& dir) {
  const md::Engine& e = sim.engine();
  const double n = static_cast<double>(e.particles().size());
  const double kin = e.kinetic_energy();
  fmt::print("\n{:<28}{}\n", "run directory", dir);
  fmt::print("{:<28}{}\n", "particles", e.particles().size());
  fmt::print("{:<28}{:.4g}\n", "simulated time", e.time());
  fmt::print("{:<28}{:.4g}\n", "final temperature T", 2 * kin / 3);
  fmt::print("{:<28}{:.4g}\n", "E_kin + E_pot per particle", kin + e.potential_energy());
  if (std::isnan(e.friction_work()))  // booked only for thermo.csv (Physics::book_friction_work)
    fmt::print("{:<28}{}\n", "W_friction per particle",
               "not booked (for thermo.csv only: [observe] thermo_every, thermo_friction_work)");
  else
    fmt::print("{:<28}{:.4g}\n", "W_friction per particle", e.friction_work());
  fmt::print("{:<28}{:.4g}\n", "W_heating per particle", e.heating_work());
  fmt::print("{:<28}{}\n", "neighbour-list builds", e.neighbor_list().builds());
  fmt::print("{:<28}{:.3g}{}\n", "neighbour-list skin", e.neighbor_list().skin(),
             e.physics().adaptive_skin ? " (adaptive: the last list's)" : "");
  fmt::print("{:<28}{:.1f} s (+{:.1f} s relaxation)\n", "wall time", outcome.wall_seconds,
             sim.relax_wall_seconds());
  fmt::print("{:<28}{:.3g}\n", "atom-steps per second",
             n * static_cast<double>(outcome.steps) / std::max(outcome.wall_seconds, 1e-9));
  const double peak = md::peak_resident_bytes();
  // Per particle where the process's own few MB are a small part of it.
  fmt::print("{:<28}{:.3g} MB{}\n", "peak memory", peak / 1e6,
             n >= 1e5 ? fmt::format(" ({:.0f} bytes a particle)", peak / n) : "");
}

}  // namespace

Command add_run_command(CLI::App& cli) {
  auto* cmd = cli.add_subcommand("run", "Full MD of a scene (default: the embedded demo scene)");
  struct Options {
    std::string scene, out, resume;
    int threads = 0;
  };
  auto opt = std::make_shared<Options>();
  cmd->add_option("scene", opt->scene, "scene file (TOML); omitted: the embedded default scene");
  cmd->add_option("-o,--output", opt->out, "run directory (default: runs/<scene name>)");
  cmd->add_option("--resume", opt->resume,
                  "continue the run in this directory from its checkpoint");
  cmd->add_option(
         "--threads", opt->threads,
         fmt::format("OpenMP threads (default: OMP_NUM_THREADS, else all cores, or fewer while "
                     "fewer run faster, as beside another busy process; one below {} particles, "
                     "where a second thread slows the step)",
                     kOneThreadBelow))
      ->check(CLI::Range(1, 1024));
  return [opt]() -> int {
    scene::Scene s;
    std::string dir;
    bool resume = !opt->resume.empty();
    std::optional<md::Particles> start;     // [init] from's, for a fresh run
    std::optional<md::DirectoryLock> lock;  // held until the process ends
    if (resume) {
      dir = opt->resume;
      namespace fs = std::filesystem;
      md::require_run_directory(dir);
      if (fs::exists(dir + "/summary.json")) {
        fmt::print("granular: '{}' already holds a complete run; nothing to resume\n", dir);
        return kOk;
      }
      lock.emplace(dir);  // before the checkpoint's test: a run in progress may not have one yet
      if (!fs::exists(dir + "/checkpoint.bin"))
        throw io::IoError(fmt::format(
            "--resume '{}': the run stopped before its first checkpoint; start it again with: "
            "granular run {}/scene.toml -o {}",
            dir, dir, dir));
      s = scene::load_scene(dir + "/scene.toml");
      md::require_memory_for(s, md::memory_available());
    } else {
      s = opt->scene.empty() ? scene::parse_scene(scene::default_scene_toml(), "<default scene>")
                             : scene::load_scene(opt->scene);
      dir = !opt->out.empty()    ? opt->out
            : opt->scene.empty() ? "runs/default"
                                 : "runs/" + std::filesystem::path(opt->scene).stem().string();
      // Whether the run fits, and a configuration to start from, are settled before the run
      // directory is touched: bad input loses nothing.
      md::require_memory_for(s, md::memory_available());
      if (s.init.from) start = md::read_start_configuration(s);
      switch (md::prepare_run_directory(dir, scene::to_toml(s))) {
        case md::RunDirectoryState::kComplete:
          fmt::print("granular: '{}' already holds this complete run; nothing to do\n", dir);
          return kOk;
        case md::RunDirectoryState::kIncomplete:
          lock.emplace(dir);  // not a run that another process is making
          if (!std::filesystem::exists(dir + "/checkpoint.bin")) break;  // died before any: redo
          fmt::print(stderr,
                     "granular: '{}' holds an unfinished run of this scene; continue it "
                     "with: granular run --resume {}\n",
                     dir, dir);
          return kBadInput;
        case md::RunDirectoryState::kFresh:
          lock.emplace(dir);
          break;
      }
    }
    // A count the user gave (--threads, or OMP_NUM_THREADS) is kept whatever the size.
    const bool chosen = opt->threads > 0 || std::getenv("OMP_NUM_THREADS") != nullptr;
    const bool one_for_size = !chosen && s.system.particles < kOneThreadBelow;
    if (opt->threads > 0)
      omp_set_num_threads(opt->threads);
    else if (one_for_size)
      omp_set_num_threads(1);
    const int threads = omp_get_max_threads();
    // Otherwise the count follows the load: fewer threads where another busy process makes more
    // of them slower (thread_choice.hpp). The bits are the same on any count.
    std::optional<md::ThreadChoice> choice;
    if (!chosen && !one_for_size && threads > 1) choice.emplace(threads);
    const std::atomic<bool>& stop = stop_on_signals();
    fmt::print(stderr, "granular: N = {}, phi = {:g}, L = {:.4g}, {} thread(s){}{}\n",
               s.system.particles, s.system.volume_fraction, s.box_length(), threads,
               one_for_size
                   ? fmt::format(" (one is faster below {} particles; --threads N to override)",
                                 kOneThreadBelow)
               : choice ? " (fewer while fewer run faster, as beside another busy process; "
                          "--threads N to fix the count)"
                        : "",
               resume ? ", resuming" : "");
    md::Simulation sim =
        resume ? md::Simulation::resume(s, dir) : md::Simulation(s, dir, std::move(start));
    const md::RunOutcome outcome =
        sim.run(progress_printer(), &stop, -1, choice ? &*choice : nullptr);
    if (::isatty(STDERR_FILENO)) fmt::print(stderr, "\n");
    if (!outcome.complete) {
      fmt::print(stderr,
                 "granular: stopped {}at t = {:.6g}{}; checkpoint written. Resume with: "
                 "granular run --resume {}\n",
                 sim.relaxing() ? "during the relaxation " : "", sim.engine().time(),
                 sim.relaxing() ? fmt::format(" of {:g}", sim.relax_time()) : "", dir);
      return kInterrupted;
    }
    md::write_summary(sim, s, dir, outcome, threads, choice ? &*choice : nullptr);
    print_summary_table(sim, outcome, dir);
    return kOk;
  };
}

}  // namespace granular::app
