#include "engine.hpp"

#include <algorithm>
#include <cmath>
#include <limits>

#include <fmt/format.h>

#include "reduction.hpp"

namespace granular::md {
namespace {

template <class Law>
class PairForceWith final : public PairForce {
 public:
  PairForceWith(ShellPotential shell, Law law) : shell_(shell), law_(law) {}
  CoreOverlap compute(Particles& p, const NeighborList& list, const Box& box) const override {
    return compute_pair_forces(p, list, box, shell_, law_);
  }
  const char* name() const override { return Law::kName; }

 private:
  ShellPotential shell_;
  Law law_;
};

}  // namespace

static void zero_forces(Particles& p, std::size_t begin, std::size_t end);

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
  rebuild_list();
  zero_forces(particles_, 0, particles_.size());
  compute_forces();
  if (particles_.has_friction_forces()) pending_friction_work_ = next_kick_friction_work();
}

// Builds what the physics names (heating; the friction parts for the books, kept if the
// particles carry them: a restore fills them) but neither the list nor the forces.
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

Engine::Saved Engine::save() const {
  return {particles_,
          step_,
          heating_work_,
          friction_work_,
          pending_friction_work_,
          random_draws(),
          list_.reference_x(),
          list_.reference_y(),
          list_.reference_z()};
}

std::unique_ptr<Engine> Engine::restore(Saved saved, Box box, Physics physics) {
  std::unique_ptr<Engine> e(new Engine(NoSetup{}, std::move(saved.particles), box, physics));
  e->step_ = saved.step;
  e->heating_work_ = saved.heating_work_total;
  e->friction_work_ = saved.friction_work_total;
  e->pending_friction_work_ = saved.pending_friction_work;
  if (e->heating_) e->heating_->set_draws(saved.random_draws);
  e->list_.restore(e->particles_, box, std::move(saved.list_x), std::move(saved.list_y),
                   std::move(saved.list_z));
  return e;
}

void Engine::rebuild_list() {
  list_.rebuild(particles_, box_);
  travelled_ = 0.0;
}

void Engine::compute_forces() {
  const CoreOverlap overlap = force_->compute(particles_, list_, box_);
  if (overlap.found) {
    const double T = 2.0 * kinetic_energy() / 3.0;
    throw NumericalError(fmt::format(
        "step {} (t = {:.6g}): particles {} and {} are at r = {:.6g}, inside the hard core R1 = "
        "{:g}, where the force is undefined. The step dt = {:g} is too large for this temperature "
        "(T = {:.4g}): reduce [run] dt",
        step_, time(), overlap.tag_i, overlap.tag_j, overlap.r, physics_.shell.R1, physics_.dt, T));
  }
}

// v += h f for particles [begin, end), kKicks times (the same additions as kKicks passes); with
// kLessMean, after v -= mean (the same subtraction as the heating's own pass would make); with
// kZeroForces, f = 0 once read, for the next force call (the kick is the forces' last reader:
// there the lines are in cache, where a pass of their own had cost 3% of a step, and a memset
// per array and chunk of 256 particles still 3% of a full step).
template <int kKicks = 1, bool kLessMean = false, bool kZeroForces = false>
static void half_kick(Particles& p, double h, std::size_t begin, std::size_t end,
                      const std::array<double, 3>& mean = {}) {
  // Raw restrict pointers: through the vectors' members the compiler must assume the stores may
  // alias the other arrays' data pointers, and leaves the loop scalar.
  double* __restrict vx = p.vx.data();
  double* __restrict vy = p.vy.data();
  double* __restrict vz = p.vz.data();
  double* __restrict fx = p.fx.data();
  double* __restrict fy = p.fy.data();
  double* __restrict fz = p.fz.data();
  const double mx = mean[0], my = mean[1], mz = mean[2];
#pragma omp simd
  for (std::size_t i = begin; i < end; ++i) {
    if constexpr (kLessMean) vx[i] -= mx, vy[i] -= my, vz[i] -= mz;
    for (int k = 0; k < kKicks; ++k) {
      vx[i] += h * fx[i];
      vy[i] += h * fy[i];
      vz[i] += h * fz[i];
    }
    if constexpr (kZeroForces) fx[i] = 0.0, fy[i] = 0.0, fz[i] = 0.0;
  }
}

