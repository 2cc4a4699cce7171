#include "engine.hpp"

#include <algorithm>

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

std::unique_ptr<PairForce> make_pair_force(const Physics& physics) {
  if (physics.mu && *physics.mu > 0.0)
    return std::make_unique<PairForceWith<SolidFriction>>(physics.shell,
                                                          SolidFriction{*physics.mu, physics.dt});
  return std::make_unique<PairForceWith<Frictionless>>(physics.shell, Frictionless{});
}

Engine::Engine(Particles particles, Box box, Physics physics, std::int64_t first_step)
    : Engine(NoSetup{}, std::move(particles), box, physics) {
  step_ = first_step;
  list_.rebuild(particles_, box_);
  compute_forces();
}

// Builds what the physics names (heating, friction-force arrays, kept if the particles carry
// them: a restore fills them) but neither the list nor the forces.
Engine::Engine(NoSetup, Particles particles, Box box, Physics physics)
    : particles_(std::move(particles)),
      box_(box),
      physics_(physics),
      list_(physics.shell.R2, physics.skin),
      force_(make_pair_force(physics)) {
  if (physics_.xi && *physics_.xi > 0.0) heating_.emplace(*physics_.xi, physics_.dt, physics_.seed);
  if (physics_.mu && *physics_.mu > 0.0 && !particles_.has_friction_forces())
    particles_.enable_friction_forces();
}

Engine::Saved Engine::save() const {
  return {particles_,          step_,
          heating_work_,       random_draws(),
          list_.reference_x(), list_.reference_y(),
          list_.reference_z()};
}

std::unique_ptr<Engine> Engine::restore(Saved saved, Box box, Physics physics) {
  std::unique_ptr<Engine> e(new Engine(NoSetup{}, std::move(saved.particles), box, physics));
  e->step_ = saved.step;
  e->heating_work_ = saved.heating_work_total;
  if (e->heating_) e->heating_->set_draws(saved.random_draws);
  e->list_.restore(e->particles_, box, std::move(saved.list_x), std::move(saved.list_y),
                   std::move(saved.list_z));
  return e;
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

// v += h f. With friction, also books its work exactly: a kick changes the kinetic energy by
// h f.(v_a + v_b)/2, so the friction part f^f does work h f^f.(v_a + v_b)/2 = h f^f.(v_a + h f/2).
// The energy balance E(t) - E(0) = W_heating - W_friction then closes up to the conservative
// integration error of velocity Verlet alone.
template <bool kFriction>
static inline void half_kick(Particles& p, std::size_t i, double h) {
  if constexpr (kFriction) {
    const double mx = p.vx[i] + 0.5 * h * p.fx[i], my = p.vy[i] + 0.5 * h * p.fy[i],
                 mz = p.vz[i] + 0.5 * h * p.fz[i];
    p.friction_work[i] -= h * (p.ffx[i] * mx + p.ffy[i] * my + p.ffz[i] * mz);
  }
  p.vx[i] += h * p.fx[i];
  p.vy[i] += h * p.fy[i];
  p.vz[i] += h * p.fz[i];
}

void Engine::step() {
  if (particles_.has_friction_forces())
    advance<true>();
  else
    advance<false>();
}

template <bool kFriction>
void Engine::advance() {
  Particles& p = particles_;
  const std::size_t n = p.size();
  const double dt = physics_.dt, half = 0.5 * dt;
  const double trigger2 = list_.trigger_distance2();
  bool moved_far = false;  // the neighbour-list test, fused into the drift
#pragma omp parallel for schedule(static) reduction(|| : moved_far)
  for (std::size_t i = 0; i < n; ++i) {
    half_kick<kFriction>(p, i, half);
    p.x[i] += dt * p.vx[i];
    p.y[i] += dt * p.vy[i];
    p.z[i] += dt * p.vz[i];
    p.ix[i] += box_.wrap_step(p.x[i]);
    p.iy[i] += box_.wrap_step(p.y[i]);
    p.iz[i] += box_.wrap_step(p.z[i]);
    const double dx = box_.minimum_image(p.x[i] - list_.reference(0, i));
    const double dy = box_.minimum_image(p.y[i] - list_.reference(1, i));
    const double dz = box_.minimum_image(p.z[i] - list_.reference(2, i));
    if (dx * dx + dy * dy + dz * dz > trigger2) moved_far = true;
  }
  if (moved_far) list_.rebuild(p, box_);
  ++step_;
  compute_forces();
#pragma omp parallel for schedule(static)
  for (std::size_t i = 0; i < n; ++i) half_kick<kFriction>(p, i, half);
  if (heating_) heating_work_ += heating_->apply(p, step_);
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
  const Particles& p = particles_;
  const auto s = deterministic_sum<1>(
      p.size(), [&](std::size_t i, std::array<double, 1>& a) { a[0] += p.friction_work[i]; });
  return s[0] / static_cast<double>(p.size());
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
      if (r2 < R2sq) a[0] += 0.5 * shell.energy(std::sqrt(r2));  // each pair seen twice
    }
  });
  return s[0] / static_cast<double>(p.size());
}

}  // namespace granular::md
