#pragma once

// What the process does with the memory a run frees. A Simulation allocates its state, stage
// and workspace vectors when it is built (1.1–1.4 KB per robot: 11–14 MB at 10⁴ robots) and frees
// them when it ends. By default glibc serves blocks above 128 KB with mmap and unmaps them on
// free, and hands a freed heap top back to the kernel, so the next run of that size touches
// every page afresh (on this project's VMs about 2–10 µs a page, a fifth of a 10⁴-robot ring
// run). Smaller runs fit below those thresholds and keep their pages, which made the cost of a
// run look as if it grew faster than the robots (README, "Engine performance", "The heap").
//
// KeepFreedHeap() asks the allocator to keep what it frees for the next run: blocks up to
// kHeapBlockLimit come from the heap, and up to kKeptHeap of freed heap stays with the
// process. The programs call it first thing (`guk`, the benchmarks); the engine never calls it
// itself.
//
// kKeptHeap is a bound per arena, and glibc gives each thread that allocates an arena of its
// own (up to 8 per core): a server whose workers, pool and I/O threads ran large runs could
// keep gigabytes that no run uses (three 10⁵-robot runs left 3.2 GB resident). A HeapInUse is
// held by each run in progress (`guk serve`'s runs); when the last one ends, the freed heap
// goes back to the kernel (malloc_trim), while a run that starts before the last has ended
// still finds its pages. malloc_trim gives back the free pages inside every arena and the main
// arena's top; the free top of a thread's arena (at most 64 MB, glibc's heap size) stays: on
// this machine 104 MB of anonymous memory after three 10⁵-robot runs, 552 MB without the trim.

#include <cstddef>

namespace guk {

inline constexpr std::size_t kHeapBlockLimit = std::size_t{32} << 20;  // glibc's largest allowed
inline constexpr std::size_t kKeptHeap = std::size_t{256} << 20;

// True when the allocator took the policy (glibc); false elsewhere, where it does nothing.
bool KeepFreedHeap();

// Gives the freed heap back to the kernel as far as glibc can (nothing elsewhere).
void ReturnFreedHeap();

// Held while a run may use the heap; the last one to end calls ReturnFreedHeap().
class HeapInUse {
 public:
  HeapInUse();
  ~HeapInUse();
  HeapInUse(const HeapInUse&) = delete;
  HeapInUse& operator=(const HeapInUse&) = delete;

  // How many are held now.
  static std::size_t held();
};

}  // namespace guk
