// What a run may take before it starts (memory_budget.hpp), and the streamed whole-file write
// that keeps a checkpoint's copy of the state out of memory (atomic_file.hpp).
#include <gtest/gtest.h>

#include <cstring>
#include <filesystem>
#include <fstream>
#include <memory>
#include <optional>
#include <sstream>
#include <stdexcept>
#include <string>

#include "atomic_file.hpp"
#include "dsmc.hpp"
#include "engine.hpp"
#include "free_memory.hpp"
#include "initial_state.hpp"
#include "memory_budget.hpp"
#include "scene.hpp"
#include "simulation.hpp"

using namespace granular;

namespace {

scene::Scene scene_of(std::int64_t particles, bool books, bool msd) {
  scene::Scene s;
  s.system.particles = particles;
  s.friction = scene::FrictionSpec{0.1};
  if (books) s.observe.thermo_every = 0.1;
  if (msd) s.observe.msd_every = 0.1;
  return s;
}

// The resident set now, from /proc/self/status (VmRSS, kB).
double resident_bytes() {
  std::ifstream in("/proc/self/status");
  for (std::string line; std::getline(in, line);)
    if (line.rfind("VmRSS:", 0) == 0) return 1024.0 * std::stod(line.substr(6));
  return 0;
}

std::string contents(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  std::ostringstream out;
  out << in.rdbuf();
  return out.str();
}

}  // namespace

// A large block freed goes back to the system once return_free_memory runs, the second time as
// the first. After the first free glibc serves a block of that size from the heap, where a freed
// one stays resident: the holes that the relaxation's engine and the frames had left on a run's
// peak. (ASan's allocator keeps freed blocks in quarantine: nothing to measure there.)
TEST(MemoryBudget, AFreedLargeBlockLeavesTheResidentSet) {
#if defined(__SANITIZE_ADDRESS__)
  GTEST_SKIP() << "ASan quarantines freed blocks";
#endif
  constexpr std::size_t kBytes = 16 << 20;
  for (int round = 0; round < 2; ++round) {
    auto block = std::make_unique_for_overwrite<char[]>(kBytes);
    std::memset(block.get(), 1, kBytes);
    const double held = resident_bytes();
    block.reset();
    md::return_free_memory();
    // Other threads of the test may touch a few pages meanwhile: half the block is the margin.
    EXPECT_LT(resident_bytes(), held - 0.5 * kBytes) << "round " << round;
  }
}

// The floor is a floor: an engine of N = 200000 (the friction's books on) takes at least that
// much memory as it is built, its arrays all written. If the floor counted an array the engine
// does not hold, or a field twice, it would exceed what the engine took and a run that fits
// would be refused.
TEST(MemoryBudget, AnEngineHoldsAtLeastTheFloor) {
  const scene::Scene s = scene_of(200000, true, false);
  const double before = resident_bytes();
  md::Engine engine(md::lattice_start(200000, md::Box(s.box_length()), 1.0, 1),
                    md::Box(s.box_length()), md::physics_of(s));
  engine.run_steps(2);
  const double grown = resident_bytes() - before;
  EXPECT_GE(grown, static_cast<double>(md::run_memory_floor(s)))
      << "the engine grew the resident set by " << grown << " bytes";
  // And the books and the MSD add their arrays: 12 and 24 bytes a particle.
  EXPECT_EQ(md::run_memory_floor(scene_of(1000, true, false)) -
                md::run_memory_floor(scene_of(1000, false, false)),
            12000u);
  EXPECT_EQ(md::run_memory_floor(scene_of(1000, false, true)) -
                md::run_memory_floor(scene_of(1000, false, false)),
            24000u);
}

// A scene whose floor passes what the process may use is refused with the field, the value and
// both sizes; one that fits, or where nothing is known of the limits, is not.
// The same for DSMC: a heated gas of 300000 molecules with their displacements tracked raises
// the process's peak by at least the floor that `granular dsmc` checks before it writes
// anything (each test runs in a process of its own under ctest, so the peak before is small).
TEST(MemoryBudget, ADsmcHoldsAtLeastItsFloor) {
  kinetic::DsmcParams p;
  p.particles = 300000;
  p.xi = 1.0;
  p.kicks.uniform = true;  // displacements need kicks every step
  p.track_displacements = true;
  p.time = 0.6, p.burn_in = 0.1, p.sample_every = 0.01;  // 50 samples: 20 blocks need 40
  const double before = md::peak_resident_bytes();
  kinetic::run_dsmc(p, kinetic::InelasticHardSpheres{0.9});
  EXPECT_GE(md::peak_resident_bytes() - before, static_cast<double>(kinetic::dsmc_memory_floor(p)))
      << "floor " << kinetic::dsmc_memory_floor(p) << " bytes";
  EXPECT_EQ(kinetic::dsmc_memory_floor(p), 300000u * 56u);
}

TEST(MemoryBudget, ARunThatCannotFitIsRefusedByName) {
  const scene::Scene s = scene_of(200000000, true, true);
  const std::uint64_t floor = md::run_memory_floor(s);
  try {
    md::require_memory_for(s, floor - 1);
    ADD_FAILURE() << "a run one byte beyond what may be used was accepted";
  } catch (const md::InsufficientMemory& e) {
    const std::string message = e.what();
    EXPECT_NE(message.find("[system] particles = 200000000"), std::string::npos) << message;
    EXPECT_NE(message.find("needs at least"), std::string::npos) << message;
  }
  EXPECT_NO_THROW(md::require_memory_for(s, floor));
  EXPECT_NO_THROW(md::require_memory_for(s, std::nullopt));
  // On Linux the machine's MemAvailable is always known, and it is less than the machine has.
  const auto available = md::memory_available();
  ASSERT_TRUE(available.has_value());
  EXPECT_GT(*available, 0u);
  EXPECT_LT(*available, 1ull << 50);
}

// The streamed write gives the file its content, and a writer that fails leaves the old file
// whole and no temporary file behind.
TEST(AtomicFile, AStreamedWriteIsWholeOrNotAtAll) {
  const std::string dir = testing::TempDir() + "/granular_streamed_write";
  std::filesystem::create_directories(dir);
  const std::string path = dir + "/file.bin";
  const std::string big(3 << 20, 'x');  // past the writer's buffer, so straight to the file
  io::write_file_atomically(path, [&](std::ostream& out) {
    out << "head ";
    out.write(big.data(), static_cast<std::streamsize>(big.size()));
    out << " tail";
  });
  EXPECT_EQ(contents(path), "head " + big + " tail");
  EXPECT_THROW(io::write_file_atomically(path,
                                         [](std::ostream& out) {
                                           out << "half";
                                           throw std::runtime_error("the writer failed");
                                         }),
               std::runtime_error);
  EXPECT_EQ(contents(path), "head " + big + " tail");
  EXPECT_FALSE(std::filesystem::exists(path + ".tmp"));
  std::filesystem::remove_all(dir);
}
