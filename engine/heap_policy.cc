#include "engine/heap_policy.h"

#if defined(__GLIBC__)
#include <malloc.h>
#endif

namespace guk {

bool KeepFreedHeap() {
#if defined(__GLIBC__)
  // Setting either turns off glibc's own adjustment of both, which raises them only once a
  // block of that size has been freed.
  return mallopt(M_MMAP_THRESHOLD, static_cast<int>(kHeapBlockLimit)) == 1 &&
         mallopt(M_TRIM_THRESHOLD, static_cast<int>(kKeptHeap)) == 1;
#else
  return false;
#endif
}

}  // namespace guk