// The friction parts of [begin, end) set to zero, where they are kept (for the books).
static void zero_friction_parts(Particles& p, std::size_t begin, std::size_t end) {
  if (!p.has_friction_forces()) return;
  std::fill(p.ffx.begin() + begin, p.ffx.begin() + end, 0.0f);
  std::fill(p.ffy.begin() + begin, p.ffy.begin() + end, 0.0f);
  std::fill(p.ffz.begin() + begin, p.ffz.begin() + end, 0.0f);
}

// All forces zeroed, for the first force call (the steps zero them in their kicks).
static void zero_forces(Particles& p, std::size_t begin, std::size_t end) {
  std::fill(p.fx.begin() + begin, p.fx.begin() + end, 0.0);
  std::fill(p.fy.begin() + begin, p.fy.begin() + end, 0.0);
  std::fill(p.fz.begin() + begin, p.fz.begin() + end, 0.0);
  zero_friction_parts(p, begin, end);
}

// The friction's books. A kick v_a -> v_b = v_a + h f changes the kinetic energy by
// h f.(v_a + v_b)/2 exactly, so the friction part f^f does work h f^f.(v_a + h f/2): the balance
// E(t) - E(0) = W_heating - W_friction then closes up to the conservative integration error of
// velocity Verlet alone. Both half-kicks that use one force are booked in the pass of the second
// (the next step's first kick starts from the velocities that pass leaves, less the mean it
// removes), so the first kick streams no friction data: sums[0] += sum f^f.(v + h f/2) over
// [begin, end) at the present velocities, and with kTotals also sums[1..3] += sum f^f.
template <bool kTotals>
static void add_friction_power(const Particles& p, double h, std::size_t begin, std::size_t end,
                               double* sums) {
  const double* __restrict vx = p.vx.data();
  const double* __restrict vy = p.vy.data();
  const double* __restrict vz = p.vz.data();
  const double* __restrict fx = p.fx.data();
  const double* __restrict fy = p.fy.data();
  const double* __restrict fz = p.fz.data();
  const float* __restrict ffx = p.ffx.data();
  const float* __restrict ffy = p.ffy.data();
  const float* __restrict ffz = p.ffz.data();
  const double half_h = 0.5 * h;
  double power = 0.0, sx = 0.0, sy = 0.0, sz = 0.0;
#pragma omp simd reduction(+ : power, sx, sy, sz)
  for (std::size_t i = begin; i < end; ++i) {
    power += kick_power(ffx[i], ffy[i], ffz[i], vx[i], vy[i], vz[i], fx[i], fy[i], fz[i], half_h);
    if constexpr (kTotals) sx += ffx[i], sy += ffy[i], sz += ffz[i];
  }
  sums[0] += power;
  if constexpr (kTotals) sums[1] += sx, sums[2] += sy, sums[3] += sz;
}

