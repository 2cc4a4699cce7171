// granular dsmc [SCENE] [--sweep-e LIST] [-o DIR]: the Boltzmann gas of the scene's physics.
#include <cmath>

#include <fmt/format.h>
#include <nlohmann/json.hpp>

#include "atomic_file.hpp"
#include "cli_helpers.hpp"
#include "collision_map.hpp"
#include "commands.hpp"
#include "dsmc.hpp"
#include "exit_codes.hpp"
#include "memory_budget.hpp"
#include "plot.hpp"
#include "sonine.hpp"

namespace granular::app {
namespace {

// e from [dsmc] restitution, or else sqrt(1 - mu) (the paper's analogy mu <-> 1 - e^2), which
// gives a restitution only for mu <= 1.
double restitution_of(const scene::Scene& s) {
  if (s.dsmc && s.dsmc->restitution) return *s.dsmc->restitution;
  const double mu = s.mu();
  if (mu > 1)
    throw std::invalid_argument(fmt::format(
        "[friction] mu = {:g}: the analogy e = sqrt(1 - mu) needs mu <= 1; set [dsmc] restitution "
        "in [0, 1], or sweep it with --sweep-e",
        mu));
  return std::sqrt(1.0 - mu);
}

// The scene's physics as DSMC parameters: n and sigma from [system] and R1, xi from [heating],
// e from restitution_of where the rule takes one.
kinetic::DsmcParams params_of(const scene::Scene& s) {
  const scene::DsmcSpec spec = s.dsmc.value_or(scene::DsmcSpec{});
  kinetic::DsmcParams p;
  p.particles = spec.particles;
  p.density = s.number_density();
  p.sigma = s.potential.R1;
  p.xi = s.heating ? s.heating->xi : 0.0;
  p.heating = s.heating ? kinetic::DsmcHeating::kWhiteNoise : kinetic::DsmcHeating::kNone;
  p.kicks = {spec.uniform_kicks, spec.fixed_energy};
  p.temperature = s.init.temperature > 0 ? s.init.temperature : 1.0;
  p.dt = spec.dt;
  p.sample_every = spec.sample_every;
  p.time = spec.time;
  p.burn_in = spec.burn_in;
  p.seed = s.system.seed;
  return p;
}

nlohmann::json summary_of(const kinetic::DsmcParams& p, const kinetic::DsmcResult& r) {
  return {{"restitution", p.restitution},
          {"particles", p.particles},
          {"xi", p.xi},
          {"dt_mean_free_times", p.dt},
          {"time_mean_free_times", p.time},
          {"mean_free_time", r.mean_free_time},
          {"a2", r.a2.value},
          {"a2_err", r.a2.error},
          {"a3", r.a3.value},
          {"a3_err", r.a3.error},
          {"a4", r.a4.value},
          {"a4_err", r.a4.error},
          {"T_s", r.temperature.value},
          {"T_s_err", r.temperature.error},
          {"error_method", "block averages over 20 consecutive blocks after the burn-in"},
          {"collision_rate", r.collision_rate},
          {"enskog_collision_rate", r.enskog_rate},
          {"energy_loss_rate", r.energy_loss_rate},
          {"predicted_energy_loss_rate", r.predicted_loss_rate},
          {"collisions", r.collisions},
          {"wall_seconds", r.wall_seconds},
          {"collisions_per_second", r.collisions / std::max(r.wall_seconds, 1e-9)},
          {"second_sonine_a2", kinetic::second_sonine_white_noise(p.restitution).a2},
          {"second_sonine_a3", kinetic::second_sonine_white_noise(p.restitution).a3},
          {"first_sonine_a2", kinetic::a2_first_sonine_white_noise(p.restitution)}};
}

void write_run(const std::string& dir, const kinetic::DsmcParams& p, const kinetic::DsmcResult& r) {
  std::string series = "t,T,a2,a3,a4\n";
  for (const auto& row : r.series)
    series +=
        fmt::format("{:.8g},{:.8g},{:.6g},{:.6g},{:.6g}\n", row[0], row[1], row[2], row[3], row[4]);
  std::string vdf = "c,f,f_MB\n";
  for (std::size_t k = 0; k < r.vdf_density.size(); ++k)
    vdf += fmt::format("{:.6g},{:.8g},{:.8g}\n", r.vdf_centres[k], r.vdf_density[k],
                       std::exp(-r.vdf_centres[k] * r.vdf_centres[k]) / std::sqrt(M_PI));
  io::write_file_atomically(dir + "/timeseries.csv", series);
  io::write_file_atomically(dir + "/vdf.csv", vdf);
  io::write_file_atomically(dir + "/summary.json", summary_of(p, r).dump(2) + "\n");
}

}  // namespace

Command add_dsmc_command(CLI::App& cli) {
  auto* cmd = cli.add_subcommand(
      "dsmc", "DSMC of inelastic hard spheres for the scene (e = sqrt(1 - mu) by default)");
  struct Options {
    std::string scene, out, sweep, rule = "ihs";
  };
  auto opt = std::make_shared<Options>();
  cmd->add_option("scene", opt->scene, "scene file (default: the embedded default scene)");
  cmd->add_option("--sweep-e", opt->sweep,
                  "restitution values: a,b,c or lo:hi:n (log-spaced), each in (0, 1]; at e = 1 "
                  "the elastic gas at equilibrium, the e -> 1 limit of the heated state");
  cmd->add_option("--rule", opt->rule,
                  "ihs: inelastic hard spheres at e; frictional: the exact binary frictional "
                  "collision (tabulated)")
      ->check(CLI::IsMember({"ihs", "frictional"}));
  cmd->add_option("-o,--output", opt->out, "output directory (default: runs/<scene>-dsmc)");
  return [opt]() -> int {
    const scene::Scene s = scene_or_default(opt->scene);
    kinetic::DsmcParams p = params_of(s);
    const std::string dir =
        opt->out.empty() ? "runs/" + scene_stem(opt->scene) + "-dsmc" : opt->out;
    // Before the output directory is touched: a run too large for the machine is refused by
    // name, exit 5, not started to fail at its allocation (or be killed by the kernel).
    md::require_fits("[dsmc] particles", p.particles, "molecule", kinetic::dsmc_memory_floor(p),
                     md::memory_available());
    if (opt->rule == "frictional") {
      if (!opt->sweep.empty()) throw std::invalid_argument("--sweep-e goes with --rule ihs");
      const kinetic::FrictionalPair pair =
          frictional_pair(s, "take --rule ihs with [dsmc] restitution");
      p.restitution = restitution_of(s);  // for the summary's Sonine values at the analogy's e
      prepare_output_directory(dir, "summary.json");
      const kinetic::CollisionMap map(pair);
      const double map_error = map.interpolation_error(200, 1);
      const auto r = kinetic::run_dsmc(p, map);
      write_run(dir, p, r);
      nlohmann::json j = summary_of(p, r);
      j["rule"] = "frictional (exact binary collision, tabulated 48 x 48 in log w and b)";
      j.erase("restitution");
      j["map_build_seconds"] = map.build_seconds();
      j["map_interpolation_error"] = map_error;
      io::write_file_atomically(dir + "/summary.json", j.dump(2) + "\n");
      fmt::print(
          "frictional gas, mu = {:g}: a2 = {:.6f} +- {:.6f}, a3 = {:.6f} +- {:.6f}, T_s = {:.6g}\n",
          map.pair().mu, r.a2.value, r.a2.error, r.a3.value, r.a3.error, r.temperature.value);
      fmt::print(
          "map: {:.2f} s, interpolation error {:.2g}; encounter rate {:.6g} (Enskog at R2 {:.6g}); "
          "energy loss {:.6g} (binary k: {:.6g}); {:.3g} collisions/s -> {}\n",
          map.build_seconds(), map_error, r.collision_rate, r.enskog_rate, r.energy_loss_rate,
          r.predicted_loss_rate, r.collisions / r.wall_seconds, dir);
      return kOk;
    }
    if (opt->sweep.empty()) {
      p.restitution = restitution_of(s);
      prepare_output_directory(dir, "summary.json");
      const auto r = kinetic::run_dsmc(p, {p.restitution});
      write_run(dir, p, r);
      fmt::print(
          "e = {:.6g}: a2 = {:.6f} +- {:.6f} (second Sonine {:.6f}), a3 = {:.6f} +- {:.6f} (second "
          "Sonine {:.6f})\n",
          p.restitution, r.a2.value, r.a2.error,
          kinetic::second_sonine_white_noise(p.restitution).a2, r.a3.value, r.a3.error,
          kinetic::second_sonine_white_noise(p.restitution).a3);
      fmt::print(
          "T_s = {:.6g} +- {:.2g}; collision rate {:.6g} (Enskog {:.6g}); {:.3g} collisions/s -> "
          "{}\n",
          r.temperature.value, r.temperature.error, r.collision_rate, r.enskog_rate,
          r.collisions / r.wall_seconds, dir);
      return kOk;
    }
    const auto es = parse_value_list(opt->sweep, "--sweep-e");
    for (double e : es)
      if (!(e > 0 && e <= 1))
        throw std::invalid_argument(fmt::format("--sweep-e value {}: must be in (0, 1]", e));
    if (p.heating == kinetic::DsmcHeating::kNone)
      throw std::invalid_argument("--sweep-e needs a scene with [heating]");
    prepare_output_directory(dir, "sweep.csv");
    std::string table =
        "e,a2,a2_err,a3,a3_err,T_s,a2_first_sonine,a2_second_sonine,a3_second_sonine\n";
    for (double e : es) {
      p.restitution = e;
      // White noise at e = 1 heats without bound; its scaled state tends to the Maxwellian, the
      // elastic gas's equilibrium, which is run instead (T_s infinite).
      kinetic::DsmcParams run = p;
      if (e == 1) run.heating = kinetic::DsmcHeating::kNone;
      const auto r = kinetic::run_dsmc(run, {e});
      const auto th = kinetic::second_sonine_white_noise(e);
      table += fmt::format("{:.6g},{:.6g},{:.3g},{:.6g},{:.3g},{:.6g},{:.6g},{:.6g},{:.6g}\n", e,
                           r.a2.value, r.a2.error, r.a3.value, r.a3.error,
                           e == 1 ? HUGE_VAL : r.temperature.value,
                           kinetic::a2_first_sonine_white_noise(e), th.a2, th.a3);
      fmt::print(
          "e = {:.4f}: a2 = {:+.5f} +- {:.5f} (2nd Sonine {:+.5f}), a3 = {:+.5f} +- {:.5f} (2nd "
          "Sonine {:+.5f})\n",
          e, r.a2.value, r.a2.error, th.a2, r.a3.value, r.a3.error, th.a3);
    }
    io::write_file_atomically(dir + "/sweep.csv", table);
    validate::make_figure(
        dir, "sonine_vs_e",
        "set datafile separator ','\nset xlabel 'restitution e'\nset ylabel 'Sonine coefficient'\n"
        "set key top left\n"
        "plot 'sweep.csv' u 1:2:3 w yerrorbars pt 7 t 'a_2 DSMC', '' u 1:8 w lp t 'a_2 second "
        "Sonine', "
        "'' u 1:7 w l dt 2 t 'a_2 first Sonine (van Noije-Ernst)', '' u 1:4:5 w yerrorbars pt 5 t "
        "'a_3 DSMC', "
        "'' u 1:9 w lp t 'a_3 second Sonine'");
    fmt::print("-> {}/sweep.csv, sonine_vs_e.png/.svg\n", dir);
    return kOk;
  };
}

}  // namespace granular::app
