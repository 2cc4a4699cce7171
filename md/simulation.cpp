#include "simulation.hpp"

#include <algorithm>
#include <cmath>
#include <fstream>
#include <numbers>

#include <fmt/format.h>
#include <omp.h>
#include <nlohmann/json.hpp>

#include "ars_blocks.hpp"
#include "atomic_file.hpp"
#include "free_memory.hpp"
#include "heating_group.hpp"
#include "initial_state.hpp"
#include "memory_budget.hpp"
#include "openmp_runtime.hpp"
#include "simd_lanes.hpp"
#include "xyz.hpp"

namespace granular::md {
namespace {

using Clock = std::chrono::steady_clock;
// Format 5: a relaxation's checkpoint too (its phase is stored). Format 4 (production only) is
// still read. Format 4 stored the list's skin and first step (an adaptive skin changes between
// builds); format 3 had ARS-4x32-7 kicks (format 2 resumed Philox kicks) and no friction parts.
constexpr char kCheckpointMagic[8] = {'G', 'R', 'N', 'C', 'K', 'P', 'T', '5'};
constexpr char kOldestReadableFormat = '4';
// Without [run] checkpoint_every, a checkpoint is still written every few minutes of wall time.
constexpr double kWallCheckpointSeconds = 300.0;
// The progress, stop and wall-clock checks run at least every kPoll steps (tested every step
// before: a stop request now waits at most 0.2 s at N = 350000, under a millisecond at N = 1000).
constexpr std::int64_t kPoll = 64;

double seconds_since(Clock::time_point start) {
  return std::chrono::duration<double>(Clock::now() - start).count();
}

std::int64_t relaxation_steps(const scene::Scene& s) {
  return std::llround(s.init.relax_time / s.run.dt);
}

}  // namespace

Physics physics_of(const scene::Scene& s) {
  Physics ph;
  ph.shell = {s.potential.V0, s.potential.R1, s.potential.R2};
  if (s.friction) ph.mu = s.friction->mu;
  if (s.heating) ph.xi = s.heating->xi;
  ph.dt = s.run.dt;
  ph.skin = s.run.skin;
  ph.adaptive_skin = s.run.adaptive_skin;
  ph.seed = s.system.seed;
  ph.book_friction_work = s.observe.thermo_every && s.observe.thermo_friction_work;  // W_friction
  return ph;
}

Particles read_start_configuration(const scene::Scene& s) {
  try {
    return io::parse_xyz(io::read_file(*s.init.from), *s.init.from, Box(s.box_length()),
                         static_cast<std::size_t>(s.system.particles));
  } catch (const io::IoError& e) {  // the user's input, not our output: bad input
    throw scene::SceneError(fmt::format("[init] from = \"{}\": {}", *s.init.from, e.what()));
  }
}

Simulation::Simulation(const scene::Scene& scene, std::string run_dir,
                       std::optional<Particles> start)
    : scene_(scene), run_dir_(std::move(run_dir)) {
  const Box box(scene.box_length());
  const auto n = static_cast<std::size_t>(scene.system.particles);
  if (scene.init.from) {  // a user's state is taken as it is: no relaxation
    engine_ = std::make_unique<Engine>(start ? std::move(*start) : read_start_configuration(scene),
                                       box, physics_of(scene));
    observers_ = make_observers(scene, *engine_, run_dir_);
    for (auto& o : observers_) o->observe(*engine_);
    return;
  }
  engine_ =
      std::make_unique<Engine>(lattice_start(n, box, scene.init.temperature, scene.system.seed),
                               box, relaxation_physics(physics_of(scene)));
  relaxing_ = true;
  if (relaxation_steps(scene) == 0) finish_relaxation();
}

void Simulation::finish_relaxation() {
  // The relaxation's engine goes before the production engine comes: side by side, the two had
  // set the run's peak memory (298 bytes a particle at N = 350000 against 184 for one engine).
  const Box box = engine_->box();
  Particles relaxed = relaxed_state(Engine::release_particles(std::move(engine_)));
  return_free_memory();  // its pages, before the production engine's come
  engine_ = std::make_unique<Engine>(std::move(relaxed), box, physics_of(scene_));
  relaxing_ = false;
  observers_ = make_observers(scene_, *engine_, run_dir_);
  for (auto& o : observers_) o->observe(*engine_);
}

Simulation::Simulation(ResumeTag, const scene::Scene& scene, std::string run_dir)
    : scene_(scene), run_dir_(std::move(run_dir)) {}

void Simulation::write_outputs() const {
  for (const auto& o : observers_) o->write(run_dir_);
}

void Simulation::write_checkpoint() const {
  // Outputs first, then the checkpoint: both describe the same step once the rename lands.
  write_outputs();
  // Streamed to the file from the engine's own arrays: a copy of the state and the file built in
  // memory (twice, by ostringstream::str) had added about 370 bytes a particle to the run's peak.
  io::write_file_atomically(run_dir_ + "/checkpoint.bin", [this](std::ostream& out) {
    out.write(kCheckpointMagic, sizeof kCheckpointMagic);
    write_pod(out, static_cast<std::int64_t>(relaxing_));
    const Engine::Counters c = engine_->counters();
    write_pod(out, c.step);
    write_pod(out, c.heating_work_total);
    write_pod(out, c.friction_work_total);
    write_pod(out, c.pending_friction_work);
    write_pod(out, c.random_draws);
    write_pod(out, relax_wall_seconds_);
    write_pod(out, production_wall_seconds_);
    const Particles& p = engine_->particles();
    write_pod(out, static_cast<std::uint64_t>(p.size()));
    for (auto* a : p.real_arrays()) write_doubles(out, *a);
    for (auto* a : p.image_arrays()) write_int32s_as_doubles(out, *a);
    write_int32s_as_doubles(out, p.tag);
    const NeighborList& list = engine_->neighbor_list();
    write_doubles(out, list.reference_x());
    write_doubles(out, list.reference_y());
    write_doubles(out, list.reference_z());
    write_pod(out, c.list_skin);
    write_pod(out, c.list_first_step);
    for (const auto& o : observers_) o->save(out);
  });
  return_free_memory();  // the writer's buffer
}

// Every array of n particles, the list's reference positions among them, and the tags a
// permutation of 0..n-1: the MSD and the frames index by tag, and Engine::restore swaps the
// reference positions with the positions.
static void require_whole_state(const Engine::Saved& saved, std::size_t n,
                                const std::string& path) {
  const Particles& p = saved.particles;
  bool whole = p.tag.size() == n;
  for (const auto* a : p.real_arrays()) whole = whole && a->size() == n;
  for (const auto* a : p.image_arrays()) whole = whole && a->size() == n;
  for (const auto* a : {&saved.list_x, &saved.list_y, &saved.list_z})
    whole = whole && a->size() == n;
  std::vector<bool> seen(whole ? n : 0, false);
  for (std::size_t i = 0; whole && i < n; ++i) {
    const auto t = static_cast<std::size_t>(p.tag[i]);
    whole = p.tag[i] >= 0 && t < n && !seen[t];
    if (whole) seen[t] = true;
  }
  if (!whole)
    throw io::IoError(fmt::format(
        "'{}' is corrupt: its arrays are not those of {} particles with distinct tags", path, n));
}

Simulation Simulation::resume(const scene::Scene& scene, std::string run_dir) {
  Simulation sim(ResumeTag{}, scene, std::move(run_dir));
  const std::string path = sim.run_dir_ + "/checkpoint.bin";
  // Read as a stream: the whole file in memory, twice, had been 256 bytes a particle.
  std::ifstream in(path, std::ios::binary);
  if (!in) throw io::IoError(fmt::format("cannot read '{}'", path));
  char magic[8];
  in.read(magic, 8);
  const bool granular = in && std::equal(magic, magic + 7, kCheckpointMagic);
  if (granular && !(kOldestReadableFormat <= magic[7] && magic[7] <= kCheckpointMagic[7]))
    throw io::IoError(fmt::format(
        "'{}' is a granular checkpoint of format {}; this build reads formats {} to {}: run the "
        "scene again from the start",
        path, magic[7], kOldestReadableFormat, kCheckpointMagic[7]));
  if (!granular) throw io::IoError(fmt::format("'{}' is not a granular checkpoint", path));
  std::int64_t relaxing = 0;  // format 4 saved production runs only
  if (magic[7] >= '5') read_pod(in, relaxing);
  sim.relaxing_ = relaxing != 0;
  Engine::Saved saved;
  read_pod(in, saved.counters.step);
  read_pod(in, saved.counters.heating_work_total);
  read_pod(in, saved.counters.friction_work_total);
  read_pod(in, saved.counters.pending_friction_work);
  read_pod(in, saved.counters.random_draws);
  read_pod(in, sim.relax_wall_seconds_);
  read_pod(in, sim.production_wall_seconds_);
  Particles& p = saved.particles;
  std::uint64_t n = 0;
  read_pod(in, n);
  if (n != static_cast<std::uint64_t>(scene.system.particles))
    throw io::IoError(
        fmt::format("'{}' holds {} particles, the scene {}", path, n, scene.system.particles));
  p.resize(n);
  for (auto* a : p.real_arrays()) read_doubles(in, *a);
  for (auto* a : p.image_arrays()) read_int32s_as_doubles(in, *a);
  read_int32s_as_doubles(in, p.tag);
  read_doubles(in, saved.list_x);
  read_doubles(in, saved.list_y);
  read_doubles(in, saved.list_z);
  require_whole_state(saved, n, path);
  read_pod(in, saved.counters.list_skin);
  read_pod(in, saved.counters.list_first_step);
  const Box box(scene.box_length());
  if (sim.relaxing_) {  // no observers yet: they start from the relaxed state
    sim.engine_ = Engine::restore(std::move(saved), box, relaxation_physics(physics_of(scene)));
    return sim;
  }
  sim.engine_ = Engine::restore(std::move(saved), box, physics_of(scene));
  sim.observers_ = make_observers(scene, *sim.engine_, sim.run_dir_);
  for (auto& o : sim.observers_) o->load(in);
  return sim;
}

void Simulation::check_finite() const {
  const Particles& p = engine_->particles();
  for (std::size_t i = 0; i < p.size(); ++i) {
    const double s = p.x[i] + p.y[i] + p.z[i] + p.vx[i] + p.vy[i] + p.vz[i];
    if (!std::isfinite(s))
      throw NumericalError(fmt::format(
          "step {} (t = {:.6g}): particle {} has a non-finite position or velocity; the last "
          "checkpoint is intact. Reduce [run] dt",
          engine_->step_count(), engine_->time(), p.tag[i]));
  }
}

void Simulation::run_stretch(std::int64_t steps, ThreadChoice* threads) {
  if (threads) omp_set_num_threads(threads->threads());
  const auto start = Clock::now();
  engine_->run_steps(steps);
  if (threads)
    threads->record(static_cast<double>(engine_->particles().size()) * static_cast<double>(steps),
                    seconds_since(start));
}

std::string Simulation::lattice_start_hint() const {
  const double nearest = fcc_nearest_site_distance(engine_->particles().size(), engine_->box());
  const double R2 = scene_.potential.R2;
  if (nearest >= R2) return "";
  // Four sites per cubic cell of edge a, the nearest a / sqrt(2) apart: they clear R2 while
  // phi = 4 (pi / 6) R1^3 / a^3 < (pi / 6) sqrt(2) (R1 / R2)^3.
  const double clear_below =
      std::numbers::pi / 6.0 * std::sqrt(2.0) * std::pow(scene_.potential.R1 / R2, 3);
  return fmt::format(
      ". It happened in the relaxation of the fcc start, whose nearest sites at [system] "
      "volume_fraction = {:g} are {:.4g} apart, inside the shell (R2 = {:g}), whose energy "
      "heated it: besides a smaller dt, a lower volume_fraction (a full lattice clears R2 below "
      "{:.3g}) or a configuration to start from ([init] from) avoids that",
      scene_.system.volume_fraction, nearest, R2, clear_below);
}

bool Simulation::relax(const std::function<void(const Progress&)>& progress,
                       const std::atomic<bool>* stop, ThreadChoice* threads) {
  const std::int64_t end_step = relaxation_steps(scene_);
  const auto start = Clock::now();
  auto last_report = start, last_checkpoint = start;
  const std::int64_t first_step = engine_->step_count();
  const double start_time = engine_->time();
  const double n = static_cast<double>(engine_->particles().size());
  const double wall_before = relax_wall_seconds_;  // of earlier invocations
  auto account_wall = [&] { relax_wall_seconds_ = wall_before + seconds_since(start); };
  // Stretches of at most kPoll steps, as in run() (the bits do not depend on them). The paper's
  // relaxation (N = 350000, 1e5 steps) takes minutes.
  constexpr std::int64_t kWatchdogSteps = 1000;
  while (engine_->step_count() < end_step) {
    const std::int64_t s0 = engine_->step_count();
    try {
      run_stretch(std::min(end_step - s0, kPoll - s0 % kPoll), threads);
    } catch (const NumericalError& e) {
      throw NumericalError(e.what() + lattice_start_hint());
    }
    const std::int64_t s = engine_->step_count();
    if (s % kWatchdogSteps == 0 || s == end_step) check_finite();
    const bool stopping = stop && stop->load();
    if (stopping ||
        (s < end_step && s % 256 == 0 && seconds_since(last_checkpoint) > kWallCheckpointSeconds)) {
      account_wall();
      write_checkpoint();
      if (stopping) return false;
      last_checkpoint = Clock::now();
    }
    if (progress && s % kPoll == 0 && seconds_since(last_report) > 0.5) {
      last_report = Clock::now();
      const double wall = seconds_since(start);
      progress({engine_->time(), scene_.init.relax_time, start_time, wall,
                n * static_cast<double>(s - first_step) / std::max(wall, 1e-9),
                omp_get_max_threads(), /*relaxing=*/true});
    }
  }
  account_wall();
  finish_relaxation();
  return true;
}

RunOutcome Simulation::run(const std::function<void(const Progress&)>& progress,
                           const std::atomic<bool>* stop, std::int64_t max_steps,
                           ThreadChoice* threads) {
  if (relaxing_ && !relax(progress, stop, threads)) return RunOutcome{};
  const double dt = scene_.run.dt;
  const std::int64_t end_step = std::llround(scene_.run.time / dt);
  const std::int64_t checkpoint_steps =
      scene_.run.checkpoint_every ? steps_per(*scene_.run.checkpoint_every, dt) : 0;
  // The watchdog runs on thermo steps, or every 1000 steps if there are none: O(N), rare.
  const std::int64_t watchdog_steps =
      scene_.observe.thermo_every ? steps_per(*scene_.observe.thermo_every, dt) : 1000;
  const auto start = Clock::now();
  auto last_report = start, last_checkpoint = start;
  const std::int64_t first_step = engine_->step_count();
  const double start_time = engine_->time();
  const double n = static_cast<double>(engine_->particles().size());
  // The engine runs to the next step at which anything below can happen: an observer, the
  // watchdog, a checkpoint, the end or the step budget, and at least every kPoll steps the
  // progress, stop and wall-clock checks. Between them a frictionless, unheated engine fuses
  // each step's second half-kick with the next one's first.
  auto steps_to_next_event = [&](std::int64_t s) {
    auto to_multiple = [s](std::int64_t every) { return every - s % every; };
    std::int64_t k = std::min({end_step - s, to_multiple(kPoll), to_multiple(watchdog_steps)});
    if (checkpoint_steps) k = std::min(k, to_multiple(checkpoint_steps));
    if (max_steps >= 0) k = std::min(k, std::max<std::int64_t>(1, first_step + max_steps - s));
    for (const auto& o : observers_) k = std::min(k, to_multiple(o->interval()));
    return std::max<std::int64_t>(1, k);
  };
  RunOutcome outcome;
  while (engine_->step_count() < end_step) {
    run_stretch(steps_to_next_event(engine_->step_count()), threads);
    const std::int64_t s = engine_->step_count();
    if (s % watchdog_steps == 0) check_finite();
    for (auto& o : observers_)
      if (o->due(s)) o->observe(*engine_);
    const bool stopping = (stop && stop->load()) || (max_steps >= 0 && s - first_step >= max_steps);
    if ((checkpoint_steps && s % checkpoint_steps == 0) || stopping ||
        (s % 256 == 0 && seconds_since(last_checkpoint) > kWallCheckpointSeconds)) {
      write_checkpoint();
      last_checkpoint = Clock::now();
    }
    if (stopping) {
      outcome.wall_seconds = seconds_since(start);
      outcome.steps = s - first_step;
      production_wall_seconds_ += outcome.wall_seconds;
      return outcome;
    }
    if (progress && s % 64 == 0 && seconds_since(last_report) > 0.5) {
      last_report = Clock::now();
      const double wall = seconds_since(start);
      progress({engine_->time(), scene_.run.time, start_time, wall,
                n * static_cast<double>(s - first_step) / std::max(wall, 1e-9),
                omp_get_max_threads()});
    }
  }
  outcome.complete = true;
  outcome.wall_seconds = seconds_since(start);
  outcome.steps = engine_->step_count() - first_step;
  production_wall_seconds_ += outcome.wall_seconds;
  write_outputs();
  return outcome;
}

void write_summary(const Simulation& sim, const scene::Scene& scene, const std::string& run_dir,
                   const RunOutcome& outcome, int threads, const ThreadChoice* choice) {
  const Engine& e = sim.engine();
  const double n = static_cast<double>(e.particles().size());
  nlohmann::json j;
  j["status"] = "complete";
  j["particles"] = scene.system.particles;
  j["volume_fraction"] = scene.system.volume_fraction;
  j["box_length"] = e.box().L;
  j["time"] = e.time();
  j["steps"] = e.step_count();
  j["threads"] = threads;
  j["openmp_runtime"] = openmp_runtime_name();  // throughput depends on it (CMakeLists.txt)
  j["vector_kernels"] = {{"pair_rows", vector_kernels_form()},
                         {"heating_loop", heating_loop_form()},
                         {"random_blocks", random_blocks_engine()}};
  if (choice) {
    nlohmann::json rates;  // each count's last window, atom-steps/s
    for (int t : choice->counts()) rates[std::to_string(t)] = choice->last_rate(t);
    j["threads_followed_load"] = {{"probes", choice->probes()},
                                  {"changes", choice->changes()},
                                  {"in_use", choice->in_use()},
                                  {"last_rates", rates}};
  }
  j["operations"] = e.operations();
  j["random_draws"] = e.random_draws();
  j["neighbor_list_builds"] = e.neighbor_list().builds();
  j["neighbor_list_skin"] = {{"adaptive", e.physics().adaptive_skin},
                             {"last", e.neighbor_list().skin()}};
  // The process's peak: a resumed run's is that of the process that finished it.
  j["peak_memory_bytes"] = peak_resident_bytes();
  j["relax_wall_seconds"] = sim.relax_wall_seconds();
  j["wall_seconds"] = outcome.wall_seconds;
  j["atom_steps_per_second"] =
      outcome.wall_seconds > 0 ? n * static_cast<double>(outcome.steps) / outcome.wall_seconds : 0;
  const double kin = e.kinetic_energy(), pot = e.potential_energy();
  j["final"] = {{"T", 2.0 * kin / 3.0},
                {"E_kin", kin},
                {"E_pot", pot},
                {"W_friction", std::isnan(e.friction_work()) ? nlohmann::json(nullptr)
                                                             : nlohmann::json(e.friction_work())},
                {"W_heating", e.heating_work()}};
  io::write_file_atomically(run_dir + "/summary.json", j.dump(2) + "\n");
}

}  // namespace granular::md
