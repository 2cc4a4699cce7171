// Same seed, same bits: across thread counts, across a checkpoint and resume, and with or
// without the friction's books. And a scene without friction or heating builds neither.
#include <gtest/gtest.h>

#include <atomic>
#include <cmath>
#include <cstring>
#include <filesystem>
#include <map>

#include <fmt/format.h>
#include <omp.h>

#include "atomic_file.hpp"
#include "csv_reader.hpp"
#include "engine.hpp"
#include "initial_state.hpp"
#include "run_directory.hpp"
#include "scene.hpp"
#include "simulation.hpp"

using namespace granular;

namespace {

const char* kScene = R"(version = 1
[system]
particles = 1500
volume_fraction = 0.2
seed = 77
[friction]
mu = 0.1
[heating]
xi = 0.4
[init]
relax_time = 0.5
[run]
time = 1.0
[observe]
thermo_every = 0.05
sonine_every = 0.25
msd_every = 0.1
vdf = { from = 0.2, every = 0.1 }
tagged = { count = 3, every = 0.1 }
)";

std::string fresh_dir(const std::string& name) {
  const std::string dir =
      (std::filesystem::temp_directory_path() / ("granular_test_" + name)).string();
  std::filesystem::remove_all(dir);
  std::filesystem::create_directories(dir);
  return dir;
}

bool same_bits(const md::Particles& a, const md::Particles& b) {
  auto eq = [](const std::vector<double>& x, const std::vector<double>& y) {
    return x.size() == y.size() && std::memcmp(x.data(), y.data(), x.size() * 8) == 0;
  };
  return eq(a.x, b.x) && eq(a.y, b.y) && eq(a.z, b.z) && eq(a.vx, b.vx) && eq(a.vy, b.vy) &&
         eq(a.vz, b.vz) && a.tag == b.tag;
}

// With `choice`, the thread count of each stretch of steps is the choice's.
std::string run_to_end(const scene::Scene& s, const std::string& dir, int threads,
                       md::ThreadChoice* choice = nullptr) {
  omp_set_num_threads(threads);
  md::prepare_run_directory(dir, scene::to_toml(s));
  md::Simulation sim(s, dir);
  sim.run(nullptr, nullptr, -1, choice);
  return io::read_file(dir + "/thermo.csv") + io::read_file(dir + "/sonine.csv") +
         io::read_file(dir + "/msd.csv") + io::read_file(dir + "/vdf.csv") +
         io::read_file(dir + "/tagged.csv");
}

}  // namespace

TEST(Reproducibility, OneAndTwoThreadsGiveIdenticalOutput) {
  const scene::Scene s = scene::parse_scene(kScene, "test");
  const std::string one = run_to_end(s, fresh_dir("threads1"), 1);
  const std::string two = run_to_end(s, fresh_dir("threads2"), 2);
  EXPECT_EQ(one, two);
  EXPECT_GT(one.size(), 1000u);
}

// The thread count may change between any two stretches of steps (thread_choice.hpp follows the
// load): the bits are those of one thread throughout. The policy here probes after every window
// of a single stretch, so that the count changes at least every other stretch, whichever
// count's timings win; the scene's 2000 steps run in stretches of up to 64 steps, so the count
// changes dozens of times, across list builds and observer samples.
TEST(Reproducibility, ThreadsThatFollowTheLoadGiveIdenticalOutput) {
  const scene::Scene s = scene::parse_scene(kScene, "test");
  md::ThreadChoice::Policy every_stretch;
  every_stretch.window_seconds = 0.0;
  every_stretch.probe_every = 1;
  every_stretch.longest_wait = 1;
  md::ThreadChoice choice(2, every_stretch);
  const std::string one = run_to_end(s, fresh_dir("threads_one"), 1);
  const std::string following = run_to_end(s, fresh_dir("threads_following"), 2, &choice);
  EXPECT_EQ(following, one);
  EXPECT_GT(choice.probes(), 20);
  EXPECT_GT(choice.last_rate(1), 0.0) << "stretches ran on one thread";
  EXPECT_GT(choice.last_rate(2), 0.0) << "and on two";
  omp_set_num_threads(2);
}

