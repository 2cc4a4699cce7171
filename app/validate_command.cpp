// granular validate RUNDIR... [-o REPORTDIR]: judge MD runs against the laws; exit 1 on a failure.
#include <fmt/format.h>

#include "atomic_file.hpp"
#include "cli_helpers.hpp"
#include "commands.hpp"
#include "exit_codes.hpp"
#include "laws.hpp"
#include "report.hpp"
#include "run_directory.hpp"
#include "validate_runs.hpp"

namespace granular::app {

int validate_runs(const std::vector<std::string>& dirs, const std::string& report_dir,
                  const validate::LawOptions& options) {
  std::vector<validate::RunData> runs;
  for (const auto& d : dirs) {
    md::require_run_directory(d);
    runs.push_back(validate::load_run(d));
    if (!runs.back().complete)
      throw io::IoError(fmt::format("'{}' is not a complete run (no summary.json)", d));
    if (runs.back().thermo.empty())
      throw io::IoError(fmt::format("'{}' has no thermo.csv: name [observe] thermo_every", d));
  }
  const auto ensembles = validate::group_by_scene(runs);
  const auto laws = validate::check_laws(ensembles, options);
  prepare_output_directory(report_dir, "report.json");
  validate::write_report(report_dir, laws, ensembles);
  validate::write_figures(report_dir, ensembles, laws);
  fmt::print("{:<40} {:<44} {:>11} {:>9} {:>10} {}\n", "law", "group", "measured", "expected",
             "tolerance", "verdict");
  for (const auto& l : laws) {
    const std::string group =
        l.group.size() > 44 ? "..." + l.group.substr(l.group.size() - 41) : l.group;
    fmt::print("{:<40} {:<44} {:>11.4g} {:>9.4g} {:>10.3g} {}\n", l.law, group, l.measured,
               l.expected, l.tolerance, validate::to_string(l.verdict));
  }
  const bool failed = validate::any_failed(laws);
  fmt::print("verdict: {} -> {}/report.md, report.json, figures\n", failed ? "FAIL" : "PASS",
             report_dir);
  return failed ? kValidationFailed : kOk;
}

Command add_validate_command(CLI::App& cli) {
  auto* cmd = cli.add_subcommand(
      "validate",
      "Check MD run directories against the cooling and scaling laws and kinetic theory");
  auto dirs = std::make_shared<std::vector<std::string>>();
  auto out = std::make_shared<std::string>("runs/report");
  auto no_dsmc = std::make_shared<bool>(false);
  cmd->add_option("rundirs", *dirs, "run directories (seeds of one scene are averaged)")
      ->required();
  cmd->add_option("-o,--output", *out, "report directory");
  cmd->add_flag("--no-dsmc", *no_dsmc, "skip the comparison with DSMC of inelastic hard spheres");
  return [=] {
    validate::LawOptions options;
    options.run_dsmc = !*no_dsmc;
    return validate_runs(*dirs, *out, options);
  };
}

}  // namespace granular::app
