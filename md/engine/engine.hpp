// The MD engine: state, neighbour list, one pair-force kernel and (if the scene heats) the
// white-noise updater, advanced by velocity Verlet. It is built from the scene's physics alone;
// what the scene leaves out is never constructed, so it costs nothing on the hot path.
#pragma once

#include <array>
#include <cstdint>
#include <limits>
#include <memory>
#include <optional>
#include <stdexcept>
#include <string>
#include <vector>

#include "box.hpp"
#include "contact_laws.hpp"
#include "heating.hpp"
#include "neighbor_list.hpp"
#include "pair_forces.hpp"
#include "particles.hpp"
#include "skin_choice.hpp"

namespace granular::md {

// The state cannot be advanced correctly (a pair inside the hard core, a NaN): the message names
// the step, the particles and what to change.
class NumericalError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

struct Physics {
  ShellPotential shell{10.0, 1.0, 1.1};
  std::optional<double> mu;  // friction on if set
  std::optional<double> xi;  // heating on if set
  double dt = 0.0005;
  double skin = 0.15;  // the first list's, and every list's unless adaptive_skin
  // Each rebuild chooses the next list's skin from how the last one lived (skin_choice.hpp). The
  // forces are those of any skin; the bits are not (the pairs are summed in another order).
  bool adaptive_skin = false;
  std::uint64_t seed = 1;
  // Whether friction_work() is booked: it needs the friction part of each force kept apart and
  // two more sums per particle and step: a booked step runs at 0.79 to 0.93 of an unbooked one's
  // rate at N = 32000 and 0.75 to 0.90 at N = 350000 (README, performance). The trajectory is the
  // same bits either way. A scene books it when it names the thermo observable, which writes it.
  bool book_friction_work = true;

  bool friction() const { return mu && *mu > 0.0; }
  bool books_friction_work() const { return friction() && book_friction_work; }
};

struct SweepFindings;  // swept_step.cpp

class PairForce {
 public:
  virtual ~PairForce() = default;
  // Adds the pair forces to zeroed forces; with hooks, runs them around the rows (slab_sweep.hpp),
  // and then the hooks zero the forces.
  virtual CoreOverlap compute(Particles& p, const NeighborList& list, const Box& box,
                              SweepHooks* hooks) const = 0;
  // Two steps' forces in one sweep, the hooks' kicks and drifts around them (paired_sweep.hpp).
  virtual PairedSweepOutcome compute_pair(Particles& p, const NeighborList& list, const Box& box,
                                          PairedSweepHooks& hooks) const = 0;
  virtual const char* name() const = 0;
};

std::unique_ptr<PairForce> make_pair_force(const Physics& physics);

class Engine {
 public:
  Engine(Particles particles, Box box, Physics physics, std::int64_t first_step = 0);
  Engine(const Engine&) = delete;
  Engine& operator=(const Engine&) = delete;

  void step() { run_steps(1); }  // one velocity-Verlet step plus heating; throws NumericalError
  // n steps. Without heating and friction books, a step's second half-kick and the next step's
  // first are one pass over the particles; with heating, the removal of a step's mean velocity
  // and the next step's first half-kick. The same operations, so the same bits as n calls of
  // step(); the velocities are those of whole steps only when it returns.
  void run_steps(std::int64_t n);

  Particles& particles() { return particles_; }
  const Particles& particles() const { return particles_; }
  const Box& box() const { return box_; }
  const Physics& physics() const { return physics_; }
  const NeighborList& neighbor_list() const { return list_; }
  std::int64_t step_count() const { return step_; }
  double time() const { return static_cast<double>(step_) * physics_.dt; }

  // Per particle.
  double kinetic_energy() const;
  double potential_energy() const;
  // Cumulative energy removed by friction, >= 0; NaN where friction acts unbooked (Physics).
  double friction_work() const;
  double heating_work() const { return heating_work_ / static_cast<double>(particles_.size()); }
  void set_heating_work_total(double w) { heating_work_ = w; }

  // What this engine was built with: the kernel's name and each updater, for tests and logs.
  std::vector<std::string> operations() const;
  std::uint64_t random_draws() const { return heating_ ? heating_->draws() : 0; }
  // Whether steps run as one sweep over the slabs (swept_step.cpp) or as separate passes: by
  // default swept from kSweptStepsFrom particles. The bits are the same either way; tests and
  // `bench md` choose. Swept against the passes (README, performance): 1.09x to 1.67x at N =
  // 350000 on one thread and 0.98x to 1.53x on two, but 0.94x to 1.06x from N = 4000 to 64000
  // (one thread, in one process), where the passes stream from L2 or L3 and a sweep only adds
  // its bookkeeping.
  enum class SweptSteps { kBySize, kAlways, kNever };
  static constexpr std::size_t kSweptStepsFrom = 65536;
  void set_swept_steps(SweptSteps sweeping) { sweeping_ = sweeping; }
  std::int64_t swept_steps() const { return swept_steps_; }  // so far
  // Whether swept steps without heating and books run two to a sweep (swept_pair.cpp): by
  // default on a team of one thread, where a pair gained 0.98x to 1.15x at N = 350000 (1.09x
  // to 1.15x at phi 0.40), and not on more, where two threads measured 0.93x to 1.05x (README,
  // performance). The bits are the same either way; tests and `bench md` choose.
  enum class PairedSteps { kOnOneThread, kAlways, kNever };
  void set_paired_steps(PairedSteps pairing) { pairing_ = pairing; }
  std::int64_t paired_steps() const { return paired_steps_; }  // so far, of the swept steps

