// libFuzzer target for the scene parser: any input must either parse into a scene whose resolved
// form parses back to itself, or be rejected with a SceneError; never crash, hang or trip a
// sanitizer. Build and run: tests/fuzz/run_fuzzer.sh SECONDS.
#include <cstddef>
#include <cstdint>
#include <cstdlib>
#include <string_view>

#include "scene.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const std::string_view text(reinterpret_cast<const char*>(data), size);
  try {
    const auto s = granular::scene::parse_scene(text, "fuzz");
    const std::string resolved = granular::scene::to_toml(s);
    if (granular::scene::to_toml(granular::scene::parse_scene(resolved, "resolved")) != resolved)
      std::abort();
  } catch (const granular::scene::SceneError&) {
  }
  return 0;
}
