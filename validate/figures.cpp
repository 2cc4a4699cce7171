// The paper's figures from the ensembles: data files beside gnuplot scripts.
#include <cmath>
#include <map>
#include <optional>

#include <fmt/format.h>

#include "atomic_file.hpp"
#include "cooling_model.hpp"
#include "fits.hpp"
#include "plot.hpp"
#include "report.hpp"

namespace granular::validate {
namespace {

std::string quoted_list(const std::vector<std::string>& files) {
  std::string s;
  for (const auto& f : files) s += (s.empty() ? "" : " ") + f;
  return s;
}

}  // namespace

void write_figures(const std::string& dir, const std::vector<Ensemble>& ensembles,
                   const std::vector<LawResult>& laws) {
  // Fig. 1/2: T/T0 against t/tau (log-log), one file per ensemble, tau where T/T0 first hits 0.1
  // (or, if never, the run's end), with the ODE curve of the fitted k where the report has it.
  std::vector<std::string> cooling_files;
  const auto references = cooling_references(ensembles);
  for (std::size_t k = 0; k < ensembles.size(); ++k) {
    const Ensemble& e = ensembles[k];
    std::vector<const std::vector<double>*> curves;
    for (const RunData* r : e.runs) curves.push_back(&r->thermo.at("T"));
    const auto T = average_curves(curves);
    const auto& t = e.runs.front()->thermo.at("t");
    // tau of the free-cooling run at the same state (the paper's scaling), else the run's end.
    const auto ref = references.find(state_key(e));
    const double tau = ref != references.end() && ref->second.tau > 0 ? ref->second.tau : t.back();
    std::string csv = fmt::format("t_over_tau,{},ODE\n", e.label);
    std::optional<kinetic::ClosedForm> ode;
    if (ref != references.end())
      ode.emplace(kinetic::CoolingModel{e.xi() * e.xi(), ref->second.k}, T[0]);
    for (std::size_t i = 1; i < T.size(); ++i)
      csv += fmt::format("{:.6g},{:.6g},{}\n", t[i] / tau, T[i] / T[0],
                         ode ? fmt::format("{:.6g}", ode->temperature(t[i]) / T[0]) : "nan");
    const std::string file = fmt::format("fig1_cooling_{}.csv", k);
    io::write_file_atomically(dir + "/" + file, csv);
    cooling_files.push_back(file);
  }
  make_figure(
      dir, "fig1_cooling",
      fmt::format("set datafile separator ','\nset logscale xy\nset xlabel 't / tau (tau: T/T_0 = "
                  "0.1 in free cooling)'\n"
                  "set ylabel 'T / T_0'\nfiles = \"{}\"\nset key bottom left\n"
                  "plot for [i=1:words(files)] word(files, i) u 1:2 w l lw 2 lc i t columnhead(2), "
                  "for [i=1:words(files)] word(files, i) u 1:3 w l dt 2 lc i notitle",
                  quoted_list(cooling_files)));

  // Fig. 3/4/8: T_s, t_s and D against xi from the steady states.
  std::string steady = "phi,xi,T_s,T_s_err,t_s,D,D_err,a2,a2_err,a3,a3_err,a4,a4_err\n";
  std::string phis;                                   // one series per volume fraction
  double anchor_xi = 0, anchor_T = 0, anchor_ts = 0;  // the guides' anchor: the first point
  for (const Ensemble& e : ensembles) {
    if (!e.heated() || e.xi() <= 0) continue;
    const SteadyState s = steady_state(e);
    const std::string phi = fmt::format("{:g}", e.phi());
    if ((" " + phis + " ").find(" " + phi + " ") == std::string::npos)
      phis += (phis.empty() ? "" : " ") + phi;
    if (anchor_xi == 0) anchor_xi = e.xi(), anchor_T = s.T, anchor_ts = s.t_s;
    steady += fmt::format(
        "{:g},{:g},{:.6g},{:.3g},{:.6g},{:.6g},{:.3g},{:.5g},{:.3g},{:.5g},{:.3g},{:.5g},{:.3g}\n",
        e.phi(), e.xi(), s.T, s.T_error, s.t_s, s.D, s.D_error, s.a2, s.a2_error, s.a3, s.a3_error,
        s.a4, s.a4_error);
  }
  io::write_file_atomically(dir + "/steady_states.csv", steady);
  make_figure(
      dir, "fig3_steady_temperature",
      fmt::format("set datafile separator ','\nset logscale xy\nset xlabel 'noise strength xi'\n"
                  "set ylabel 'steady temperature T_s'\nset key top left\nphis = \"{}\"\n"
                  "plot for [p in phis] 'steady_states.csv' u (abs($1-p)<1e-9?$2:1/0):3:4 w "
                  "yerrorbars pt 7 "
                  "t 'MD, phi = '.p, '' u 2:({:g}*($2/{:g})**(4./3.)) w l dt 2 lc rgb 'black' t "
                  "'slope 4/3'",
                  phis, anchor_T, anchor_xi));
  make_figure(
      dir, "fig4_crossover",
      fmt::format(
          "set datafile separator ','\nset logscale xy\nset xlabel 'noise strength xi'\n"
          "set ylabel 'crossover time t_s (beta = 0.01)'\nphis = \"{}\"\n"
          "plot for [p in phis] 'steady_states.csv' u (abs($1-p)<1e-9 && $5>0?$2:1/0):5 w p pt 7 "
          "t 'MD, phi = '.p, '' u 2:({:g}*($2/{:g})**(-2./3.)) w l dt 2 lc rgb 'black' t 'slope "
          "-2/3'",
          phis, anchor_ts > 0 ? anchor_ts : 1.0, anchor_xi));

  // Fig. 5: steady VDFs against Maxwell-Boltzmann, lin-log; Fig. 6: a2, a3, a4 against t;
  // Fig. 7: tagged trajectories; Fig. 8: MSD against t.
  std::vector<std::string> vdf_files, sonine_files, msd_files, tagged_files;
  for (std::size_t k = 0; k < ensembles.size(); ++k) {
    const RunData* r = ensembles[k].runs.front();
    auto copy = [&](const io::Columns& c, const std::vector<std::string>& names,
                    const std::string& file, std::vector<std::string>& list) {
      if (c.empty()) return;
      std::string csv;
      for (std::size_t n = 0; n < names.size(); ++n) csv += (n ? "," : "") + names[n];
      csv += "\n";
      for (std::size_t i = 0; i < c.at(names[0]).size(); ++i) {
        for (std::size_t n = 0; n < names.size(); ++n)
          csv += fmt::format("{}{:.6g}", n ? "," : "", c.at(names[n])[i]);
        csv += "\n";
      }
      io::write_file_atomically(dir + "/" + file, csv);
      list.push_back(file);
    };
    copy(r->vdf, {"c", "f", "f_MB"}, fmt::format("fig5_vdf_{}.csv", k), vdf_files);
    copy(r->sonine, {"t", "a2", "a3", "a4"}, fmt::format("fig6_sonine_{}.csv", k), sonine_files);
    copy(r->msd, {"t", "msd"}, fmt::format("fig8_msd_{}.csv", k), msd_files);
  }
  if (!vdf_files.empty())
    make_figure(
        dir, "fig5_vdf",
        fmt::format(
            "set datafile separator ','\nset logscale y\nset xlabel 'c_x = v_x / "
            "(2T)^{{1/2}}'\nset ylabel 'f(c_x)'\n"
            "files = \"{}\"\nplot for [f in files] f u 1:($2>0?$2:1/0) w p pt 7 ps 0.6 t f, "
            "word(files,1) u 1:3 w l lw 2 lc rgb 'black' t 'Maxwell-Boltzmann'",
            quoted_list(vdf_files)));
  if (!sonine_files.empty())
    make_figure(dir, "fig6_sonine",
                fmt::format("set datafile separator ','\nset xlabel 't'\nset ylabel 'Sonine "
                            "coefficients'\nfiles = \"{}\"\n"
                            "plot for [f in files] f u 1:2 w l t 'a_2 '.f, for [f in files] f u "
                            "1:3 w l t 'a_3 '.f, "
                            "for [f in files] f u 1:4 w l t 'a_4 '.f",
                            quoted_list(sonine_files)));
  if (!msd_files.empty())
    make_figure(dir, "fig8_msd",
                fmt::format("set datafile separator ','\nset logscale xy\nset xlabel 't'\nset "
                            "ylabel '<|r(t) - r(0)|^2>'\n"
                            "files = \"{}\"\nset key top left\nplot for [f in files] f u "
                            "1:($2>0?$2:1/0) w l lw 2 t f",
                            quoted_list(msd_files)));
  for (std::size_t k = 0; k < ensembles.size(); ++k) {
    const std::string src = ensembles[k].runs.front()->path + "/tagged.csv";
    try {
      const std::string text = io::read_file(src);
      const std::string file = fmt::format("fig7_tagged_{}.csv", k);
      io::write_file_atomically(dir + "/" + file, text);
      tagged_files.push_back(file);
    } catch (const io::IoError&) {
    }
  }
  if (!tagged_files.empty())
    make_figure(
        dir, "fig7_tagged",
        fmt::format(
            "set datafile separator ','\nset xlabel 'x'\nset ylabel 'y'\nset size ratio -1\n"
            "plot for [k=0:4] '{}' u ($2==k?$3:1/0):4 w l t sprintf('tag %d', k)",
            tagged_files.front()));
  (void)laws;
}

}  // namespace granular::validate
