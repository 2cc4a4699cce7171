#include "xyz.hpp"

#include <cmath>
#include <iterator>
#include <numeric>
#include <ostream>
#include <sstream>
#include <vector>

#include <fmt/format.h>

#include "atomic_file.hpp"

namespace granular::io {

void write_xyz(std::ostream& out, const md::Particles& p, const md::Box& box, double time,
               bool unwrapped) {
  // 4 bytes a particle, the frame's only copy of anything per particle (the tags are int32).
  std::vector<std::uint32_t> by_tag(p.size());
  for (std::size_t i = 0; i < p.size(); ++i)
    by_tag[static_cast<std::size_t>(p.tag[i])] = static_cast<std::uint32_t>(i);
  fmt::memory_buffer text;
  fmt::format_to(std::back_inserter(text),
                 "{}\nLattice=\"{} 0 0 0 {} 0 0 0 {}\" Properties=species:S:1:pos:R:3:velo:R:3 "
                 "Time={} pbc=\"T T T\"\n",
                 p.size(), box.L, box.L, box.L, time);
  // The engine wraps positions at its list builds only (between them they may lie up to half
  // the skin outside [0, L)): the wrapped output wraps a copy.
  auto wrapped = [&box](double c) {
    box.wrap(c);
    return c;
  };
  // Passed on in pieces of about 64 KB: the whole frame as one string had been about 110 bytes a
  // particle on top of the run's peak.
  auto pass_on = [&] {
    out.write(text.data(), static_cast<std::streamsize>(text.size()));
    text.clear();
  };
  for (std::size_t i : by_tag) {
    const double x = unwrapped ? p.x[i] + p.ix[i] * box.L : wrapped(p.x[i]);
    const double y = unwrapped ? p.y[i] + p.iy[i] * box.L : wrapped(p.y[i]);
    const double z = unwrapped ? p.z[i] + p.iz[i] * box.L : wrapped(p.z[i]);
    fmt::format_to(std::back_inserter(text), "G {} {} {} {} {} {}\n", x, y, z, p.vx[i], p.vy[i],
                   p.vz[i]);
    if (text.size() > (1 << 16)) pass_on();
  }
  pass_on();
}

md::Particles parse_xyz(const std::string& text, const std::string& origin, const md::Box& box,
                        std::size_t expected) {
  std::istringstream in(text);
  std::string line;
  auto bad = [&](int line_no, const std::string& what) -> IoError {
    return IoError(fmt::format("{}:{}: {}", origin, line_no, what));
  };
  if (!std::getline(in, line)) throw bad(1, "empty file: expected the particle count");
  std::size_t n = 0;
  try {
    n = std::stoul(line);
  } catch (...) {
    throw bad(1, fmt::format("'{}' is not a particle count", line));
  }
  if (n != expected)
    throw bad(1, fmt::format("holds {} particles but [system] particles = {}", n, expected));
  std::getline(in, line);
  if (const auto at = line.find("Lattice=\""); at != std::string::npos) {
    double L = 0;
    try {
      L = std::stod(line.substr(at + 9));
    } catch (...) {
      throw bad(2, "Lattice=\"...\" does not start with a number");
    }
    if (std::abs(L - box.L) > 1e-9 * box.L)
      throw bad(
          2, fmt::format("box edge {} differs from the scene's L = {} (from N and phi)", L, box.L));
  }
  if (line.find("velo:R:3") == std::string::npos)
    throw bad(2, "Properties must be species:S:1:pos:R:3:velo:R:3");
  md::Particles p(n);
  for (std::size_t i = 0; i < n; ++i) {
    const int line_no = static_cast<int>(i) + 3;
    if (!std::getline(in, line)) throw bad(line_no, "file ends early");
    std::istringstream row(line);
    std::string species;
    double v[6];
    if (!(row >> species >> v[0] >> v[1] >> v[2] >> v[3] >> v[4] >> v[5]))
      throw bad(line_no, "expected: species x y z vx vy vz");
    for (double c : v)
      if (!std::isfinite(c)) throw bad(line_no, "non-finite number");
    p.x[i] = v[0], p.y[i] = v[1], p.z[i] = v[2];
    p.ix[i] = box.wrap(p.x[i]), p.iy[i] = box.wrap(p.y[i]), p.iz[i] = box.wrap(p.z[i]);
    p.vx[i] = v[3], p.vy[i] = v[4], p.vz[i] = v[5];
  }
  return p;
}

}  // namespace granular::io