// A run stopped at an odd step and resumed from its checkpoint ends in the bits of a run straight
// through, outputs and all.
static void expect_resume_is_bitwise(const scene::Scene& s, const std::string& tag) {
  omp_set_num_threads(2);
  md::Simulation straight(s, fresh_dir("straight" + tag));
  straight.run(nullptr);

  const std::string dir = fresh_dir("interrupted" + tag);
  md::prepare_run_directory(dir, scene::to_toml(s));
  {
    // Stop at an odd step, between observer samples and neighbour-list builds, as a signal would.
    md::Simulation first(s, dir);
    const md::RunOutcome partial = first.run(nullptr, nullptr, 1237);
    EXPECT_FALSE(partial.complete);
    EXPECT_EQ(first.engine().step_count(), 1237);
  }
  md::Simulation resumed = md::Simulation::resume(s, dir);
  EXPECT_TRUE(resumed.run(nullptr).complete);
  EXPECT_EQ(resumed.engine().step_count(), straight.engine().step_count());
  EXPECT_TRUE(same_bits(resumed.engine().particles(), straight.engine().particles()));
  const double resumed_work = resumed.engine().friction_work();
  const double straight_work = straight.engine().friction_work();
  EXPECT_EQ(std::memcmp(&resumed_work, &straight_work, sizeof(double)), 0);  // NaN if unbooked
  resumed.write_outputs();
  const std::string straight_dir = fresh_dir("straight_out" + tag);
  for (const auto& o : straight.observers()) o->write(straight_dir);
  int compared = 0;
  for (const char* f : {"thermo.csv", "sonine.csv", "msd.csv", "vdf.csv", "tagged.csv"})
    if (std::filesystem::exists(straight_dir + "/" + f)) {
      EXPECT_EQ(io::read_file(dir + "/" + f), io::read_file(straight_dir + "/" + f)) << f;
      ++compared;
    }
  EXPECT_EQ(compared, static_cast<int>(straight.observers().size()));
}

TEST(Reproducibility, ResumeFromACheckpointIsBitwiseIdentical) {
  expect_resume_is_bitwise(scene::parse_scene(kScene, "test"), "");
}

// A checkpoint whose tags are not a permutation (the MSD and the frames index by tag), whose
// array length runs past the file, or whose list positions are not n is refused as corrupt
// (io::IoError, exit 4), before anything is indexed or allocated by it.
TEST(Reproducibility, ACorruptCheckpointIsRefusedAsCorrupt) {
  const scene::Scene s = scene::parse_scene(kScene, "test");
  const std::string dir = fresh_dir("corrupt");
  md::prepare_run_directory(dir, scene::to_toml(s));
  {
    md::Simulation first(s, dir);
    first.run(nullptr);  // through the relaxation into production: a checkpoint at the end
    first.write_checkpoint();
  }
  const std::string path = dir + "/checkpoint.bin", good = io::read_file(path);
  const std::size_t n = 1500;
  // magic, relaxing flag, five counters, two wall times, n; then nine double arrays and three
  // of images, each a length and n values; then the tags' length.
  const std::size_t tags_length = 8 + 8 + 5 * 8 + 2 * 8 + 8 + 12 * (8 + 8 * n);
  std::uint64_t length = 0;
  std::memcpy(&length, good.data() + tags_length, 8);
  ASSERT_EQ(length, n) << "the layout above is the checkpoint's";
  auto expect_corrupt = [&](std::string bytes, const char* what) {
    io::write_file_atomically(path, bytes);
    try {
      md::Simulation::resume(s, dir);
      ADD_FAILURE() << what << ": resumed";
    } catch (const io::IoError& e) {
      EXPECT_NE(std::string(e.what()).find("corrupt"), std::string::npos)
          << what << ": " << e.what();
    }
  };
  std::string twice = good;  // the first tag written over the second
  std::memcpy(twice.data() + tags_length + 16, good.data() + tags_length + 8, 8);
  expect_corrupt(twice, "a tag twice");
  std::string long_array = good;
  const std::uint64_t huge = 1ull << 33;
  std::memcpy(long_array.data() + tags_length, &huge, 8);
  expect_corrupt(long_array, "a length of 2^33");
  std::string short_list = good;  // the list's first reference array one position short
  const std::uint64_t fewer = n - 1;
  std::memcpy(short_list.data() + tags_length + 8 + 8 * n, &fewer, 8);
  expect_corrupt(short_list, "a reference array of n - 1");
  io::write_file_atomically(path, good);
  EXPECT_NO_THROW(md::Simulation::resume(s, dir));
}

