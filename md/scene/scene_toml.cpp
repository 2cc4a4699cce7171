// Scene file <-> Scene struct. Reading validates every field and every cross-field constraint,
// so that the engines can trust what they are given.
#include <cctype>
#include <cmath>
#include <fstream>
#include <numbers>
#include <sstream>

#include <fmt/format.h>

#include "scene.hpp"
#include "toml_reader.hpp"

namespace granular::scene {
namespace {

// Random close packing is far below this; fcc close packing (0.7405) is the geometric limit.
constexpr double kMaxVolumeFraction = 0.74;

Range between(double lo, double hi, bool lo_open, bool hi_open) {
  return {lo, hi, lo_open, hi_open};
}

// Particle indices and tags are 32-bit signed integers (the neighbour list's entries,
// Particles::tag), in MD and DSMC alike.
Range particle_count() {
  return between(2, 2147483647.0, false, false);
}

void read_system(TableReader& r, SystemSpec& s) {
  auto n = r.integer("particles", particle_count());
  if (!n)
    r.fail("particles",
           "is required: the number of grains, an integer" + particle_count().bounds());
  s.particles = *n;
  auto phi = r.real("volume_fraction", between(0, kMaxVolumeFraction, true, true));
  if (!phi) r.fail("volume_fraction", "is required: phi = N (pi/6) R1^3 / L^3 in (0, 0.74)");
  s.volume_fraction = *phi;
  s.seed = static_cast<std::uint64_t>(r.integer("seed", at_least(0), 1));
}

void read_potential(TableReader& r, PotentialSpec& p) {
  p.V0 = r.real("V0", positive(), p.V0);
  p.R1 = r.real("R1", positive(), p.R1);
  p.R2 = r.real("R2", positive(), p.R2);
  if (!(p.R2 > p.R1))
    r.fail("R2", fmt::format("= {:g}: must be greater than R1 = {:g}", p.R2, p.R1));
}

void read_init(TableReader& r, InitSpec& i) {
  i.temperature = r.real("temperature", non_negative(), i.temperature);
  i.relax_time = r.real("relax_time", non_negative(), i.relax_time);
  i.from = r.string("from");
  if (i.from && i.from->empty()) r.fail("from", "= \"\": must name an extended-XYZ file");
}

void read_run(TableReader& r, RunSpec& run) {
  run.dt = r.real("dt", between(0, 0.05, true, false), run.dt);
  auto time = r.real("time", positive());
  if (!time) r.fail("time", "is required: the simulated time after t = 0, > 0");
  run.time = *time;
  const auto skin = r.real_or_word("skin", between(0, 2, true, false), "auto");
  if (skin.number) run.skin = *skin.number, run.adaptive_skin = false;
  if (skin.word) run.adaptive_skin = true;
  run.checkpoint_every = r.real("checkpoint_every", positive());
  if (run.dt > run.time)
    r.fail("dt", fmt::format("= {:g}: must not exceed [run] time = {:g}", run.dt, run.time));
}

// An interval must be at least one step so that it names a whole number of steps.
double read_interval(TableReader& r, const std::string& key, double dt, double fallback) {
  const double v = r.real(key, positive(), fallback);
  if (v < dt) r.fail(key, fmt::format("= {:g}: must be >= [run] dt = {:g}", v, dt));
  return v;
}

void read_observe(TableReader& r, ObserveSpec& o, const Scene& s, const std::string& origin) {
  const double dt = s.run.dt;
  if (r.real("thermo_every", positive())) o.thermo_every = read_interval(r, "thermo_every", dt, 0);
  if (const auto books = r.boolean("thermo_friction_work")) {
    if (!o.thermo_every)
      r.fail("thermo_friction_work", "is a column of thermo.csv: it needs [observe] thermo_every");
    o.thermo_friction_work = *books;
  }
  if (r.real("sonine_every", positive())) o.sonine_every = read_interval(r, "sonine_every", dt, 0);
  if (r.real("msd_every", positive())) o.msd_every = read_interval(r, "msd_every", dt, 0);
  if (const toml::table* t = r.table("vdf")) {
    TableReader v(*t, "observe.vdf", origin);
    VdfSpec spec;
    spec.from = v.real("from", non_negative(), spec.from);
    spec.every = read_interval(v, "every", dt, spec.every);
    spec.bins = static_cast<int>(v.integer("bins", between(2, 1e6, false, false), spec.bins));
    spec.c_max = v.real("c_max", positive(), spec.c_max);
    if (spec.from >= s.run.time)
      v.fail("from", fmt::format("= {:g}: must be < [run] time = {:g}", spec.from, s.run.time));
    v.reject_unknown_keys();
    o.vdf = spec;
  }
  if (const toml::table* t = r.table("tagged")) {
    TableReader v(*t, "observe.tagged", origin);
    TaggedSpec spec;
    spec.count = static_cast<int>(v.integer(
        "count", between(1, static_cast<double>(s.system.particles), false, false), spec.count));
    spec.every = read_interval(v, "every", dt, spec.every);
    v.reject_unknown_keys();
    o.tagged = spec;
  }
  if (const toml::table* t = r.table("trajectory")) {
    TableReader v(*t, "observe.trajectory", origin);
    TrajectorySpec spec;
    spec.every = read_interval(v, "every", dt, spec.every);
    v.reject_unknown_keys();
    o.trajectory = spec;
  }
}

void read_dsmc(TableReader& r, DsmcSpec& d) {
  d.restitution = r.real("restitution", between(0, 1, false, false));
  d.particles = r.integer("particles", particle_count(), d.particles);
  d.dt = r.real("dt", between(0, 1, true, false), d.dt);
  d.sample_every = r.real("sample_every", positive(), d.sample_every);
  d.time = r.real("time", positive(), d.time);
  d.burn_in = r.real("burn_in", non_negative(), d.burn_in);
  d.fixed_energy = r.boolean("fixed_energy").value_or(d.fixed_energy);
  if (const auto kicks = r.string("kicks")) {
    if (*kicks != "gaussian" && *kicks != "uniform")
      r.fail("kicks", fmt::format("= \"{}\": must be \"gaussian\" or \"uniform\"", *kicks));
    d.uniform_kicks = *kicks == "uniform";
  }
  if (d.burn_in >= d.time)
    r.fail("burn_in", fmt::format("= {:g}: must be < [dsmc] time = {:g}", d.burn_in, d.time));
}

template <class Spec, class ReadFn>
void read_section(TableReader& top, const char* name, const std::string& origin, Spec& spec,
                  ReadFn read) {
  if (const toml::table* t = top.table(name)) {
    TableReader r(*t, name, origin);
    read(r, spec);
    r.reject_unknown_keys();
  }
}

// An optional section: present means the effect is on, with defaults for keys it leaves out.
template <class Spec, class ReadFn>
void read_optional_section(TableReader& top, const char* name, const std::string& origin,
                           std::optional<Spec>& spec, ReadFn read) {
  if (const toml::table* t = top.table(name)) {
    spec.emplace();
    TableReader r(*t, name, origin);
    read(r, *spec);
    r.reject_unknown_keys();
  }
}

// Input that toml++ 3.3 mishandles is rejected before the parser sees it (found by tests/fuzz):
// - Non-ASCII text. toml++ tests characters for non-ASCII whitespace in many places, error
//   recovery included, and that test reaches __builtin_unreachable() (undefined behaviour) for
//   code points such as U+00E9. Scene files are therefore ASCII, comments and strings included.
// - A table header whose key starts with neither a bare-key character nor a quote ("[?x]"),
//   which reaches an internal assertion of the parser.
void reject_input_the_parser_mishandles(std::string_view text, const std::string& origin) {
  int line = 1, column = 0;
  bool line_start = true;
  for (std::size_t i = 0; i < text.size(); ++i) {
    const char c = text[i];
    ++column;
    if (static_cast<unsigned char>(c) >= 0x80)
      throw SceneError(
          fmt::format("{}:{}:{}: a non-ASCII character; scene files must be ASCII, comments and "
                      "strings included (Debian 12's TOML library mishandles non-ASCII text)",
                      origin, line, column));
    if (line_start && c == '[') {
      std::size_t j = i + 1;
      if (j < text.size() && text[j] == '[') ++j;
      while (j < text.size() && (text[j] == ' ' || text[j] == '\t')) ++j;
      if (j < text.size()) {
        const char k = text[j];
        if (!(std::isalnum(static_cast<unsigned char>(k)) || k == '_' || k == '-' || k == '"' ||
              k == '\''))
          throw SceneError(fmt::format(
              "{}:{}:{}: a table header must start with a key (letters, digits, _ or -, or "
              "a quoted key)",
              origin, line, column));
      }
    }
    if (c == '\n') {
      ++line, column = 0, line_start = true;
    } else if (c != ' ' && c != '\t' && c != '\r') {
      line_start = false;
    }
  }
}

}  // namespace

double Scene::box_length() const {
  const double core_volume = std::numbers::pi / 6.0 * std::pow(potential.R1, 3);
  return std::cbrt(static_cast<double>(system.particles) * core_volume / system.volume_fraction);
}

Scene parse_scene(std::string_view text, std::string_view origin_view) {
  const std::string origin(origin_view);
  reject_input_the_parser_mishandles(text, origin);
  toml::table root;
  try {
    root = toml::parse(text, origin_view);
  } catch (const toml::parse_error& e) {
    throw SceneError(fmt::format("{}:{}:{}: not valid TOML: {}", origin, e.source().begin.line,
                                 e.source().begin.column, e.description()));
  }
  TableReader top(root, "", origin);
  // A misspelt section ("[sytem]") is named as such, not as the section it leaves missing.
  top.accept_only(
      {"version", "system", "potential", "friction", "heating", "init", "run", "observe", "dsmc"});
  Scene s;
  auto version = top.integer("version", Range{});
  if (!version) top.fail("version", fmt::format("is required: version = {}", kSceneVersion));
  if (*version != kSceneVersion)
    top.fail("version",
             fmt::format("= {}: this granular reads version {} only", *version, kSceneVersion));
  if (!top.table("system")) top.fail("system", "section [system] is required");
  read_section(top, "system", origin, s.system, read_system);
  read_section(top, "potential", origin, s.potential, read_potential);
  read_optional_section(top, "friction", origin, s.friction, [](TableReader& r, FrictionSpec& f) {
    f.mu = r.real("mu", non_negative(), f.mu);
  });
  read_optional_section(top, "heating", origin, s.heating, [](TableReader& r, HeatingSpec& h) {
    h.xi = r.real("xi", non_negative(), h.xi);
  });
  read_section(top, "init", origin, s.init, read_init);
  if (!top.table("run")) top.fail("run", "section [run] is required (at least time = ...)");
  read_section(top, "run", origin, s.run, read_run);
  read_section(top, "observe", origin, s.observe,
               [&](TableReader& r, ObserveSpec& o) { read_observe(r, o, s, origin); });
  read_optional_section(top, "dsmc", origin, s.dsmc, read_dsmc);
  top.reject_unknown_keys();

  // Minimum-image periodic forces need the box to hold two interaction ranges.
  const double range = s.potential.R2 + s.run.skin;
  if (s.box_length() < 2.0 * range)
    throw SceneError(fmt::format(
        "{}: [system] particles = {} at volume_fraction = {:g} gives box edge L = {:.4g}, which "
        "must be >= 2 (R2 + skin) = {:.4g}: use more particles",
        origin, s.system.particles, s.system.volume_fraction, s.box_length(), 2.0 * range));
  return s;
}

Scene load_scene(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) throw SceneError(fmt::format("{}: cannot read the scene file", path));
  std::stringstream buffer;
  buffer << in.rdbuf();
  return parse_scene(buffer.str(), path);
}

}  // namespace granular::scene
