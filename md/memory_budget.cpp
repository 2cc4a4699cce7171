#include "memory_budget.hpp"

#include <sys/resource.h>

#include <algorithm>
#include <cstdint>
#include <fstream>
#include <sstream>
#include <string>

#include <fmt/format.h>

#include "particles.hpp"
#include "simulation.hpp"

namespace granular::md {
namespace {

// The value of `key` in a "Key:   123 kB" file (/proc/meminfo, /proc/self/status), in bytes.
std::optional<std::uint64_t> kilobytes_field(const char* path, const std::string& key) {
  std::ifstream in(path);
  for (std::string line; std::getline(in, line);)
    if (line.rfind(key + ":", 0) == 0) {
      std::istringstream fields(line.substr(key.size() + 1));
      std::uint64_t kb = 0;
      if (fields >> kb) return kb * 1024;
    }
  return std::nullopt;
}

// A cgroup v2 file holding one number, or "max" (no limit: nullopt).
std::optional<std::uint64_t> cgroup_value(const char* path) {
  std::ifstream in(path);
  std::uint64_t v = 0;
  if (in >> v) return v;
  return std::nullopt;
}

}  // namespace

std::uint64_t run_memory_floor(const scene::Scene& scene) {
  // Particles' own arrays, counted from its lists of them, so that the floor follows the struct.
  const Particles none;
  std::uint64_t per_particle = none.real_arrays().size() * sizeof(double) +
                               none.image_arrays().size() * sizeof(std::int32_t) +
                               sizeof(std::int32_t);               // tag
  per_particle += 3 * sizeof(double) + 2 * sizeof(std::uint32_t);  // the list's
  if (physics_of(scene).books_friction_work()) per_particle += 3 * sizeof(float);
  if (scene.observe.msd_every) per_particle += 3 * sizeof(double);
  return static_cast<std::uint64_t>(std::max<std::int64_t>(scene.system.particles, 0)) *
         per_particle;
}

std::optional<std::uint64_t> memory_available() {
  std::optional<std::uint64_t> least = kilobytes_field("/proc/meminfo", "MemAvailable");
  auto take = [&least](std::uint64_t bytes) { least = least ? std::min(*least, bytes) : bytes; };
  rlimit limit{};
  if (getrlimit(RLIMIT_AS, &limit) == 0 && limit.rlim_cur != RLIM_INFINITY) {
    const std::uint64_t mapped = kilobytes_field("/proc/self/status", "VmSize").value_or(0);
    take(limit.rlim_cur > mapped ? limit.rlim_cur - mapped : 0);
  }
  if (const auto max = cgroup_value("/sys/fs/cgroup/memory.max")) {
    const std::uint64_t used = cgroup_value("/sys/fs/cgroup/memory.current").value_or(0);
    take(*max > used ? *max - used : 0);
  }
  return least;
}

double peak_resident_bytes() {
  rusage usage{};
  getrusage(RUSAGE_SELF, &usage);
  return static_cast<double>(usage.ru_maxrss) * 1024.0;  // ru_maxrss is in KiB on Linux
}

void require_fits(const std::string& field, std::int64_t count, const std::string& item,
                  std::uint64_t need, std::optional<std::uint64_t> available) {
  if (!available || need <= *available) return;
  const double gib = 1024.0 * 1024.0 * 1024.0;
  const std::uint64_t per_item =
      need / static_cast<std::uint64_t>(std::max<std::int64_t>(1, count));
  throw InsufficientMemory(fmt::format(
      "{} = {}: the run needs at least {:.3g} GiB ({} bytes a {}), more than the {:.3g} GiB this "
      "process may still use (the least of MemAvailable, ulimit -v and the cgroup's "
      "memory.max); no more than {} {}s can fit, and likely fewer",
      field, count, need / gib, per_item, item, *available / gib,
      *available / std::max<std::uint64_t>(1, per_item), item));
}

void require_memory_for(const scene::Scene& scene, std::optional<std::uint64_t> available) {
  require_fits("[system] particles", scene.system.particles, "particle", run_memory_floor(scene),
               available);
}

}  // namespace granular::md
