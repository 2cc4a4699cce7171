#include "plot.hpp"

#include <cstdlib>

#include <fmt/format.h>

#include "atomic_file.hpp"

namespace granular::validate {

bool make_figure(const std::string& dir, const std::string& name, const std::string& body) {
  const std::string script = fmt::format(
      "if (!exists(\"terminal_kind\")) terminal_kind = 'png'\n"
      "if (terminal_kind eq 'png') set terminal pngcairo size 900,600 enhanced font ',11'; set "
      "output '{0}.png'\n"
      "if (terminal_kind eq 'svg') set terminal svg size 900,600 enhanced font ',11'; set output "
      "'{0}.svg'\n"
      "set grid\nset key top right\n{1}\n",
      name, body);
  io::write_file_atomically(dir + "/" + name + ".gp", script);
  if (std::system("command -v gnuplot >/dev/null 2>&1") != 0) return false;
  bool ok = true;
  for (const char* kind : {"png", "svg"}) {
    const std::string cmd = fmt::format(
        "cd '{}' && gnuplot -e \"terminal_kind='{}'\" '{}.gp' >/dev/null 2>&1", dir, kind, name);
    ok = std::system(cmd.c_str()) == 0 && ok;
  }
  return ok;
}

}  // namespace granular::validate