// x += dt v for particles [begin, end); with kTest, also whether one of them has moved farther
// than the list's trigger distance since its last build. The positions are not wrapped here but
// at each rebuild (NeighborList::rebuild): between builds a particle moves less than half the
// skin, so it stays within skin/2 of [0, L), which every minimum image allows, and its
// displacement needs no image. That keeps the image counters and the wrap out of the hottest
// streaming pass (at phi = 0.10 the drift was a fifth of a step).
template <bool kTest>
static bool drift(Particles& p, const NeighborList& list, double dt, std::size_t begin,
                  std::size_t end) {
  const double* __restrict vx = p.vx.data();
  const double* __restrict vy = p.vy.data();
  const double* __restrict vz = p.vz.data();
  double* __restrict x = p.x.data();
  double* __restrict y = p.y.data();
  double* __restrict z = p.z.data();
  const double* __restrict x0 = list.reference_x().data();
  const double* __restrict y0 = list.reference_y().data();
  const double* __restrict z0 = list.reference_z().data();
  const double trigger2 = list.trigger_distance2();
  int moved_far = 0;
#pragma omp simd reduction(| : moved_far)
  for (std::size_t i = begin; i < end; ++i) {
    x[i] += dt * vx[i];
    y[i] += dt * vy[i];
    z[i] += dt * vz[i];
    if constexpr (kTest) {
      const double dx = x[i] - x0[i], dy = y[i] - y0[i], dz = z[i] - z0[i];
      moved_far |= dx * dx + dy * dy + dz * dz > trigger2;
    }
  }
  return moved_far != 0;
}

static double largest_speed2(const Particles& p, std::size_t begin, std::size_t end) {
  const double* __restrict vx = p.vx.data();
  const double* __restrict vy = p.vy.data();
  const double* __restrict vz = p.vz.data();
  double v2max = 0.0;
#pragma omp simd reduction(max : v2max)
  for (std::size_t i = begin; i < end; ++i)
    v2max = std::max(v2max, vx[i] * vx[i] + vy[i] * vy[i] + vz[i] * vz[i]);
  return v2max;
}

// Particles per chunk of the fused passes: small enough that a chunk's velocities are still in
// L1 when the second operation reads them.
constexpr std::size_t kChunk = 256;

// The first half-kick (kKicks = 2: the last step's second one too; with `mean`, after the last
// step's heating's mean velocity is removed), the forces' zeroing, the drift and the list's
// displacement test in one pass over the particles (chunk by chunk; the same operations per
// particle as separate loops, so the same bits: at low density these streaming passes, not the
// forces, are most of a step). Returns whether a rebuild is due.
//
// `travelled` bounds how far any particle has moved since the last build: each step adds dt
// times that step's largest speed, and the drift's rounding. A chunk whose own largest speed
// keeps the bound below the trigger distance cannot trigger, and skips the test: its
// reference positions, a quarter of the pass's reads, stay in memory. The bound is tight in a
// dilute gas, whose fastest particle is the one that triggers: at phi = 0.10 the test runs in
// the last steps before each build only, and the rebuilds come at the same steps.
template <int kKicks = 1>
static bool kick_and_drift(Particles& p, double h, const NeighborList& list, const Box& box,
                           double dt, double& travelled,
                           const std::optional<std::array<double, 3>>& mean = std::nullopt) {
  const std::size_t n = p.size(), chunks = (n + kChunk - 1) / kChunk;
  // Below the trigger by more than the rounding of |x - x0|^2 (a few ulps).
  const double untested = std::sqrt(list.trigger_distance2()) * (1.0 - 1e-12);
  const double before = travelled;
  bool moved_far = false;
  double v2max = 0.0;
#pragma omp parallel for schedule(static) reduction(|| : moved_far) reduction(max : v2max)
  for (std::size_t c = 0; c < chunks; ++c) {
    const std::size_t begin = c * kChunk, end = std::min(n, begin + kChunk);
    if (mean)
      half_kick<kKicks, true, true>(p, h, begin, end, *mean);
    else
      half_kick<kKicks, false, true>(p, h, begin, end);
    zero_friction_parts(p, begin, end);
    const double chunk_v2max = largest_speed2(p, begin, end);
    v2max = std::max(v2max, chunk_v2max);
    if (before + dt * std::sqrt(chunk_v2max) < untested)
      drift<false>(p, list, dt, begin, end);
    else
      moved_far = drift<true>(p, list, dt, begin, end) || moved_far;
  }
  // Each coordinate's addition rounds by at most half an ulp of |x| < 2 L.
  travelled = before + dt * std::sqrt(v2max) + 4.0 * box.L * std::numeric_limits<double>::epsilon();
  return moved_far;
}

