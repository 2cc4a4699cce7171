// granular predict [SCENE] [--xi LIST] [--k VALUE | --k-from RUNDIR] [--T0 VALUE] [-o DIR]
// The reduced model dT/dt = m xi^2 - k T^{3/2} for the scene: T(t), T_s, tau, t_s, and sweeps.
#include <chrono>
#include <cmath>
#include <optional>

#include <fmt/format.h>
#include <nlohmann/json.hpp>

#include "atomic_file.hpp"
#include "binary_collision.hpp"
#include "cli_helpers.hpp"
#include "commands.hpp"
#include "cooling_fit.hpp"
#include "cooling_model.hpp"
#include "csv_reader.hpp"
#include "enskog.hpp"
#include "exit_codes.hpp"
#include "temperature_solvers.hpp"

namespace granular::app {
namespace {

struct CoolingConstant {
  double k;
  std::string source;
};

CoolingConstant choose_k(const scene::Scene& s, std::optional<double> k, const std::string& k_from,
                         const std::string& model, double T0) {
  if (k) {
    if (!(std::isfinite(*k) && *k >= 0))
      throw std::invalid_argument(fmt::format("--k = {}: must be a finite number >= 0", *k));
    return {*k, "given with --k"};
  }
  if (!k_from.empty()) {
    const auto thermo = io::read_csv(k_from + "/thermo.csv", {"t", "T"});
    const auto fit = kinetic::fit_cooling_constant(thermo.at("t"), thermo.at("T"));
    return {fit.k,
            fmt::format(
                "fitted to {}/thermo.csv: T^-1/2 linear in t over {} rows, k = {:.5g} +- {:.2g}",
                k_from, fit.points, fit.k, fit.k_error)};
  }
  const double mu = s.mu();
  const double chi = kinetic::chi_carnahan_starling(s.system.volume_fraction);
  if (model == "binary") {
    // k(T) from the exact binary collision varies ~3% per decade of T: evaluate it at T0.
    const double T_ref = T0 > 0 ? T0 : 1.0;
    return {
        mu > 0 ? kinetic::binary_cooling_constant(
                     frictional_pair(s, "give k with --k or --k-from, or take --k-model heuristic"),
                     s.number_density(), chi, T_ref)
               : 0.0,
        fmt::format(
            "exact binary frictional collision, Maxwellian average at T = {:g}, Carnahan-Starling "
            "chi({:g}) = {:.6g} with sigma = R1, n = {:.6g}",
            T_ref, s.system.volume_fraction, chi, s.number_density())};
  }
  return {
      kinetic::heuristic_cooling_constant(mu, s.number_density(), s.potential.R1, chi),
      fmt::format("paper heuristic (mu/3) omega(T0)/sqrt(T0), Enskog omega with sigma = R1 = {:g}, "
                  "chi_CS({:g}) = {:.6g}, n = {:.6g}",
                  s.potential.R1, s.system.volume_fraction, chi, s.number_density())};
}

std::string cell(const std::optional<double>& v) {
  return v ? fmt::format("{:.10g}", *v) : "nan";
}

}  // namespace

Command add_predict_command(CLI::App& cli) {
  auto* cmd = cli.add_subcommand(
      "predict", "Reduced temperature model dT/dt = m xi^2 - k T^{3/2} for a scene");
  struct Options {
    std::string scene, out, xi, k_from, solver = "closed-form", k_model = "binary";
    std::optional<double> k, T0;
    bool diffusion = false;
    double rtol = 1e-10;
    int points = 400;
  };
  auto opt = std::make_shared<Options>();
  cmd->add_option("scene", opt->scene, "scene file (default: the embedded default scene)");
  cmd->add_option("--xi", opt->xi, "noise strengths for a sweep: a,b,c or lo:hi:n (log-spaced)");
  cmd->add_option("--k", opt->k, "cooling constant k (overrides theory)");
  cmd->add_option("--k-from", opt->k_from,
                  "fit k to the free-cooling thermo.csv of this run directory");
  cmd->add_option("--k-model", opt->k_model,
                  "binary (default: the exact binary collision) or heuristic (the paper's)")
      ->check(CLI::IsMember({"binary", "heuristic"}));
  cmd->add_option("--T0", opt->T0, "initial temperature (default: the scene's [init] temperature)");
  cmd->add_option("--solver", opt->solver,
                  "closed-form, cvode-bdf, cvode-adams, odeint-dopri5, odeint-rosenbrock4");
  cmd->add_option("--rtol", opt->rtol, "relative tolerance of the ODE solver");
  cmd->add_option("--points", opt->points, "output times in prediction.csv")
      ->check(CLI::Range(2, 10'000'000));
  cmd->add_flag("--diffusion", opt->diffusion,
                "also D at T_s from the exact binary collision (first Chapman-Enskog "
                "approximation; about a second)");
  cmd->add_option("-o,--output", opt->out, "output directory (default: runs/<scene>-predict)");
  return [opt]() -> int {
    const scene::Scene s = scene_or_default(opt->scene);
    const double T0 = opt->T0.value_or(s.init.temperature);
    const CoolingConstant k = choose_k(s, opt->k, opt->k_from, opt->k_model, T0);
    const double xi = s.heating ? s.heating->xi : 0.0;
    const kinetic::CoolingModel model{xi * xi, k.k};  // m = 1
    kinetic::check_inputs(model, T0);
    if (opt->diffusion && !(xi > 0))
      throw std::invalid_argument(
          fmt::format("--diffusion needs a steady state: [heating] xi = {:g}, must be > 0", xi));
    const auto diffusion_pair =
        opt->diffusion ? std::optional(frictional_pair(s, "leave out --diffusion")) : std::nullopt;
    const auto solver = kinetic::make_temperature_solver(opt->solver, opt->rtol);
    const std::vector<double> xis =
        opt->xi.empty() ? std::vector<double>{} : parse_value_list(opt->xi, "--xi");
    const std::string dir =
        opt->out.empty() ? "runs/" + scene_stem(opt->scene) + "-predict" : opt->out;
    std::vector<double> times;
    for (int i = 0; i < opt->points; ++i) times.push_back(s.run.time * i / (opt->points - 1.0));
    // Solved before the directory is prepared: a solver's failure writes nothing.
    const auto T = solver->solve(model, T0, times);
    prepare_output_directory(dir, "prediction.csv");
    std::string csv = "t,T\n";
    for (std::size_t i = 0; i < T.size(); ++i)
      csv += fmt::format("{:.10g},{:.12g}\n", times[i], T[i]);
    const auto obs = kinetic::observables(model, T0);

    nlohmann::json summary = {{"k", k.k},          {"k_source", k.source},
                              {"a", model.a},      {"xi", xi},
                              {"T0", T0},          {"solver", solver->name()},
                              {"rtol", opt->rtol}, {"T_s", obs.steady_temperature}};
    summary["tau"] = obs.tau ? nlohmann::json(*obs.tau) : nlohmann::json(nullptr);
    summary["t_s"] = obs.crossover ? nlohmann::json(*obs.crossover) : nlohmann::json(nullptr);
    // D in the steady state (the validator's law diffusion_vs_binary: MD meets it within 1% at
    // phi = 0.02 and lies 10% to 17% above it at phi = 0.10).
    std::optional<double> D_s;
    if (diffusion_pair) {
      D_s = kinetic::binary_self_diffusion(*diffusion_pair, s.number_density(),
                                           kinetic::chi_carnahan_starling(s.system.volume_fraction),
                                           obs.steady_temperature);
      summary["D_s"] = *D_s;
    }
    if (!xis.empty()) {
      std::string sweep = "xi,T_s,tau,t_s\n";
      const auto start = std::chrono::steady_clock::now();
      for (double x : xis) {
        const auto o = kinetic::observables({x * x, k.k}, T0);
        sweep += fmt::format("{:.10g},{:.10g},{},{}\n", x, o.steady_temperature, cell(o.tau),
                             cell(o.crossover));
      }
      const double wall =
          std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
      summary["sweep_points"] = xis.size();
      summary["sweep_points_per_second"] = xis.size() / std::max(wall, 1e-9);
      io::write_file_atomically(dir + "/sweep.csv", sweep);
      fmt::print("sweep: {} values of xi in {:.3g} s ({:.3g} points/s) -> {}/sweep.csv\n",
                 xis.size(), wall, xis.size() / std::max(wall, 1e-9), dir);
    }
    io::write_file_atomically(dir + "/prediction.csv", csv);
    io::write_file_atomically(dir + "/summary.json", summary.dump(2) + "\n");
    fmt::print("k    = {:.6g}  ({})\n", k.k, k.source);
    fmt::print("xi   = {:g}, T0 = {:g}, solver {}\n", xi, T0, solver->name());
    if (D_s)
      fmt::print("D_s  = {:.6g}  (exact binary collision at T_s, first Chapman-Enskog)\n", *D_s);
    fmt::print("T_s  = {:.6g}\ntau  = {}\nt_s  = {}\n-> {}/prediction.csv, summary.json\n",
               obs.steady_temperature,
               obs.tau ? fmt::format("{:.6g}", *obs.tau) : "never (T/T0 stays above 0.1)",
               obs.crossover ? fmt::format("{:.6g}", *obs.crossover)
                             : "none (no steady state, or T0 = T_s)",
               dir);
    return kOk;
  };
}

}  // namespace granular::app
