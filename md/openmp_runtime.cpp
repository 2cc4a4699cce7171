#include "openmp_runtime.hpp"

#include <dlfcn.h>

namespace granular::md {

OpenMpRuntimes loaded_openmp_runtimes() {
  OpenMpRuntimes loaded;
  loaded.libomp = dlsym(RTLD_DEFAULT, "kmp_get_blocktime") != nullptr;
  // RTLD_NOLOAD: a handle only if the library is loaded already; nothing is loaded here.
  if (void* handle = dlopen("libgomp.so.1", RTLD_LAZY | RTLD_NOLOAD)) {
    loaded.libgomp = true;
    dlclose(handle);
  }
  return loaded;
}

std::string openmp_runtime_name() {
  const OpenMpRuntimes loaded = loaded_openmp_runtimes();
  if (loaded.libomp && loaded.libgomp) return "libomp + libgomp";
  if (loaded.libomp) return "libomp";
  if (loaded.libgomp) return "libgomp";
  return "none";
}

}  // namespace granular::md