// The second half-kick of a step without friction or heating, as a pass of its own.
static void second_half_kick(Particles& p, double h) {
  const std::size_t n = p.size(), chunks = (n + kChunk - 1) / kChunk;
#pragma omp parallel for schedule(static)
  for (std::size_t c = 0; c < chunks; ++c)
    half_kick(p, h, c * kChunk, std::min(n, (c + 1) * kChunk));
}

void Engine::run_steps(std::int64_t n) {
  if (n <= 0) return;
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
// in the pass of the next step's first.
void Engine::advance_fusing_kicks(std::int64_t n) {
  const double dt = physics_.dt, half = 0.5 * dt;
  bool rebuild = kick_and_drift<1>(particles_, half, list_, box_, dt, travelled_);
  for (std::int64_t k = 1;; ++k) {
    if (rebuild) rebuild_list();
    ++step_;
    compute_forces();
    if (k == n) break;
    rebuild = kick_and_drift<2>(particles_, half, list_, box_, dt, travelled_);
  }
  second_half_kick(particles_, half);
}

template <bool kFriction>
void Engine::advance() {
  const double dt = physics_.dt, half = 0.5 * dt;
  if constexpr (kFriction) {  // the first half-kick's friction work, booked ahead
    friction_work_ += pending_friction_work_;
    pending_friction_work_ = 0.0;
  }
  // The last step's heating left its mean velocity to this pass (heating.hpp).
  const bool rebuild =
      kick_and_drift(particles_, half, list_, box_, dt, travelled_, mean_to_remove_);
  mean_to_remove_.reset();
  if (rebuild) rebuild_list();
  ++step_;
  compute_forces();
  Particles& p = particles_;
  if (heating_) {  // the second half-kick, and the books, inside the heating's pass
    const auto pass = heating_->kick</*kHalfKick=*/true, kFriction>(p, step_, half);
    heating_work_ += pass.energy_added;
    mean_to_remove_ = pass.mean;
    if constexpr (kFriction) book_friction_work(pass.extra, pass.mean);
  } else if constexpr (kFriction) {
    // The books of both kicks of the present force (book_friction_work): the power at the
    // velocities the second half-kick starts from, then, after it, at those the next one starts
    // from, and the total friction force.
    const auto sums = deterministic_range_sum<5>(
        p.size(), [&](std::size_t begin, std::size_t end, std::array<double, 5>& acc) {
          for (std::size_t c = begin; c < end; c += kChunk) {
            const std::size_t c_end = std::min(end, c + kChunk);
            add_friction_power<false>(p, half, c, c_end, acc.data());
            half_kick(p, half, c, c_end);
            add_friction_power<true>(p, half, c, c_end, acc.data() + 1);
          }
        });
    book_friction_work(sums, {0.0, 0.0, 0.0});
  } else {  // run_steps gives unheated engines without books to advance_fusing_kicks instead
    second_half_kick(p, half);
  }
}

// sums: the power before the second half-kick, after it, and the total friction force (above).
// The next kick starts from the velocities after it less the mean removed, V: its power is
// sums[1] - V.sum f^f (zero but for rounding, by Newton's third law).
void Engine::book_friction_work(const std::array<double, 5>& sums,
                                const std::array<double, 3>& mean_removed) {
  const double h = 0.5 * physics_.dt;
  friction_work_ -= h * sums[0];
  pending_friction_work_ = -h * (sums[1] - (mean_removed[0] * sums[2] + mean_removed[1] * sums[3] +
                                            mean_removed[2] * sums[4]));
}

double Engine::next_kick_friction_work() const {
  const Particles& p = particles_;
  const double h = 0.5 * physics_.dt;
  const auto s = deterministic_range_sum<1>(
      p.size(), [&](std::size_t begin, std::size_t end, std::array<double, 1>& acc) {
        add_friction_power<false>(p, h, begin, end, acc.data());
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
