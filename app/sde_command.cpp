// granular sde [--dims 1|3] [--delta D] [--noise D] [--dt] [--walkers] [--time] [--scheme] [-o DIR]
#include <fmt/format.h>
#include <nlohmann/json.hpp>

#include "atomic_file.hpp"
#include "cli_helpers.hpp"
#include "commands.hpp"
#include "dry_friction_sde.hpp"
#include "exit_codes.hpp"

namespace granular::app {

Command add_sde_command(CLI::App& cli) {
  auto* cmd = cli.add_subcommand(
      "sde", "One grain with dry friction and white noise: dv = -Delta s(v) dt + sqrt(D) dW");
  struct Options {
    kinetic::DryFrictionSde model;
    kinetic::SdeRunSpec run;
    std::string scheme = "proximal", out = "runs/sde";
  };
  auto opt = std::make_shared<Options>();
  cmd->add_option("--dims", opt->model.dims, "1: s = sign(v); 3: s = v/|v|")
      ->check(CLI::IsMember({1, 3}));
  cmd->add_option("--delta", opt->model.delta, "friction deceleration Delta > 0");
  cmd->add_option("--noise", opt->model.noise, "noise strength D > 0");
  cmd->add_option("--dt", opt->run.dt, "time step");
  cmd->add_option("--walkers", opt->run.walkers, "independent walkers");
  cmd->add_option("--burn-in", opt->run.burn_in, "discarded start");
  cmd->add_option("--time", opt->run.sample_time, "averaging window");
  cmd->add_option("--block", opt->run.block, "MSD block for the diffusion constant");
  cmd->add_option("--seed", opt->run.seed, "random seed");
  cmd->add_option("--scheme", opt->scheme, "euler-maruyama or proximal")
      ->check(CLI::IsMember({"euler-maruyama", "proximal"}));
  cmd->add_option("-o,--output", opt->out, "output directory");
  return [opt]() -> int {
    opt->run.scheme = opt->scheme == "proximal" ? kinetic::SdeScheme::kProximalSplitting
                                                : kinetic::SdeScheme::kEulerMaruyama;
    const auto s = kinetic::simulate(opt->model, opt->run);
    const auto x = kinetic::exact(opt->model);
    prepare_output_directory(opt->out, "sde.json");
    std::string csv = "v,f,f_exact\n";
    for (std::size_t k = 0; k < s.density.size(); ++k)
      csv += fmt::format("{:.6g},{:.8g},{:.8g}\n", s.bin_centres[k], s.density[k],
                         x.density(s.bin_centres[k]));
    auto entry = [](const kinetic::Estimate& e, double exact) {
      return nlohmann::json{{"value", e.value}, {"error", e.error}, {"exact", exact}};
    };
    nlohmann::json j = {{"dims", opt->model.dims},
                        {"delta", opt->model.delta},
                        {"noise", opt->model.noise},
                        {"dt", opt->run.dt},
                        {"walkers", opt->run.walkers},
                        {"scheme", opt->scheme},
                        {"mean_v2", entry(s.mean_v2, x.mean_v2)},
                        {"mean_speed", entry(s.mean_speed, x.mean_speed)},
                        {"diffusion", entry(s.diffusion, x.diffusion)}};
    io::write_file_atomically(opt->out + "/vdf.csv", csv);
    io::write_file_atomically(opt->out + "/sde.json", j.dump(2) + "\n");
    fmt::print("{:<12}{:>14}{:>12}{:>12}\n", "", "measured", "+-", "exact");
    fmt::print("{:<12}{:>14.6g}{:>12.2g}{:>12.6g}\n", "<|v|^2>", s.mean_v2.value, s.mean_v2.error,
               x.mean_v2);
    fmt::print("{:<12}{:>14.6g}{:>12.2g}{:>12.6g}\n", "<|v|>", s.mean_speed.value,
               s.mean_speed.error, x.mean_speed);
    fmt::print("{:<12}{:>14.6g}{:>12.2g}{:>12.6g}\n", "D_x", s.diffusion.value, s.diffusion.error,
               x.diffusion);
    fmt::print("-> {}/sde.json, vdf.csv\n", opt->out);
    return kOk;
  };
}

}  // namespace granular::app
