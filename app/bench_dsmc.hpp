// granular bench dsmc (bench_dsmc.cpp): the a2 error bar against wall time, the step's bias in
// both readouts and the cost by heating; tables and figures into `dir`.
#pragma once

#include <string>

namespace granular::app {

int bench_dsmc(const std::string& dir);

}  // namespace granular::app
