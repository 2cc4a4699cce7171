// Which OpenMP runtime this process runs on: the build links LLVM's libomp by default and GCC's
// libgomp with GRANULAR_LLVM_OPENMP=OFF (CMakeLists.txt says why). Benchmarks and summaries
// name it beside their timings: libgomp makes a system call at every barrier (1.1 us here,
// against 0.02 us on libomp).
#pragma once

#include <string>

namespace granular::md {

struct OpenMpRuntimes {
  bool libomp = false;   // LLVM's (its own entry point kmp_get_blocktime resolves)
  bool libgomp = false;  // GCC's libgomp.so.1 is loaded
};

// What the dynamic linker has loaded into this process.
OpenMpRuntimes loaded_openmp_runtimes();

// "libomp", "libgomp", or both joined by " + " (two runtimes in one process: a dependency linked
// the other one back in, and which one runs a region depends on the link order).
std::string openmp_runtime_name();

}  // namespace granular::md
