// granular campaign FILE [-o DIR] [--jobs N] [--update-golden]: expand scenes x xi x seeds into
// runs, run them as parallel processes (skipping complete ones), validate, and compare the
// deterministic early rows of each run with golden files.
#include <algorithm>
#include <atomic>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <thread>

#include <fmt/format.h>
#include <fmt/ranges.h>
#include <toml++/toml.h>
#include <unistd.h>

#include "atomic_file.hpp"
#include "child_process.hpp"
#include "cli_helpers.hpp"
#include "commands.hpp"
#include "csv_reader.hpp"
#include "exit_codes.hpp"
#include "run_directory.hpp"
#include "stop_signal.hpp"
#include "toml_reader.hpp"
#include "validate_runs.hpp"

namespace granular::app {
namespace {

namespace fs = std::filesystem;

struct PlannedRun {
  std::string name;
  scene::Scene scene;
};

struct Campaign {
  std::string name;
  std::vector<PlannedRun> runs;
  int threads_per_run = 1;
  bool dsmc = true;
  std::string golden_dir;  // absolute; empty: no golden comparison
  double golden_until = 1.0;
  double golden_rtol = 1e-6;
};

std::vector<double> real_list(scene::TableReader& r, const toml::table& t, const std::string& key) {
  std::vector<double> out;
  const toml::node* node = t.get(key);
  if (!node) return out;
  const toml::array* a = node->as_array();
  if (!a) r.fail(key, "must be a list of numbers");
  for (const auto& v : *a) {
    auto x = v.value<double>();
    if (!x || !std::isfinite(*x)) r.fail(key, "must be a list of finite numbers");
    out.push_back(*x);
  }
  return out;
}

Campaign load_campaign(const std::string& path) {
  const std::string text = io::read_file(path);
  toml::table root;
  try {
    root = toml::parse(text, std::string_view(path));
  } catch (const toml::parse_error& e) {
    throw scene::SceneError(
        fmt::format("{}:{}: not valid TOML: {}", path, e.source().begin.line, e.description()));
  }
  const fs::path base = fs::absolute(path).parent_path();
  scene::TableReader top(root, "", path);
  Campaign c;
  if (top.integer("version", scene::Range{}).value_or(0) != 1) top.fail("version", "must be 1");
  c.name = top.string("name").value_or(fs::path(path).stem().string());
  c.threads_per_run = static_cast<int>(top.integer("threads_per_run", scene::at_least(1), 1));
  for (const auto& [k, v] : root) {
    const std::string key(k.str());
    if (key != "version" && key != "name" && key != "threads_per_run" && key != "runs" &&
        key != "validate" && key != "golden")
      top.fail(
          key,
          "unknown key; valid: version, name, threads_per_run, [[runs]], [validate], [golden]");
  }
  const toml::node* runs = root.get("runs");
  if (!runs || !runs->is_array_of_tables())
    top.fail("runs", "is required: [[runs]] tables with scene, seeds and optional xi");
  for (const auto& node : *runs->as_array()) {
    const toml::table& t = *node.as_table();
    scene::TableReader r(t, "runs", path);
    const auto scene_path = r.string("scene");
    if (!scene_path) r.fail("scene", "is required: a scene file relative to the campaign file");
    const scene::Scene base_scene = scene::load_scene((base / *scene_path).string());
    std::vector<double> seeds = real_list(r, t, "seeds"), xis = real_list(r, t, "xi");
    if (seeds.empty()) seeds.push_back(static_cast<double>(base_scene.system.seed));
    if (!xis.empty() && !base_scene.heating) r.fail("xi", "needs a scene with [heating]");
    if (xis.empty()) xis.push_back(base_scene.heating ? base_scene.heating->xi : -1);
    std::vector<std::string> known = {"scene", "seeds", "xi"};
    for (const auto& [k, v] : t)
      if (std::find(known.begin(), known.end(), std::string(k.str())) == known.end())
        r.fail(std::string(k.str()), "unknown key in [[runs]]; valid: scene, seeds, xi");
    for (double xi : xis)
      for (double seed : seeds) {
        PlannedRun p{
            fmt::format("{}{}_s{}", fs::path(*scene_path).stem().string(),
                        xi >= 0 ? fmt::format("_xi{:g}", xi) : "", static_cast<long>(seed)),
            base_scene};
        p.scene.system.seed = static_cast<std::uint64_t>(seed);
        if (xi >= 0) p.scene.heating->xi = xi;
        c.runs.push_back(p);
      }
  }
  if (const toml::table* v = top.table("validate")) {
    scene::TableReader r(*v, "validate", path);
    c.dsmc = r.boolean("dsmc").value_or(true);
    r.reject_unknown_keys();
  }
  if (const toml::table* g = top.table("golden")) {
    scene::TableReader r(*g, "golden", path);
    const auto dir = r.string("dir");
    if (!dir) r.fail("dir", "is required: the golden directory relative to the campaign file");
    c.golden_dir = (base / *dir).lexically_normal().string();
    c.golden_until = r.real("compare_until", scene::positive(), c.golden_until);
    c.golden_rtol = r.real("rtol", scene::positive(), c.golden_rtol);
    r.reject_unknown_keys();
  }
  return c;
}

// The thermo rows with t <= until, as text: deterministic for frozen seeds on one build.
// W_friction only where the scene kept it ([observe] thermo_friction_work).
std::string golden_rows(const std::string& thermo, double until) {
  const auto cols = io::read_csv(thermo, {"t", "T", "E_kin", "E_pot", "W_heating"});
  std::vector<std::string> names = {"t", "T", "E_kin", "E_pot", "W_friction", "W_heating"};
  std::erase_if(names, [&](const std::string& n) { return !cols.contains(n); });
  std::string out = fmt::format("{}\n", fmt::join(names, ","));
  for (std::size_t i = 0; i < cols.at("t").size() && cols.at("t")[i] <= until + 1e-12; ++i) {
    std::vector<std::string> row;
    for (const std::string& n : names) row.push_back(fmt::format("{:.12g}", cols.at(n)[i]));
    out += fmt::format("{}\n", fmt::join(row, ","));
  }
  return out;
}

int compare_golden(const Campaign& c, const std::string& dir, bool update) {
  if (c.golden_dir.empty()) return 0;
  int mismatches = 0;
  for (const PlannedRun& p : c.runs) {
    const std::string rows = golden_rows(dir + "/" + p.name + "/thermo.csv", c.golden_until);
    const std::string golden = c.golden_dir + "/" + p.name + ".csv";
    if (update) {
      fs::create_directories(c.golden_dir);
      io::write_file_atomically(golden, rows);
      continue;
    }
    if (!fs::exists(golden)) {
      fmt::print("golden: {} is missing (regenerate with --update-golden)\n", golden);
      ++mismatches;
      continue;
    }
    const std::string tmp = dir + "/" + p.name + "/golden_rows.csv";
    io::write_file_atomically(tmp, rows);
    const auto now = io::read_csv(tmp), then = io::read_csv(golden);
    double worst = 0;
    for (const auto& [name, values] : then) {
      if (!now.contains(name)) {  // e.g. W_friction, left out by thermo_friction_work = false
        fmt::print("golden: {} has no column {} of the golden rows\n", p.name, name);
        worst = INFINITY;
        continue;
      }
      const auto& mine = now.at(name);
      if (mine.size() != values.size()) worst = INFINITY;
      for (std::size_t i = 0; i < std::min(mine.size(), values.size()); ++i)
        worst = std::max(worst, std::abs(mine[i] - values[i]) / (std::abs(values[i]) + 1e-12));
    }
    if (worst > c.golden_rtol) {
      fmt::print("golden: {} differs by {:.3g} (relative; allowed {:.1g})\n", p.name, worst,
                 c.golden_rtol);
      ++mismatches;
    }
  }
  fmt::print("golden: {} run(s) {}\n", c.runs.size(),
             update       ? "written"
             : mismatches ? "MISMATCH"
                          : "match");
  return mismatches;
}

}  // namespace

Command add_campaign_command(CLI::App& cli) {
  auto* cmd = cli.add_subcommand(
      "campaign", "Run a campaign of scenes x xi x seeds in parallel, then validate");
  struct Options {
    std::string file, out;
    int jobs = 2;
    bool update_golden = false;
  };
  auto opt = std::make_shared<Options>();
  cmd->add_option("file", opt->file, "campaign file (TOML)")->required();
  cmd->add_option("-o,--output", opt->out, "campaign directory (default: runs/<campaign name>)");
  cmd->add_option("--jobs", opt->jobs, "runs in parallel (processes)")->check(CLI::Range(1, 256));
  cmd->add_flag("--update-golden", opt->update_golden,
                "rewrite the golden files from this campaign's runs");
  return [opt]() -> int {
    const Campaign c = load_campaign(opt->file);
    const std::string dir = opt->out.empty() ? "runs/" + c.name : opt->out;
    fs::create_directories(dir);
    const md::DirectoryLock lock(dir);  // a second campaign here would run every run twice
    std::vector<std::string> pending;
    for (const PlannedRun& p : c.runs) {
      const std::string run_dir = dir + "/" + p.name;
      const std::string text = scene::to_toml(p.scene);
      if (md::prepare_run_directory(run_dir, text) == md::RunDirectoryState::kComplete) continue;
      io::write_file_atomically(dir + "/" + p.name + ".toml", text);
      pending.push_back(p.name);
    }
    fmt::print("campaign {}: {} runs, {} to do, {} in parallel\n", c.name, c.runs.size(),
               pending.size(), opt->jobs);
    std::fflush(stdout);
    std::atomic<std::size_t> next{0};
    std::atomic<int> failures{0}, stopped{0};
    // A stop (Ctrl-C, or SIGTERM to the campaign) is passed on to the runs, which checkpoint and
    // exit 130; no run starts after it, and the same command later resumes them.
    const std::atomic<bool>& stop = stop_on_signals();
    const std::string self = fmt::format("/proc/{}/exe", getpid());
    const std::string threads = std::to_string(c.threads_per_run);
    std::vector<std::thread> workers;
    for (int w = 0; w < opt->jobs; ++w)
      workers.emplace_back([&] {
        for (std::size_t k; !stop.load() && (k = next++) < pending.size();) {
          const std::string& name = pending[k];
          const std::string run_dir = dir + "/" + name;
          const bool resume = fs::exists(run_dir + "/checkpoint.bin");
          const std::vector<std::string> argv =
              resume
                  ? std::vector<std::string>{self, "run", "--resume", run_dir, "--threads", threads}
                  : std::vector<std::string>{self,        "run",  run_dir + ".toml", "-o", run_dir,
                                             "--threads", threads};
          const ChildExit exit = run_child(argv, run_dir + ".log", stop);
          if (exit.exited && exit.code == kOk) {
            fmt::print("  {} done\n", name);
          } else if (exit.exited && exit.code == kInterrupted) {
            fmt::print("  {} stopped (checkpoint written)\n", name);
            ++stopped;
          } else {
            fmt::print("  {} FAILED, {} (see {}.log)\n", name, exit.describe(), run_dir);
            ++failures;
          }
          std::fflush(stdout);  // a campaign's log file shows each run as it ends, not at exit
        }
      });
    for (auto& t : workers) t.join();
    if (failures > 0) return kNumerical;
    if (stop.load() || stopped > 0) {
      fmt::print(stderr,
                 "granular: campaign stopped ({} runs checkpointed); the same command resumes "
                 "it\n",
                 stopped.load());
      return kInterrupted;
    }
    stop_on_signals_no_more();  // the runs are done: Ctrl-C during the validation ends it at once
    std::vector<std::string> dirs;
    for (const PlannedRun& p : c.runs) dirs.push_back(dir + "/" + p.name);
    const int golden = compare_golden(c, dir, opt->update_golden);
    validate::LawOptions options;
    options.run_dsmc = c.dsmc;
    const int verdict = validate_runs(dirs, dir + "/report", options);
    return golden > 0 ? kValidationFailed : verdict;
  };
}

}  // namespace granular::app