// The same without friction and heating, where the engine fuses half-kicks between events: the
// stop at step 1237 falls between observer samples, and the checkpoint holds whole-step
// velocities.
TEST(Reproducibility, ResumeOfFusedConservativeStepsIsBitwiseIdentical) {
  scene::Scene s = scene::parse_scene(kScene, "test");
  s.friction.reset();
  s.heating.reset();
  expect_resume_is_bitwise(s, "_conservative");
}

// Without thermo.csv the friction's work is not booked, and the checkpoint holds no friction
// parts: the resumed run must still end in the straight run's bits.
TEST(Reproducibility, ResumeWithoutFrictionBooksIsBitwiseIdentical) {
  scene::Scene s = scene::parse_scene(kScene, "test");
  s.observe.thermo_every.reset();
  expect_resume_is_bitwise(s, "_unbooked");
}

// The relaxation runs in stretches that can stop (a signal) and checkpoint like the production
// run's. Stopped after its first stretch and resumed, the run ends in the bits of a run straight
// through, outputs and all; before the relaxation ends no observer has sampled anything. A
// mutant that resumes the relaxation with the scene's friction and heating, restarts it, or
// skips its steps left fails this.
TEST(Reproducibility, RelaxationStoppedAndResumedIsBitwiseIdentical) {
  const scene::Scene s = scene::parse_scene(kScene, "test");
  omp_set_num_threads(2);
  md::Simulation straight(s, fresh_dir("relax_straight"));
  ASSERT_TRUE(straight.relaxing());
  straight.run(nullptr);
  ASSERT_FALSE(straight.relaxing());

  const std::string dir = fresh_dir("relax_stopped");
  md::prepare_run_directory(dir, scene::to_toml(s));
  {
    md::Simulation first(s, dir);
    const std::atomic<bool> stop{true};  // as if a signal came during the first stretch
    EXPECT_FALSE(first.run(nullptr, &stop).complete);
    EXPECT_TRUE(first.relaxing());
    EXPECT_EQ(first.engine().step_count(), 64);  // one stretch of the relaxation's 1000 steps
    EXPECT_TRUE(first.observers().empty());
    EXPECT_FALSE(std::filesystem::exists(dir + "/thermo.csv"));
  }
  md::Simulation resumed = md::Simulation::resume(s, dir);
  EXPECT_TRUE(resumed.relaxing());
  EXPECT_EQ(resumed.engine().step_count(), 64);
  EXPECT_TRUE(resumed.run(nullptr).complete);
  EXPECT_EQ(resumed.engine().step_count(), straight.engine().step_count());
  EXPECT_TRUE(same_bits(resumed.engine().particles(), straight.engine().particles()));
  const std::string straight_dir = fresh_dir("relax_straight_out");
  for (const auto& o : straight.observers()) o->write(straight_dir);
  for (const char* f : {"thermo.csv", "sonine.csv", "msd.csv"})
    EXPECT_EQ(io::read_file(dir + "/" + f), io::read_file(straight_dir + "/" + f)) << f;
}

// The relaxation in stretches is the protocol's relaxation in one call (relaxed_lattice, which
// the benchmarks and fixtures take): a run of one production step from either start has the same
// bits. A mutant that keeps the relaxation's image counters or relaxes with friction fails this.
TEST(Reproducibility, RelaxationInStretchesIsTheProtocolInOneCall) {
  scene::Scene s = scene::parse_scene(kScene, "test");
  s.run.time = s.run.dt;  // one production step
  omp_set_num_threads(2);
  md::Simulation sim(s, fresh_dir("relax_stretches"));
  sim.run(nullptr);
  ASSERT_EQ(sim.engine().step_count(), 1);
  const md::Box box(s.box_length());
  const md::Physics physics = md::physics_of(s);
  md::Engine one_call(md::relaxed_lattice(1500, box, s.init.temperature, s.system.seed, physics,
                                          std::llround(s.init.relax_time / s.run.dt)),
                      box, physics);
  one_call.run_steps(1);
  EXPECT_TRUE(same_bits(sim.engine().particles(), one_call.particles()));
  EXPECT_EQ(sim.engine().particles().ix, one_call.particles().ix);
}

