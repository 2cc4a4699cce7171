// Each `granular` subcommand registers its options on the CLI and returns the code to exit with.
#pragma once

#include <functional>

#include <CLI/CLI.hpp>

namespace granular::app {

using Command = std::function<int()>;

Command add_run_command(CLI::App& cli);
Command add_predict_command(CLI::App& cli);
Command add_dsmc_command(CLI::App& cli);
Command add_sde_command(CLI::App& cli);
Command add_bench_command(CLI::App& cli);
Command add_validate_command(CLI::App& cli);
Command add_campaign_command(CLI::App& cli);

}  // namespace granular::app
