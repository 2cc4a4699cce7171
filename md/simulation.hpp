// One MD run of a scene: the paper's initial state (or a configuration file), the production run
// with the scene's observers, checkpoints, and the run directory's files.
#pragma once

#include <atomic>
#include <chrono>
#include <functional>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "engine.hpp"
#include "observers.hpp"
#include "scene.hpp"
#include "thread_choice.hpp"

namespace granular::md {

struct Progress {
  double time = 0, end_time = 0;  // of the relaxation while `relaxing`
  double start_time = 0;          // this invocation's first, for the ETA (a resume's is later)
  double wall_seconds = 0;
  double atom_steps_per_second = 0;
  int threads = 0;  // of the steps just run
  bool relaxing = false;
};

struct RunOutcome {
  bool complete = false;    // false: stopped (a signal or max_steps) after writing a checkpoint
  double wall_seconds = 0;  // production loop only, this invocation
  std::int64_t steps = 0;   // production steps taken in this invocation
};

class Simulation {
 public:
  // Builds the initial state for a fresh run into `run_dir`: the scene's configuration file
  // (`start`, if the caller has read it already: read_start_configuration), or the lattice that
  // run() first relaxes.
  Simulation(const scene::Scene& scene, std::string run_dir,
             std::optional<Particles> start = std::nullopt);
  // Continues from run_dir/checkpoint.bin; the result is bitwise that of an uninterrupted run.
  static Simulation resume(const scene::Scene& scene, std::string run_dir);

  // Runs the relaxation's steps left, then to [run] time. `stop` (set by a signal handler) makes
  // it checkpoint and return early, in the relaxation too; so does reaching `max_steps`
  // production steps in this invocation (for batch slots), if >= 0. With `threads`, each stretch
  // of steps runs on the count it chooses, and its time is recorded there (the bits are the same
  // on any count).
  RunOutcome run(const std::function<void(const Progress&)>& progress,
                 const std::atomic<bool>* stop = nullptr, std::int64_t max_steps = -1,
                 ThreadChoice* threads = nullptr);

  void write_checkpoint() const;
  void write_outputs() const;  // every observer's file, atomically

  // The production engine, or while relaxing() the relaxation's (elastic, noise-free).
  const Engine& engine() const { return *engine_; }
  bool relaxing() const { return relaxing_; }
  double relax_time() const { return scene_.init.relax_time; }
  const std::vector<std::unique_ptr<Observer>>& observers() const { return observers_; }
  double relax_wall_seconds() const { return relax_wall_seconds_; }

 private:
  struct ResumeTag {};
  Simulation(ResumeTag, const scene::Scene& scene, std::string run_dir);
  void check_finite() const;  // NaN/Inf watchdog
  // `steps` steps on the count `threads` chooses, if any, and their time recorded there.
  void run_stretch(std::int64_t steps, ThreadChoice* threads);
  // The relaxation's steps left, in stretches that progress, stop and checkpoint as the
  // production's do; false where `stop` ended it first (a checkpoint then holds its state).
  bool relax(const std::function<void(const Progress&)>& progress, const std::atomic<bool>* stop,
             ThreadChoice* threads);
  // Where the fcc start's nearest sites lie inside the shell, what that does to the relaxation
  // and what to change, for a numerical failure's message; else empty.
  std::string lattice_start_hint() const;
  // The production engine from the relaxed state, and the observers' first samples.
  void finish_relaxation();

  scene::Scene scene_;
  std::string run_dir_;
  std::unique_ptr<Engine> engine_;
  std::vector<std::unique_ptr<Observer>> observers_;
  bool relaxing_ = false;
  double relax_wall_seconds_ = 0;       // accumulated over resumes
  double production_wall_seconds_ = 0;  // accumulated over resumes
};

Physics physics_of(const scene::Scene& scene);

// The configuration that [init] from names, checked against the scene (particle count, finite
// numbers): a scene::SceneError that names the file, the line and what is wrong, so that a run
// can refuse it before it writes anything.
Particles read_start_configuration(const scene::Scene& scene);

// Writes summary.json for a finished run: `threads` its team, at most; with `choice`, how the
// count followed the load.
void write_summary(const Simulation& sim, const scene::Scene& scene, const std::string& run_dir,
                   const RunOutcome& outcome, int threads, const ThreadChoice* choice = nullptr);

}  // namespace granular::md
