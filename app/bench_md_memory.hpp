// Peak memory, each in a process of its own: one engine of the full model with its books (the most
// an engine holds), and a whole `granular run` of the paper's heated scene. `bench md` reads both
// (`bench md-memory` prints one).
#pragma once

#include <cstddef>

namespace granular::app {

// Bytes a particle at the peak of a child process that holds one engine of n particles (phi =
// 0.40, from the lattice, skin 0.15), or with `run` a run of n (bench_run_memory).
double child_bytes_per_particle(std::size_t n, bool run);

// The child's part: builds one engine, steps it, and prints the peak RSS in bytes.
int bench_md_memory(std::size_t n);
// The child's part with --run: a run of the paper's heated scene, cut short; prints its peak.
int bench_run_memory(std::size_t n);

}  // namespace granular::app
