// Particle state as a structure of arrays, in the order the engine chooses (it re-sorts them by
// cell for locality). `tag` is the particle's permanent identity: noise streams, tagged
// trajectories and the MSD reference are keyed by tag, so re-sorting changes nothing physical.
#pragma once

#include <cstddef>
#include <cstdint>
#include <vector>

namespace granular::md {

// Particles from which a pass of the list build (the wrap, the binning, the sort) runs in
// parallel: below, starting the threads costs more than the pass.
inline constexpr std::size_t kParallelPassFrom = 4096;

struct Particles {
  // Positions, wrapped into [0, L) at each list build; between builds a particle moves less
  // than half the skin, so it lies within that of the box.
  std::vector<double> x, y, z;
  std::vector<double> vx, vy, vz;        // velocities
  std::vector<double> fx, fy, fz;        // forces (mass m = 1, so also accelerations)
  std::vector<std::int32_t> ix, iy, iz;  // periodic images crossed, for unwrapped positions
  std::vector<std::int32_t> tag;
  // The friction part of f, only to book its work (the kicks use the double total f): float is
  // ample for that and saves 12 bytes per particle. Empty unless the friction's work is booked.
  // Zero between steps: the pass that books a force's work zeroes them as it reads them, in
  // lines it has loaded anyway. Zeroed in the next step's first pass instead, they were fetched
  // once more per step: a booked step was 2.5% slower (N = 32000, phi = 0.10, one thread, the
  // median of 15 interleaved pairs of runs).
  std::vector<float> ffx, ffy, ffz;

  explicit Particles(std::size_t n = 0) { resize(n); }

  std::size_t size() const { return x.size(); }

  void resize(std::size_t n) {
    for (auto* a : real_arrays()) a->assign(n, 0.0);
    ffx.clear(), ffy.clear(), ffz.clear();
    for (auto* a : image_arrays()) a->assign(n, 0);
    tag.resize(n);
    for (std::size_t i = 0; i < n; ++i) tag[i] = static_cast<std::int32_t>(i);
  }

  // Reorders the particles for a list build, which computes the forces anew: new slot k holds
  // old particle order[k]'s position, velocity, images and tag, and the forces and friction
  // parts come back zero. The gathers' scratch is the forces' memory and `int_scratch` (size()
  // entries, whose contents are lost), so that a build holds no array beyond the state: scratch
  // arrays of each element type had added 16 bytes a particle to a run's peak.
  void reorder_discarding_forces(const std::vector<std::uint32_t>& order,
                                 std::vector<std::int32_t>& int_scratch);

  void enable_friction_forces() {
    ffx.assign(size(), 0.0f), ffy.assign(size(), 0.0f), ffz.assign(size(), 0.0f);
  }
  void disable_friction_forces() { ffx = {}, ffy = {}, ffz = {}; }
  bool has_friction_forces() const { return !ffx.empty(); }

  // Every per-particle array in use (friction forces only when allocated).
  std::vector<std::vector<double>*> real_arrays() {
    return {&x, &y, &z, &vx, &vy, &vz, &fx, &fy, &fz};
  }
  std::vector<std::vector<float>*> friction_arrays() {
    if (!has_friction_forces()) return {};
    return {&ffx, &ffy, &ffz};
  }
  std::vector<std::vector<std::int32_t>*> image_arrays() { return {&ix, &iy, &iz}; }
  // The same, to read (a checkpoint writes them from the engine's own).
  std::vector<const std::vector<double>*> real_arrays() const {
    return {&x, &y, &z, &vx, &vy, &vz, &fx, &fy, &fz};
  }
  std::vector<const std::vector<std::int32_t>*> image_arrays() const { return {&ix, &iy, &iz}; }
};

// The work rate that the friction's books sum (Engine::book_friction_work): the friction part ff
// of a particle's force f, over a half-kick of length h from velocity u, works at ff.(u + h f/2);
// half_h = h / 2.
inline double kick_power(float ffx, float ffy, float ffz, double ux, double uy, double uz,
                         double fx, double fy, double fz, double half_h) {
  return ffx * (ux + half_h * fx) + ffy * (uy + half_h * fy) + ffz * (uz + half_h * fz);
}

}  // namespace granular::md
