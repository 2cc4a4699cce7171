#include "engine.hpp"

#include <algorithm>
#include <cmath>
#include <limits>

#include <fmt/format.h>

#include "particle_passes.hpp"
#include "reduction.hpp"

namespace granular::md {
namespace {

template <class Law>
class PairForceWith final : public PairForce {
 public:
  PairForceWith(ShellPotential shell, Law law) : shell_(shell), law_(law) {}
  CoreOverlap compute(Particles& p, const NeighborList& list, const Box& box,
                      SweepHooks* hooks) const override {
    return compute_pair_forces(p, list, box, shell_, law_, hooks);
  }
  PairedSweepOutcome compute_pair(Particles& p, const NeighborList& list, const Box& box,
                                  PairedSweepHooks& hooks) const override {
    return sweep_pair_forces(p, list, box, shell_, law_, hooks);
  }
  const char* name() const override { return Law::kName; }

 private:
  ShellPotential shell_;
  Law law_;
};

}  // namespace

template <class Law>
static std::unique_ptr<PairForce> pair_force_with(const ShellPotential& shell, Law law) {
  return std::make_unique<PairForceWith<Law>>(shell, law);
}

std::unique_ptr<PairForce> make_pair_force(const Physics& physics) {
  if (physics.books_friction_work())
    return pair_force_with(physics.shell, SolidFriction{*physics.mu, physics.dt});
  if (physics.friction())
    return pair_force_with(physics.shell, UnbookedSolidFriction{*physics.mu, physics.dt});
  return pair_force_with(physics.shell, Frictionless{});
}

Engine::Engine(Particles particles, Box box, Physics physics, std::int64_t first_step)
    : Engine(NoSetup{}, std::move(particles), box, physics) {
  step_ = first_step;
  rebuild_list(step_);  // which returns the forces zero
  compute_forces();
  if (particles_.has_friction_forces()) {
    pending_friction_work_ = next_kick_friction_work();
    zero_friction_parts(particles_, 0, particles_.size());  // zero between steps (Particles)
  }
}

// Builds what the physics names (heating; the friction parts for the books, kept if the
// particles carry them) but neither the list nor the forces.
Engine::Engine(NoSetup, Particles particles, Box box, Physics physics)
    : particles_(std::move(particles)),
      box_(box),
      physics_(physics),
      list_(physics.shell.R2, physics.skin),
      force_(make_pair_force(physics)) {
  if (physics_.xi && *physics_.xi > 0.0) heating_.emplace(*physics_.xi, physics_.dt, physics_.seed);
  if (!physics_.books_friction_work())
    particles_.disable_friction_forces();
  else if (!particles_.has_friction_forces())
    particles_.enable_friction_forces();
}

Engine::Counters Engine::counters() const {
  return {step_,          heating_work_, friction_work_,  pending_friction_work_,
          random_draws(), list_.skin(),  list_first_step_};
}

std::unique_ptr<Engine> Engine::restore(Saved saved, Box box, Physics physics) {
  std::unique_ptr<Engine> e(new Engine(NoSetup{}, std::move(saved.particles), box, physics));
  const Counters& c = saved.counters;
  e->step_ = c.step;
  e->heating_work_ = c.heating_work_total;
  e->friction_work_ = c.friction_work_total;
  e->pending_friction_work_ = c.pending_friction_work;
  if (e->heating_) e->heating_->set_draws(c.random_draws);
  e->list_.set_skin(c.list_skin);
  e->list_first_step_ = c.list_first_step;
  e->list_.restore(e->particles_, box, std::move(saved.list_x), std::move(saved.list_y),
                   std::move(saved.list_z));
  if (physics.adaptive_skin) e->list_census_ = census_of(e->list_, box, physics.shell.R2);
  // Zero between steps (Particles), whatever a saved state carries: their work is booked in its
  // pending_friction_work already.
  zero_friction_parts(e->particles_, 0, e->particles_.size());
  return e;
}

void Engine::rebuild_list(std::int64_t first_step) {
  if (physics_.adaptive_skin && list_census_.rows > 0)  // not at the first build: no life yet
    list_.set_skin(next_skin(list_.skin(), list_census_, first_step - list_first_step_,
                             largest_skin(box_, physics_.shell.R2)));
  list_.rebuild(particles_, box_);
  list_first_step_ = first_step;
  if (physics_.adaptive_skin) list_census_ = census_of(list_, box_, physics_.shell.R2);
  travelled_ = 0.0;
}

void Engine::compute_forces(SweepHooks* hooks) {
  throw_if_inside_core(force_->compute(particles_, list_, box_, hooks));
}

void Engine::throw_if_inside_core(const CoreOverlap& overlap) const {
  if (overlap.found) {
    const double T = 2.0 * kinetic_energy() / 3.0;
    throw NumericalError(fmt::format(
        "step {} (t = {:.6g}): particles {} and {} are at r = {:.6g}, inside the hard core R1 = "
        "{:g}, where the force is undefined. The step dt = {:g} is too large for this temperature "
        "(T = {:.4g}): reduce [run] dt",
        step_, time(), overlap.tag_i, overlap.tag_j, overlap.r, physics_.shell.R1, physics_.dt, T));
  }
}

void Engine::run_steps(std::int64_t n) {
  if (n <= 0) return;
  next_speed_bound_ = std::numeric_limits<double>::infinity();  // the caller may have changed v
  if (!heating_ && !particles_.has_friction_forces()) return advance_fusing_kicks(n);
  for (std::int64_t k = 0; k < n; ++k)
    if (particles_.has_friction_forces())
      advance<true>();
    else
      advance<false>();
  if (mean_to_remove_) {  // the last step's: the state is a whole step's on return
    WhiteNoiseHeating::remove_mean(particles_, *mean_to_remove_);
    mean_to_remove_.reset();
  }
}

// n steps of velocity Verlet without heating or friction books, each step's second half-kick
// in the pass of the next step's first; each step one sweep where the engine sweeps them.
void Engine::advance_fusing_kicks(std::int64_t n) {
  const double dt = physics_.dt, half = 0.5 * dt;
  if (sweeps_steps()) {
    advance_swept_kicks<1>();
    // Two steps to a sweep where the speed bound keeps the first short of the trigger
    // (swept_pair.cpp). Where it does not, near a build, one step to a sweep until the next
    // build, without the bound's pass at each.
    std::int64_t unpaired_after_build = -1;
    for (std::int64_t k = 1; k < n;) {
      if (pairs_steps() && n - k >= 2 && list_.builds() != unpaired_after_build) {
        if (!std::isfinite(next_speed_bound_))  // after a build, and at the call's first pair
          next_speed_bound_ = speed_bound(largest_kicked_speed2(dt), {0.0, 0.0, 0.0});
        if (next_step_cannot_trigger()) {
          advance_swept_pair();
          k += 2;
          continue;
        }
        unpaired_after_build = list_.builds();
      }
      advance_swept_kicks<2>();
      next_speed_bound_ = std::numeric_limits<double>::infinity();
      ++k;
    }
  } else {
    bool rebuild = kick_and_drift<1>(particles_, half, list_, box_, dt, travelled_);
    for (std::int64_t k = 1;; ++k) {
      if (rebuild) rebuild_list(step_ + 1);
      ++step_;
      compute_forces();
      if (k == n) break;
      rebuild = kick_and_drift<2>(particles_, half, list_, box_, dt, travelled_);
    }
  }
  second_half_kick(particles_, half);
}

template <bool kFriction>
void Engine::advance() {
  // These steps finish blocks in their sweep (the heating, or the books' second half-kick), so
  // a sweep cannot stop: it runs only where the speed bound keeps every particle short of the
  // trigger (swept_step.cpp). Unheated steps without books go to advance_fusing_kicks.
  if (sweeps_steps() && next_step_cannot_trigger()) {
    if (heating_) return advance_heated_swept<kFriction>();
    if constexpr (kFriction) return advance_booked_swept();
  }
  const double dt = physics_.dt, half = 0.5 * dt;
  if constexpr (kFriction) book_first_kick_friction_work();
  // The last step's heating left its mean velocity to this pass (heating.hpp).
  const double before = travelled_;
  const bool rebuild =
      kick_and_drift(particles_, half, list_, box_, dt, travelled_, mean_to_remove_);
  mean_to_remove_.reset();
  if (rebuild) rebuild_list(step_ + 1);
  ++step_;
  compute_forces();
  const double step_travel = travelled_ - before;
  Particles& p = particles_;
  if (heating_) {  // the second half-kick, and the books, inside the heating's pass
    const auto pass = heating_->kick</*kHalfKick=*/true, kFriction>(p, step_, half);
    heating_work_ += pass.energy_added;
    mean_to_remove_ = pass.mean;
    if constexpr (kFriction) book_friction_work(pass.extra);
    if (sweeps_steps()) find_speed_bound(pass.mean, step_travel);  // so the next may be swept
  } else if constexpr (kFriction) {
    // The books of both kicks of the present force (book_friction_work): the power at the
    // velocities the second half-kick starts from, then, after it, at those the next one starts
    // from.
    const auto sums = deterministic_range_sum<2>(
        p.size(), [&](std::size_t begin, std::size_t end, std::array<double, 2>& acc) {
          second_half_kick_with_books(p, half, begin, end, acc);
        });
    book_friction_work(sums);
    if (sweeps_steps()) find_speed_bound({0.0, 0.0, 0.0}, step_travel);  // so the next may be swept
  } else {  // run_steps gives unheated engines without books to advance_fusing_kicks instead
    second_half_kick(p, half);
  }
}

// sums: the power before the second half-kick and after it (above). The next kick starts from
// the velocities after it less the heating's mean V, so its power is sums[1] - V.sum f^f. The
// friction parts sum to zero pair by pair (Newton's third law) but for their single-precision
// rounding, |sum f^f| < 1e-6 sum |f^f| (PairKernel.FrictionObeysNewtonsThirdLaw), and |V| is
// the mean of N kicks, xi sqrt(dt / N): the term is below 1e-9 of a step's friction work at
// N = 1000 (xi = 0.25, dt = 0.0005, T = 0.38, |f^f.v| ~ |f^f| sqrt(T)), and less at larger N,
// where the balance closes to 1e-3 of it (EnergyBalance tests). It is left out: its three sums
// were a third of the books' cost in the heating's pass (0.57 against 0.35 ns a particle, N =
// 32000, one thread).
void Engine::book_friction_work(const std::array<double, 2>& sums) {
  const double h = 0.5 * physics_.dt;
  friction_work_ -= h * sums[0];
  pending_friction_work_ = -h * sums[1];
}

double Engine::next_kick_friction_work() const {
  const Particles& p = particles_;
  const double h = 0.5 * physics_.dt;
  const auto s = deterministic_range_sum<1>(
      p.size(), [&](std::size_t begin, std::size_t end, std::array<double, 1>& acc) {
        add_friction_power(p, h, begin, end, acc[0]);
      });
  return -h * s[0];
}

double Engine::kinetic_energy() const {
  const Particles& p = particles_;
  const auto s = deterministic_sum<1>(p.size(), [&](std::size_t i, std::array<double, 1>& a) {
    a[0] += p.vx[i] * p.vx[i] + p.vy[i] * p.vy[i] + p.vz[i] * p.vz[i];
  });
  return 0.5 * s[0] / static_cast<double>(p.size());
}

double Engine::potential_energy() const {
  return potential_energy_per_particle(particles_, list_, box_, physics_.shell);
}

double Engine::friction_work() const {
  if (physics_.friction() && !physics_.books_friction_work())
    return std::numeric_limits<double>::quiet_NaN();
  return friction_work_ / static_cast<double>(particles_.size());
}

std::vector<std::string> Engine::operations() const {
  std::vector<std::string> ops{"velocity_verlet", std::string("pair:") + force_->name()};
  if (heating_) ops.emplace_back("white_noise_heating");
  return ops;
}

double potential_energy_per_particle(const Particles& p, const NeighborList& list, const Box& box,
                                     const ShellPotential& shell) {
  const double R2sq = shell.R2 * shell.R2;
  const auto s = deterministic_sum<1>(p.size(), [&](std::size_t i, std::array<double, 1>& a) {
    for (std::int32_t k = 0; k < list.count(i); ++k) {
      const std::int32_t j = list.neighbors(i)[k];
      const double dx = box.minimum_image(p.x[i] - p.x[j]);
      const double dy = box.minimum_image(p.y[i] - p.y[j]);
      const double dz = box.minimum_image(p.z[i] - p.z[j]);
      const double r2 = dx * dx + dy * dy + dz * dz;
      if (r2 < R2sq) a[0] += shell.energy(std::sqrt(r2));  // each pair once (a half list)
    }
  });
  return s[0] / static_cast<double>(p.size());
}

}  // namespace granular::md
