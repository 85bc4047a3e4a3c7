#pragma once

// The global operator new replaced by one that counts, for tests that prove a path allocates
// nothing. Replacement functions are defined once per program: include this header from exactly
// one source file of a test binary (a second one is a link error).

#include <atomic>
#include <cstdlib>
#include <new>

namespace guk::testing {

inline std::atomic<long> allocations{0};        // by every thread
inline thread_local long allocations_here = 0;  // by the thread that reads it

inline void CountAllocation() {
  allocations.fetch_add(1, std::memory_order_relaxed);
  ++allocations_here;
}

}  // namespace guk::testing

// GCC (12, with ASan's instrumentation) inlines these into gtest's `new TestClass` and then
// takes malloc in the replaced new and free in the replaced delete for a mismatch: they are a
// pair by construction, so that warning is silenced where this header is included.
#if defined(__GNUC__) && !defined(__clang__)
#pragma GCC diagnostic ignored "-Wmismatched-new-delete"
#endif

void* operator new(std::size_t size) {
  guk::testing::CountAllocation();
  if (void* p = std::malloc(size == 0 ? 1 : size)) return p;
  throw std::bad_alloc();
}
void* operator new[](std::size_t size) { return ::operator new(size); }
// The nothrow forms too: left to the runtime they allocate with its own new (ASan's, say) while
// the replaced delete below frees with std::free, an alloc-dealloc mismatch.
void* operator new(std::size_t size, const std::nothrow_t&) noexcept {
  guk::testing::CountAllocation();
  return std::malloc(size == 0 ? 1 : size);
}
void* operator new[](std::size_t size, const std::nothrow_t& tag) noexcept {
  return ::operator new(size, tag);
}
void operator delete(void* p) noexcept { std::free(p); }
void operator delete(void* p, std::size_t) noexcept { std::free(p); }
void operator delete[](void* p) noexcept { std::free(p); }
void operator delete[](void* p, std::size_t) noexcept { std::free(p); }
void operator delete(void* p, const std::nothrow_t&) noexcept { std::free(p); }
void operator delete[](void* p, const std::nothrow_t&) noexcept { std::free(p); }
