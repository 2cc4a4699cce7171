// Freed memory handed back to the system where a run would otherwise keep it resident.
//
// glibc raises its mmap threshold to the size of each large block freed, up to 32 MiB, so a
// run's arrays (2.8 MB at N = 350000) come from the heap, where the pages of a freed block stay
// resident until something reuses them: the relaxation's engine, each frame's inverse of the
// tags and each list that a build moved had left 12 to 40 bytes a particle of holes on a run's
// peak. return_free_memory (malloc_trim) is called after those frees, which are rare (a build
// moves its list in a tenth of the builds of a fluid still heating or cooling, and never once
// the fluid is steady). Fixing the threshold instead, so that every large block is a mapping of
// its own and goes back at its free, cost 1.8% at N = 32000: every array then starts 16 bytes
// into a page, and the kick's dozen streams met in the same sets of the L1.
#pragma once

#if defined(__GLIBC__)
#include <malloc.h>
#endif

namespace granular::md {

inline void return_free_memory() {
#if defined(__GLIBC__)
  malloc_trim(0);
#endif
}

}  // namespace granular::md
