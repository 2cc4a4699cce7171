// granular: one executable, one verb per model (README, "Command line").
#include <cstdio>
#include <map>
#include <new>

#include <fmt/format.h>

#include "atomic_file.hpp"
#include "commands.hpp"
#include "engine.hpp"
#include "exit_codes.hpp"
#include "memory_budget.hpp"
#include "scene.hpp"
#include "solver_failure.hpp"

int main(int argc, char** argv) {
  using namespace granular;
  CLI::App cli{"granular: frictional granular fluids heated by white noise"};
  cli.require_subcommand(1);
  std::map<std::string, app::Command> commands;
  commands["run"] = app::add_run_command(cli);
  commands["predict"] = app::add_predict_command(cli);
  commands["dsmc"] = app::add_dsmc_command(cli);
  commands["sde"] = app::add_sde_command(cli);
  commands["bench"] = app::add_bench_command(cli);
  commands["validate"] = app::add_validate_command(cli);
  commands["campaign"] = app::add_campaign_command(cli);
  try {
    cli.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    const int code = cli.exit(e);
    return code == 0 ? app::kOk : app::kBadInput;
  }
  try {
    for (const CLI::App* sub : cli.get_subcommands()) return commands.at(sub->get_name())();
  } catch (const scene::SceneError& e) {
    fmt::print(stderr, "granular: scene error: {}\n", e.what());
    return app::kBadInput;
  } catch (const std::invalid_argument& e) {
    fmt::print(stderr, "granular: invalid input: {}\n", e.what());
    return app::kBadInput;
  } catch (const md::NumericalError& e) {
    fmt::print(stderr, "granular: numerical failure: {}\n", e.what());
    return app::kNumerical;
  } catch (const kinetic::SolverFailure& e) {
    fmt::print(stderr, "granular: numerical failure: {}\n", e.what());
    return app::kNumerical;
  } catch (const io::IoError& e) {
    fmt::print(stderr, "granular: i/o error: {}\n", e.what());
    return app::kIo;
  } catch (const md::InsufficientMemory& e) {
    fmt::print(stderr, "granular: out of memory: {}; nothing was written\n", e.what());
    return app::kOutOfMemory;
  } catch (const std::bad_alloc&) {
    fmt::print(stderr,
               "granular: out of memory: the job needs more than this process may allocate "
               "(physical memory, or ulimit -v); a run's last checkpoint is intact\n");
    return app::kOutOfMemory;
  }
  return app::kBadInput;
}
