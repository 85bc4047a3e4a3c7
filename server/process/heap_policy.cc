#include "server/process/heap_policy.h"

#include <atomic>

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

void ReturnFreedHeap() {
#if defined(__GLIBC__)
  malloc_trim(0);
#endif
}

namespace {

std::atomic<std::size_t> heap_users{0};

}  // namespace

HeapInUse::HeapInUse() { heap_users.fetch_add(1); }

HeapInUse::~HeapInUse() {
  if (heap_users.fetch_sub(1) == 1) ReturnFreedHeap();
}

std::size_t HeapInUse::held() { return heap_users.load(); }

}  // namespace guk
