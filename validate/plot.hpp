// Figures through gnuplot (Debian gnuplot-nox): a script is written next to the data and run
// once per terminal, giving NAME.png and NAME.svg. Plotting is optional: without gnuplot the
// script stays, so the figure can be made elsewhere, and nothing fails.
#pragma once

#include <string>

namespace granular::validate {

// `body` holds the gnuplot commands after the terminal and output lines (set xlabel ..., plot ...),
// with data paths relative to `dir`. Returns true if both images were made.
bool make_figure(const std::string& dir, const std::string& name, const std::string& body);

}  // namespace granular::validate
