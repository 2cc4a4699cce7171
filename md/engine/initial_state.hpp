// The paper's initial state: non-overlapping positions, equal speeds in random directions with
// zero total momentum, then elastic relaxation (mu = 0, no noise) to Maxwell-Boltzmann.
//
// Random sequential insertion jams near phi = 0.38 in 3D, so positions come from an fcc lattice
// at the scene's phi (nearest-neighbour distance (sqrt(2)/2) (4 pi / (6 phi))^{1/3} R1, which is
// > R2 up to phi ~ 0.55 and > R1 up to close packing), with random vacancies when N is not 4 n^3
// (fcc_cells: a box of c - 1 or c cells per axis, so that the sites outnumber the particles by
// less than c / (c - 1), and the sites lie as at a phi that much higher).
// The relaxation then melts it; at high phi the structure should be checked before a state is
// called a fluid (THEORY.md, section 6).
#pragma once

#include <cstdint>

#include "box.hpp"
#include "particles.hpp"

namespace granular::md {

// Unit cells per axis of the lattice that holds n particles: the fewest sites 4 nx ny nz >= n,
// each count c - 1 or c for the smallest c with 4 c^3 >= n (a cubic lattice where n = 4 c^3).
struct FccCells {
  std::size_t nx, ny, nz;
};
FccCells fcc_cells(std::size_t n);

Particles fcc_lattice(std::size_t n, const Box& box, std::uint64_t seed);
// The nearest sites' distance in that lattice: sqrt(a_i^2 + a_j^2) / 2 for the two shortest cell
// edges a = L / cells (a face diagonal's half).
double fcc_nearest_site_distance(std::size_t n, const Box& box);

// Equal speeds sqrt(3 T) in isotropic random directions, total momentum exactly zero: particles
// come in pairs with opposite velocities (an odd N's last particle is at rest after removing the
// mean of the others, which keeps sum v = 0 exactly; T is then rescaled to the target).
void assign_equal_speeds(Particles& p, double temperature, std::uint64_t seed);

struct Physics;
// The protocol in its parts, for a relaxation run in stretches (md::Simulation): the lattice with
// equal speeds; the relaxation's physics, the scene's without friction and heating (elastic,
// noise-free); the relaxed state with its image counters restarted at zero.
Particles lattice_start(std::size_t n, const Box& box, double temperature, std::uint64_t seed);
Physics relaxation_physics(Physics physics);
Particles relaxed_state(Particles p);

// The whole protocol: fcc lattice, equal speeds at T, then `steps` steps of `physics` with its
// friction and heating removed (elastic, noise-free); image counters restart at zero.
Particles relaxed_lattice(std::size_t n, const Box& box, double temperature, std::uint64_t seed,
                          Physics physics, std::int64_t steps);

}  // namespace granular::md
