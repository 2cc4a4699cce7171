// The scene: what the user asked for, as plain structs with defaults filled in. Every model
// (MD, DSMC, the reduced ODE, the SDE) reads this one description, so that comparisons are made
// on the same physics. An absent optional section means the effect is off and builds nothing.
#pragma once

#include <cstdint>
#include <optional>
#include <stdexcept>
#include <string>

namespace granular::scene {

inline constexpr int kSceneVersion = 1;

// A rejected scene: the message names the field, the bad value and what is allowed.
class SceneError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

struct SystemSpec {
  std::int64_t particles = 4000;  // N, number of grains
  double volume_fraction = 0.10;  // phi = N (pi/6) R1^3 / L^3, sets the cubic box edge L
  std::uint64_t seed = 1;         // keys every random stream (placement, velocities, noise)
};

// Hard core of diameter R1 plus repulsive shell V0 ((R2-r)/(r-R1))^2 up to R2. Mass m = 1.
struct PotentialSpec {
  double V0 = 10.0;  // shell amplitude, energy units
  double R1 = 1.0;   // core diameter = contact distance, length unit
  double R2 = 1.1;   // outer edge of the shell
};

struct FrictionSpec {
  double mu = 0.10;  // solid-friction coefficient, F^f = mu |F^n| v_ij / |v_ij|
};

struct HeatingSpec {
  double xi = 0.25;  // white-noise strength: dT/dt|heat = m xi^2
};

struct InitSpec {
  double temperature = 1.0;         // T0: equal speeds sqrt(3 T0), random directions
  double relax_time = 50.0;         // elastic, noise-free relaxation before t = 0
  std::optional<std::string> from;  // extended-XYZ start (positions and velocities); no relax
};

struct RunSpec {
  double dt = 0.0005;                      // velocity-Verlet step
  double time = 100.0;                     // simulated time after t = 0
  double skin = 0.15;                      // Verlet-list skin beyond R2 (the first list's)
  bool adaptive_skin = true;               // skin = "auto": each rebuild chooses the next
  std::optional<double> checkpoint_every;  // simulated time between checkpoints; absent: none
};

struct VdfSpec {
  double from = 0.0;   // start accumulating the histogram at this time
  double every = 1.0;  // sampling interval (time)
  int bins = 100;      // bins over the scaled component c_x in [-c_max, c_max]
  double c_max = 4.0;
};

struct TaggedSpec {
  int count = 5;       // particles with tags 0..count-1 are followed
  double every = 0.5;  // sampling interval (time)
};

struct TrajectorySpec {
  double every = 10.0;  // interval between extended-XYZ frames (time)
};

// Each observable is computed only if named; absent means never computed.
struct ObserveSpec {
  std::optional<double> thermo_every;
  // thermo.csv's W_friction column, which only books of the friction's work can give
  // (Physics::book_friction_work); false leaves it out, and the books' cost with it.
  bool thermo_friction_work = true;
  std::optional<double> sonine_every;
  std::optional<VdfSpec> vdf;
  std::optional<double> msd_every;
  std::optional<TaggedSpec> tagged;
  std::optional<TrajectorySpec> trajectory;
};

// Direct simulation Monte Carlo of the Boltzmann gas that the MD scene corresponds to.
struct DsmcSpec {
  std::optional<double> restitution;  // e; absent: sqrt(1 - mu) from [friction] (1 if none)
  std::int64_t particles = 100000;    // simulated molecules
  double dt = 0.01;                   // collision step in mean free times at T_s
  double sample_every = 1.0;          // in mean free times
  double time = 400.0;                // run length in mean free times
  double burn_in = 50.0;              // discarded start, in mean free times
  bool fixed_energy = false;          // rescale the noise to a fixed energy (Montanero-Santos)
  bool uniform_kicks = false;         // kicks = "uniform": the MD's uniform kicks, not Gaussian
};

struct Scene {
  int version = kSceneVersion;
  SystemSpec system;
  PotentialSpec potential;
  std::optional<FrictionSpec> friction;
  std::optional<HeatingSpec> heating;
  InitSpec init;
  RunSpec run;
  ObserveSpec observe;
  std::optional<DsmcSpec> dsmc;

  double box_length() const;                                   // L from N and phi
  double mu() const { return friction ? friction->mu : 0.0; }  // 0 without [friction]
  double number_density() const {
    return static_cast<double>(system.particles) / (box_length() * box_length() * box_length());
  }
};

// Parses and validates; throws SceneError. `origin` names the source in messages.
Scene parse_scene(std::string_view toml_text, std::string_view origin);
Scene load_scene(const std::string& path);

// The resolved scene, every default written out; parse_scene(to_toml(s)) == s.
std::string to_toml(const Scene& s);

// A small scene that runs in well under a minute on 2 cores: the `granular run` default.
std::string default_scene_toml();

}  // namespace granular::scene