  // A saved engine: its counters, its particles (which carry their forces) and the list's
  // reference positions, from which the list is rebuilt, so that stepping on is bitwise
  // identical to never having stopped. A checkpoint writes them from the engine itself
  // (counters(), particles(), neighbor_list()): a copy of them had been 112 bytes a particle on
  // top of the run's peak.
  struct Counters {
    std::int64_t step = 0;
    double heating_work_total = 0;
    double friction_work_total = 0;
    double pending_friction_work = 0;  // of the next step's first half-kick, booked ahead
    std::uint64_t random_draws = 0;
    double list_skin = 0;
    std::int64_t list_first_step = 0;  // the first step whose forces the list computed
  };
  struct Saved {
    Counters counters;
    Particles particles;
    std::vector<double> list_x, list_y, list_z;
  };
  Counters counters() const;
  static std::unique_ptr<Engine> restore(Saved saved, Box box, Physics physics);
  // The particles, taken out of an engine that is done, so that the next engine can be built
  // after this one's list and buffers are gone rather than beside them.
  static Particles release_particles(std::unique_ptr<Engine> engine) {
    return std::move(engine->particles_);
  }

 private:
  Particles particles_;
  Box box_;
  Physics physics_;
  NeighborList list_;
  std::unique_ptr<PairForce> force_;
  std::optional<WhiteNoiseHeating> heating_;
  std::int64_t step_ = 0;
  double heating_work_ = 0.0;
  double friction_work_ = 0.0;          // total, through the present state
  double pending_friction_work_ = 0.0;  // the next first half-kick's, booked ahead
  // The mean velocity of the last step's heating, removed by the next step's first pass or, at
  // the end of run_steps, by a pass of its own; empty between calls.
  std::optional<std::array<double, 3>> mean_to_remove_;
  // A bound on any particle's displacement since the list's last build (kick_and_drift);
  // unknown after a restore, which therefore tests every particle until the next build.
  double travelled_ = std::numeric_limits<double>::infinity();
  // A bound on any particle's speed after the next step's kick (with heating its first
  // half-kick, without it also the last step's second), found by the step before it
  // (swept_step.cpp, swept_pair.cpp); infinite where unknown, as at each run_steps call.
  double next_speed_bound_ = std::numeric_limits<double>::infinity();
  SweptSteps sweeping_ = SweptSteps::kBySize;
  // The list's first step (the first whose forces it computed), and with adaptive_skin its census.
  std::int64_t list_first_step_ = 0;
  ListCensus list_census_;
  std::int64_t swept_steps_ = 0;
  std::int64_t paired_steps_ = 0;
  PairedSteps pairing_ = PairedSteps::kOnOneThread;

  template <bool kFriction>
  void advance();
  void advance_fusing_kicks(std::int64_t n);
  // Steps as one sweep over the slabs (swept_step.cpp). Without heating and books every step is
  // one, and one that finds a particle past the list's trigger stops, rebuilds the list and
  // computes the forces anew. A heated step's blocks are finished in the sweep, which then
  // cannot stop: it runs only where the speed bound keeps every particle short of the trigger.
  bool sweeps_steps() const {
    return sweeping_ == SweptSteps::kAlways ||
           (sweeping_ == SweptSteps::kBySize && particles_.size() >= kSweptStepsFrom);
  }
  template <int kKicks>
  void advance_swept_kicks();
  bool pairs_steps() const;
  // Two steps in one sweep, without heating and books, where next_step_cannot_trigger():
  // the second step may stop as advance_swept_kicks does.
  void advance_swept_pair();
  // Whether next_speed_bound_ keeps every particle short of the list's trigger in the next step.
  bool next_step_cannot_trigger() const;
  // The largest |v + h f|^2 over the particles, in a pass of its own.
  double largest_kicked_speed2(double h) const;
  template <bool kFriction>
  void advance_heated_swept();
  // Without heating, with the books: each block's second half-kick and books in the sweep.
  void advance_booked_swept();
  template <int kKicks, class Finish>
  SweepFindings sweep_step(const std::array<double, 3>* mean, Finish& finish, bool finishes);
  // The bound's pass after a heated step that was not swept: the largest |v + h f|, plus |mean|;
  // none where the step's own travel, `step_travel`, would already bring the next to the trigger.
  void find_speed_bound(const std::array<double, 3>& mean, double step_travel);
  // A new list for the forces of step `first_step` onwards, with adaptive_skin of the skin that
  // the last list's life and census choose.
  void rebuild_list(std::int64_t first_step);
  void compute_forces(SweepHooks* hooks = nullptr);  // into zeroed forces, unless hooked
  // NumericalError naming the pair, r, the temperature and the remedy, if `overlap` found one.
  void throw_if_inside_core(const CoreOverlap& overlap) const;
  // A pair's first step met the core: the error, at that step's state (swept_pair.cpp).
  [[noreturn]] void report_first_of_pair_in_core();
  void book_friction_work(const std::array<double, 2>& sums);
  double next_kick_friction_work() const;
  // The first half-kick's friction work, booked ahead by the last step (book_friction_work).
  void book_first_kick_friction_work() {
    friction_work_ += pending_friction_work_;
    pending_friction_work_ = 0.0;
  }
  struct NoSetup {};
  Engine(NoSetup, Particles particles, Box box, Physics physics);
};

}  // namespace granular::md