TEST(Scenes, WithoutFrictionOrHeatingNoFrictionOrRngCodeRuns) {
  scene::Scene s = scene::parse_scene(kScene, "test");
  s.friction.reset();
  s.heating.reset();
  md::Simulation sim(s, fresh_dir("plain"));
  sim.run(nullptr);
  const auto ops = sim.engine().operations();
  EXPECT_EQ(ops, (std::vector<std::string>{"velocity_verlet", "pair:shell"}));
  EXPECT_EQ(sim.engine().random_draws(), 0u);
  EXPECT_FALSE(sim.engine().particles().has_friction_forces());
  EXPECT_EQ(sim.engine().friction_work(), 0.0);

  md::Simulation full(scene::parse_scene(kScene, "test"), fresh_dir("full"));
  full.run(nullptr);
  EXPECT_EQ(full.engine().operations(),
            (std::vector<std::string>{"velocity_verlet", "pair:shell+solid_friction",
                                      "white_noise_heating"}));
  EXPECT_EQ(full.engine().random_draws(), 3u * 1500u * 2000u);
  EXPECT_TRUE(full.engine().particles().has_friction_forces());
  EXPECT_GT(full.engine().friction_work(), 0.0);
}

// A frictional scene that does not name thermo books no friction work: no friction parts are
// kept, W_friction is NaN in the engine and null in summary.json, and the friction still acts.
TEST(Scenes, WithoutThermoTheFrictionWorkIsNotBooked) {
  scene::Scene s = scene::parse_scene(kScene, "test");
  s.observe.thermo_every.reset();
  const std::string dir = fresh_dir("unbooked");
  md::prepare_run_directory(dir, scene::to_toml(s));
  md::Simulation sim(s, dir);
  const md::RunOutcome outcome = sim.run(nullptr);
  EXPECT_EQ(sim.engine().operations(),
            (std::vector<std::string>{"velocity_verlet", "pair:shell+solid_friction",
                                      "white_noise_heating"}));
  EXPECT_FALSE(sim.engine().particles().has_friction_forces());
  EXPECT_TRUE(std::isnan(sim.engine().friction_work()));
  md::write_summary(sim, s, dir, outcome, 1);
  EXPECT_NE(io::read_file(dir + "/summary.json").find("\"W_friction\": null"), std::string::npos);
}

// thermo_friction_work = false keeps thermo.csv and drops only its W_friction column, and with
// it the books: no friction parts are kept, and the thermo rows are the booked run's bits but
// for that column (the books change no force, below). The resolved scene keeps the choice.
TEST(Scenes, ThermoWithoutFrictionWorkBooksNothing) {
  const scene::Scene booked = scene::parse_scene(kScene, "test");
  scene::Scene s = booked;
  s.observe.thermo_friction_work = false;
  const scene::Scene resolved = scene::parse_scene(scene::to_toml(s), "resolved");
  EXPECT_FALSE(resolved.observe.thermo_friction_work);
  std::map<std::string, io::Columns> thermo;
  for (const auto& [name, scene] : {std::pair{"books", booked}, std::pair{"no_books", s}}) {
    const std::string dir = fresh_dir(std::string("thermo_") + name);
    md::Simulation sim(scene, dir);
    sim.run(nullptr);
    sim.write_outputs();
    EXPECT_EQ(sim.engine().particles().has_friction_forces(), scene.observe.thermo_friction_work);
    thermo[name] = io::read_csv(dir + "/thermo.csv");
  }
  EXPECT_TRUE(thermo["books"].contains("W_friction"));
  EXPECT_GT(thermo["books"].at("W_friction").back(), 0.0);
  EXPECT_FALSE(thermo["no_books"].contains("W_friction"));
  EXPECT_EQ(thermo["no_books"].size() + 1, thermo["books"].size());
  for (const auto& [column, values] : thermo["no_books"])
    EXPECT_EQ(values, thermo["books"].at(column)) << column;
}

