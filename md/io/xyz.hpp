// Extended XYZ (readable by OVITO and ASE): one frame of positions and velocities in a periodic
// cubic box. The comment line carries Lattice="L 0 0 0 L 0 0 0 L" and
// Properties=species:S:1:pos:R:3:velo:R:3 (unwrapped positions are written when asked).
#pragma once

#include <iosfwd>
#include <string>

#include "../engine/box.hpp"
#include "../engine/particles.hpp"

namespace granular::io {

// Writes a frame of the particles in tag order; `unwrapped` writes x + ix L instead of the
// wrapped x.
void write_xyz(std::ostream& out, const md::Particles& p, const md::Box& box, double time,
               bool unwrapped);

// Reads a frame; throws IoError naming the line on malformed input, and if the box or N do not
// match what the scene asks for.
md::Particles parse_xyz(const std::string& text, const std::string& origin, const md::Box& box,
                        std::size_t expected_particles);

}  // namespace granular::io
