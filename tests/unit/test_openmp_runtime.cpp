// The build runs its OpenMP code on the runtime CMake chose (GRANULAR_LLVM_OPENMP), and on that
// one alone: a dependency that linked libgomp back in would leave two runtimes in the process,
// the regions on whichever the link order put first, and on libgomp each barrier a system call
// (CMakeLists.txt).
#include <gtest/gtest.h>
#include <omp.h>

#include "openmp_runtime.hpp"

namespace granular::md {
namespace {

TEST(OpenMpRuntime, IsTheOneTheBuildChoseAndNoOther) {
  int threads = 0;
#pragma omp parallel num_threads(2)
  {
#pragma omp single
    threads = omp_get_num_threads();
  }
  EXPECT_EQ(threads, 2);  // the runtime runs regions at all
  const OpenMpRuntimes loaded = loaded_openmp_runtimes();
#if GRANULAR_EXPECT_LIBOMP
  EXPECT_TRUE(loaded.libomp);
  EXPECT_FALSE(loaded.libgomp);
  EXPECT_EQ(openmp_runtime_name(), "libomp");
#else
  EXPECT_FALSE(loaded.libomp);
  EXPECT_TRUE(loaded.libgomp);
  EXPECT_EQ(openmp_runtime_name(), "libgomp");
#endif
}

}  // namespace
}  // namespace granular::md
