// Whether a run can fit before it starts. Under Linux's default overcommit a run too large for
// the machine is not refused at its allocations: it starts, fills memory page by page, swaps,
// and is killed by the kernel (SIGKILL, no message), or kills another process. So `granular
// run` compares the least its engine holds with what this process may still use, and refuses
// before it writes anything (exit 5). What the floor leaves out (the list's entries, the
// friction parts) is caught, where an allocation fails, by std::bad_alloc (exit 5 as well).
#pragma once

#include <cstdint>
#include <optional>
#include <stdexcept>
#include <string>

#include "scene.hpp"

namespace granular::md {

// The least a run of the scene surely holds, whatever its list: the particle arrays
// (Particles: nine doubles and four int32 a grain), the list's reference positions (three
// doubles), its offsets and each grain's cell (one uint32 each): 120 bytes a grain; with the
// friction's books their float parts (12), with the MSD its origins (24). A run at N = 350000
// peaks at 160 to 215 bytes a grain (README, "Peak memory"): the list's entries, the build's
// order and cell starts, a frame's inverse of the tags and the process's own 7 MB of libraries
// come on top, so a scene between the floor and its peak can still be killed by the kernel.
std::uint64_t run_memory_floor(const scene::Scene& scene);

// The bytes this process may still take: the least of the machine's MemAvailable
// (/proc/meminfo), the address-space limit (ulimit -v) less what the process maps already, and
// its cgroup's memory.max less memory.current. nullopt where none of them is known.
std::optional<std::uint64_t> memory_available();

// This process's peak resident set so far, in bytes (getrusage).
double peak_resident_bytes();

// A run that cannot fit: the message names the field, the value, the bytes it needs and those
// available.
class InsufficientMemory : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

// Throws InsufficientMemory where `need` bytes for `count` items (the scene's `field`, items
// called `item`) exceed `available` (nothing is checked where it is nullopt).
void require_fits(const std::string& field, std::int64_t count, const std::string& item,
                  std::uint64_t need, std::optional<std::uint64_t> available);
// The same for a run of the scene: run_memory_floor(scene) for its particles.
void require_memory_for(const scene::Scene& scene, std::optional<std::uint64_t> available);

}  // namespace granular::md