// The books change no force: with and without them, heated (the heating pass with and without
// its friction sums) and unheated (per-step passes against fused half-kicks), the trajectories
// have the same bits over 300 steps with list rebuilds. A mutant that drops the friction when
// unbooked, or rounds it differently, fails this; the booked run's work shows friction acted.
TEST(Reproducibility, FrictionBooksChangeNoBit) {
  const md::Box box(std::cbrt(1500 * M_PI / 6.0 / 0.3));
  const md::Particles start = md::relaxed_lattice(1500, box, 1.0, 9, md::Physics{}, 200);
  for (const bool heated : {true, false}) {
    md::Physics booked;
    booked.mu = 0.1;
    if (heated) booked.xi = 0.4;
    md::Physics unbooked = booked;
    unbooked.book_friction_work = false;
    md::Engine with_books(start, box, booked), without_books(start, box, unbooked);
    with_books.run_steps(300);
    without_books.run_steps(300);
    ASSERT_GT(with_books.neighbor_list().builds(), 2);
    EXPECT_GT(with_books.friction_work(), 0.0);
    EXPECT_TRUE(std::isnan(without_books.friction_work()));
    EXPECT_FALSE(without_books.particles().has_friction_forces());
    EXPECT_TRUE(same_bits(with_books.particles(), without_books.particles())) << heated;
  }
}

// Without friction and heating, run_steps(n) folds each step's second half-kick into the next
// step's pass; the same additions in the same order, so n single steps give the same bits,
// across list rebuilds (300 steps at phi = 0.3 see several). A mutant that doubles the kick as
// v + 2 h f in one addition fails this.
TEST(Reproducibility, FusedConservativeStepsAreSingleSteps) {
  const md::Box box(std::cbrt(1500 * M_PI / 6.0 / 0.3));
  const md::Particles start = md::relaxed_lattice(1500, box, 1.0, 9, md::Physics{}, 200);
  md::Engine fused(start, box, md::Physics{}), single(start, box, md::Physics{});
  fused.run_steps(300);
  for (int k = 0; k < 300; ++k) single.step();
  ASSERT_GT(single.neighbor_list().builds(), 2);
  const md::Particles &a = fused.particles(), &b = single.particles();
  using Array = std::vector<double> md::Particles::*;
  for (const Array member : {&md::Particles::x, &md::Particles::y, &md::Particles::z,
                             &md::Particles::vx, &md::Particles::vy, &md::Particles::vz})
    EXPECT_EQ(std::memcmp((a.*member).data(), (b.*member).data(), a.size() * sizeof(double)), 0);
}

// With heating, run_steps(n) removes each step's mean velocity in the next step's first pass;
// n single steps remove it in a pass of their own. The same subtractions, so the same bits, and
// the same books. A mutant that skips the removal between steps, or removes it twice, fails.
TEST(Reproducibility, HeatedStepsRemoveTheMeanInTheNextPassExactly) {
  const md::Box box(std::cbrt(1500 * M_PI / 6.0 / 0.3));
  const md::Particles start = md::relaxed_lattice(1500, box, 1.0, 9, md::Physics{}, 200);
  for (const bool booked : {true, false}) {
    md::Physics physics;
    physics.mu = 0.1, physics.xi = 0.4, physics.book_friction_work = booked;
    md::Engine fused(start, box, physics), single(start, box, physics);
    fused.run_steps(300);
    for (int k = 0; k < 300; ++k) single.step();
    EXPECT_TRUE(same_bits(fused.particles(), single.particles())) << booked;
    EXPECT_EQ(fused.heating_work(), single.heating_work());
    if (booked) {
      EXPECT_EQ(fused.friction_work(), single.friction_work());
    }
  }
}

