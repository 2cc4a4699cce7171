#include "commands.hpp"
namespace granular::app {
Command add_bench_command(CLI::App&) {
  return [] { return 2; };
}
}  // namespace granular::app
