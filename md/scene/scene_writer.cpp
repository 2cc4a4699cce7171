// The resolved scene: every default written out, so that the file alone reproduces the run.
#include <sstream>

#include <fmt/format.h>
#include <toml++/toml.h>

#include "scene.hpp"

namespace granular::scene {
namespace {

// Shortest text that reads back to the same double, always with a decimal point or exponent.
std::string real(double v) {
  std::string s = fmt::format("{}", v);
  if (s.find_first_of(".eEni") == std::string::npos) s += ".0";
  return s;
}

std::string quoted(const std::string& s) {
  std::ostringstream os;
  os << toml::value<std::string>(s);
  return os.str();
}

}  // namespace

std::string to_toml(const Scene& s) {
  std::string out = fmt::format("version = {}\n\n[system]\n", s.version);
  out += fmt::format("particles = {}\nvolume_fraction = {}\nseed = {}\n", s.system.particles,
                     real(s.system.volume_fraction), s.system.seed);
  out += fmt::format("\n[potential]\nV0 = {}\nR1 = {}\nR2 = {}\n", real(s.potential.V0),
                     real(s.potential.R1), real(s.potential.R2));
  if (s.friction) out += fmt::format("\n[friction]\nmu = {}\n", real(s.friction->mu));
  if (s.heating) out += fmt::format("\n[heating]\nxi = {}\n", real(s.heating->xi));
  out += fmt::format("\n[init]\ntemperature = {}\nrelax_time = {}\n", real(s.init.temperature),
                     real(s.init.relax_time));
  if (s.init.from) out += fmt::format("from = {}\n", quoted(*s.init.from));
  out += fmt::format("\n[run]\ndt = {}\ntime = {}\nskin = {}\n", real(s.run.dt), real(s.run.time),
                     s.run.adaptive_skin ? quoted("auto") : real(s.run.skin));
  if (s.run.checkpoint_every)
    out += fmt::format("checkpoint_every = {}\n", real(*s.run.checkpoint_every));
  const ObserveSpec& o = s.observe;
  out += "\n[observe]\n";
  if (o.thermo_every) out += fmt::format("thermo_every = {}\n", real(*o.thermo_every));
  if (o.thermo_every && !o.thermo_friction_work) out += "thermo_friction_work = false\n";
  if (o.sonine_every) out += fmt::format("sonine_every = {}\n", real(*o.sonine_every));
  if (o.msd_every) out += fmt::format("msd_every = {}\n", real(*o.msd_every));
  if (o.vdf)
    out += fmt::format("vdf = {{ from = {}, every = {}, bins = {}, c_max = {} }}\n",
                       real(o.vdf->from), real(o.vdf->every), o.vdf->bins, real(o.vdf->c_max));
  if (o.tagged)
    out += fmt::format("tagged = {{ count = {}, every = {} }}\n", o.tagged->count,
                       real(o.tagged->every));
  if (o.trajectory)
    out += fmt::format("trajectory = {{ every = {} }}\n", real(o.trajectory->every));
  if (s.dsmc) {
    const DsmcSpec& d = *s.dsmc;
    out += "\n[dsmc]\n";
    if (d.restitution) out += fmt::format("restitution = {}\n", real(*d.restitution));
    out += fmt::format(
        "particles = {}\ndt = {}\nsample_every = {}\ntime = {}\nburn_in = {}\nfixed_energy = "
        "{}\nkicks = \"{}\"\n",
        d.particles, real(d.dt), real(d.sample_every), real(d.time), real(d.burn_in),
        d.fixed_energy ? "true" : "false", d.uniform_kicks ? "uniform" : "gaussian");
  }
  return out;
}

std::string default_scene_toml() {
  // Small enough for the README's first command (well under 3 minutes on 2 cores), large enough
  // to show frictional cooling towards the heated steady state.
  return R"(version = 1
[system]
particles = 2000
volume_fraction = 0.10
seed = 1
[potential]
V0 = 10.0
R1 = 1.0
R2 = 1.1
[friction]
mu = 0.10
[heating]
xi = 0.25
[init]
temperature = 1.0
relax_time = 10.0
[run]
dt = 0.0005
time = 40.0
[observe]
thermo_every = 0.1
sonine_every = 1.0
vdf = { from = 20.0, bins = 80 }
msd_every = 1.0
)";
}

}  // namespace granular::scene