// A swept step (swept_step.cpp: the kick and drift, the rows and the heating slab by slab) runs
// the same operations as the separate passes, so it gives the same bits: for each model, on 1,
// 2 and 3 threads, over 240 steps in calls of 40 with several list builds, in which the
// unheated sweeps stop and rebuild and the heated ones give way to the passes near each build.
// Unheated, also two steps to a sweep (swept_pair.cpp) on every thread count, and one: a pair's
// second step stops at builds, and pairs give way to single sweeps near them. A mutant that
// finishes a block before its last writer slab's rows, drifts a slab twice or not at all, sums
// the blocks in another order, or runs a pair's second rows before the first step's forces are
// complete fails this.
TEST(Reproducibility, SweptStepsGiveTheBitsOfSeparatePasses) {
  const md::Box box(std::cbrt(6000 * M_PI / 6.0 / 0.3));
  const md::Particles start = md::relaxed_lattice(6000, box, 1.0, 5, md::Physics{}, 100);
  using Sweeping = md::Engine::SweptSteps;
  // Conservative; frictional free cooling, unbooked (swept like the conservative model); heated;
  // heated with friction; with the friction's books; frictional free cooling with the books
  // (model 7, its blocks finished in the sweep like the heated ones'); and the first and the
  // heated booked one with an adaptive skin (models 5 and 6), whose choice must see the same list
  // lives on both paths.
  for (const int variant : {0, 4, 1, 2, 3, 7, 5, 6}) {
    const int model = variant == 5 ? 0 : variant == 6 ? 3 : variant;
    md::Physics physics;
    if (model >= 1 && model <= 3) physics.xi = 0.4;
    if (model >= 2) physics.mu = 0.1;
    physics.book_friction_work = model == 3 || model == 7;
    physics.adaptive_skin = variant >= 5;
    for (const int threads : {1, 2, 3}) {
      omp_set_num_threads(threads);
      md::Engine swept(start, box, physics), passes(start, box, physics);
      md::Engine single(start, box, physics);  // unheated: one step to a sweep
      swept.set_swept_steps(Sweeping::kAlways);
      swept.set_paired_steps(md::Engine::PairedSteps::kAlways);
      passes.set_swept_steps(Sweeping::kNever);
      single.set_swept_steps(Sweeping::kAlways);
      single.set_paired_steps(md::Engine::PairedSteps::kNever);
      const bool unheated = model == 0 || model == 4;
      for (int call = 0; call < 6; ++call) {
        swept.run_steps(40), passes.run_steps(40);
        if (unheated) single.run_steps(40);
      }
      const std::string what = fmt::format("variant {}, {} threads", variant, threads);
      ASSERT_GT(swept.neighbor_list().builds(), 3) << what;
      EXPECT_EQ(passes.swept_steps(), 0) << what;
      // Unheated without books, every step is swept, most of them in pairs (all but the first
      // of each call and those near a build); heated or booked, all but the first of each call
      // and those near a build (about one in ten here).
      if (unheated) {
        EXPECT_EQ(swept.swept_steps(), 240) << what;
        EXPECT_GT(swept.paired_steps(), 180) << what;
        EXPECT_EQ(single.swept_steps(), 240) << what;
        EXPECT_EQ(single.paired_steps(), 0) << what;
        EXPECT_TRUE(same_bits(single.particles(), passes.particles())) << what;
      } else {
        EXPECT_GT(swept.swept_steps(), 180) << what;
        EXPECT_EQ(swept.paired_steps(), 0) << what;
      }
      EXPECT_TRUE(same_bits(swept.particles(), passes.particles())) << what;
      EXPECT_EQ(swept.neighbor_list().skin(), passes.neighbor_list().skin()) << what;
      if (physics.adaptive_skin) {
        EXPECT_NE(swept.neighbor_list().skin(), physics.skin) << what << ": the skin never moved";
      }
      EXPECT_EQ(swept.particles().fx, passes.particles().fx) << what;
      EXPECT_EQ(swept.heating_work(), passes.heating_work()) << what;
      if (physics.books_friction_work()) {
        EXPECT_EQ(swept.friction_work(), passes.friction_work()) << what;
      }
    }
  }
  omp_set_num_threads(2);
}

TEST(RunDirectory, RefusesADirectoryOfAnotherScene) {
  const std::string dir = fresh_dir("other");
  std::filesystem::remove_all(dir);
  md::prepare_run_directory(dir, "version = 1\n# scene A\n");
  EXPECT_THROW(md::prepare_run_directory(dir, "version = 1\n# scene B\n"), io::IoError);
  EXPECT_EQ(md::prepare_run_directory(dir, "version = 1\n# scene A\n"),
            md::RunDirectoryState::kIncomplete);
  const std::string junk = fresh_dir("junk");
  io::write_file_atomically(junk + "/notes.txt", "mine");
  EXPECT_THROW(md::prepare_run_directory(junk, "version = 1\n"), io::IoError);
  EXPECT_EQ(io::read_file(junk + "/notes.txt"), "mine");
}
