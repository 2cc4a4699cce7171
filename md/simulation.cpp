#include "simulation.hpp"

#include <algorithm>
#include <cmath>
#include <fstream>
#include <sstream>

#include <fmt/format.h>
#include <omp.h>
#include <nlohmann/json.hpp>

#include "atomic_file.hpp"
#include "initial_state.hpp"
#include "openmp_runtime.hpp"
#include "xyz.hpp"

namespace granular::md {
namespace {

using Clock = std::chrono::steady_clock;
// Format 4: the list's skin and first step are stored (an adaptive skin changes between builds).
// Format 3 had ARS-4x32-7 kicks (format 2 resumed Philox kicks) and no friction parts.
constexpr char kCheckpointMagic[8] = {'G', 'R', 'N', 'C', 'K', 'P', 'T', '4'};
// Without [run] checkpoint_every, a checkpoint is still written every few minutes of wall time.
constexpr double kWallCheckpointSeconds = 300.0;

double seconds_since(Clock::time_point start) {
  return std::chrono::duration<double>(Clock::now() - start).count();
}

Particles initial_particles(const scene::Scene& s, const Box& box, double& relax_wall) {
  const auto n = static_cast<std::size_t>(s.system.particles);
  if (s.init.from)  // a user's state is taken as it is: no relaxation
    return io::parse_xyz(io::read_file(*s.init.from), *s.init.from, box, n);
  const auto start = Clock::now();
  Particles relaxed = relaxed_lattice(n, box, s.init.temperature, s.system.seed, physics_of(s),
                                      std::llround(s.init.relax_time / s.run.dt));
  relax_wall = seconds_since(start);
  return relaxed;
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
  ph.book_friction_work = s.observe.thermo_every.has_value();  // thermo.csv's W_friction
  return ph;
}

Simulation::Simulation(const scene::Scene& scene, std::string run_dir)
    : scene_(scene), run_dir_(std::move(run_dir)) {
  const Box box(scene.box_length());
  engine_ = std::make_unique<Engine>(initial_particles(scene, box, relax_wall_seconds_), box,
                                     physics_of(scene));
  observers_ = make_observers(scene, *engine_, run_dir_);
  for (auto& o : observers_) o->observe(*engine_);
}

Simulation::Simulation(ResumeTag, const scene::Scene& scene, std::string run_dir)
    : scene_(scene), run_dir_(std::move(run_dir)) {}

void Simulation::write_outputs() const {
  for (const auto& o : observers_) o->write(run_dir_);
}

void Simulation::write_checkpoint() const {
  std::ostringstream out;
  out.write(kCheckpointMagic, sizeof kCheckpointMagic);
  Engine::Saved saved = engine_->save();
  write_pod(out, saved.step);
  write_pod(out, saved.heating_work_total);
  write_pod(out, saved.friction_work_total);
  write_pod(out, saved.pending_friction_work);
  write_pod(out, saved.random_draws);
  write_pod(out, relax_wall_seconds_);
  write_pod(out, production_wall_seconds_);
  Particles& p = saved.particles;
  write_pod(out, static_cast<std::uint64_t>(p.size()));
  for (auto* a : p.real_arrays()) write_doubles(out, *a);
  for (auto* a : p.image_arrays()) {
    std::vector<double> as_real(a->begin(), a->end());
    write_doubles(out, as_real);
  }
  std::vector<double> tags(p.tag.begin(), p.tag.end());
  write_doubles(out, tags);
  write_doubles(out, saved.list_x);
  write_doubles(out, saved.list_y);
  write_doubles(out, saved.list_z);
  write_pod(out, saved.list_skin);
  write_pod(out, saved.list_first_step);
  for (const auto& o : observers_) o->save(out);
  // Outputs first, then the checkpoint: both describe the same step once the rename lands.
  write_outputs();
  io::write_file_atomically(run_dir_ + "/checkpoint.bin", out.str());
}

Simulation Simulation::resume(const scene::Scene& scene, std::string run_dir) {
  Simulation sim(ResumeTag{}, scene, std::move(run_dir));
  const std::string path = sim.run_dir_ + "/checkpoint.bin";
  std::istringstream in(io::read_file(path));
  char magic[8];
  in.read(magic, 8);
  if (in && std::equal(magic, magic + 7, kCheckpointMagic) && magic[7] != kCheckpointMagic[7])
    throw io::IoError(fmt::format(
        "'{}' is a granular checkpoint of format {}; this build reads format {} only: run the "
        "scene again from the start",
        path, magic[7], kCheckpointMagic[7]));
  if (!in || !std::equal(magic, magic + 8, kCheckpointMagic))
    throw io::IoError(fmt::format("'{}' is not a granular checkpoint", path));
  Engine::Saved saved;
  read_pod(in, saved.step);
  read_pod(in, saved.heating_work_total);
  read_pod(in, saved.friction_work_total);
  read_pod(in, saved.pending_friction_work);
  read_pod(in, saved.random_draws);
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
  std::vector<double> buffer;
  for (auto* a : p.image_arrays()) {
    read_doubles(in, buffer);
    a->assign(buffer.begin(), buffer.end());
  }
  read_doubles(in, buffer);
  p.tag.assign(buffer.begin(), buffer.end());
  read_doubles(in, saved.list_x);
  read_doubles(in, saved.list_y);
  read_doubles(in, saved.list_z);
  read_pod(in, saved.list_skin);
  read_pod(in, saved.list_first_step);
  const Box box(scene.box_length());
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

RunOutcome Simulation::run(const std::function<void(const Progress&)>& progress,
                           const std::atomic<bool>* stop, std::int64_t max_steps,
                           ThreadChoice* threads) {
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
  const double n = static_cast<double>(engine_->particles().size());
  // The engine runs to the next step at which anything below can happen: an observer, the
  // watchdog, a checkpoint, the end or the step budget, and at least every kPoll steps the
  // progress, stop and wall-clock checks (tested every step before, now at most kPoll = 64 steps
  // apart: a stop request waits at most 0.2 s at N = 350000, under a millisecond at N = 1000).
  // Between them a frictionless, unheated engine fuses each step's second half-kick with the
  // next one's first.
  constexpr std::int64_t kPoll = 64;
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
    const std::int64_t steps = steps_to_next_event(engine_->step_count());
    if (threads) omp_set_num_threads(threads->threads());
    const auto stretch = Clock::now();
    engine_->run_steps(steps);
    if (threads) threads->record(n * static_cast<double>(steps), seconds_since(stretch));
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
      progress({engine_->time(), scene_.run.time, wall,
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
