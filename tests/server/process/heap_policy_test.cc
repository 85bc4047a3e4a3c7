// server/process/heap_policy.h: with the policy, a second run of a 10⁴-robot ring in the process
// gets its memory from the pages the first run freed, where glibc's defaults unmap them and the
// second run faults all of its 14 MB in again. A minor fault is the kernel giving the process
// a page it did not have (getrusage counts them).

#include "server/process/heap_policy.h"

#include <malloc.h>
#include <sys/resource.h>

#include <gtest/gtest.h>

#include "engine/scenario/scenario_json.h"
#include "engine/simulation.h"
#include "tests/support/ring_scenario.h"

// ASan (gcc says so with __SANITIZE_ADDRESS__, clang through __has_feature) brings its own
// allocator, which does not take glibc's thresholds.
#if defined(__SANITIZE_ADDRESS__)
#define GUK_OWN_ALLOCATOR 1
#elif defined(__has_feature)
#if __has_feature(address_sanitizer)
#define GUK_OWN_ALLOCATOR 1
#endif
#endif

namespace guk {
namespace {

long MinorFaults() {
  rusage usage{};
  getrusage(RUSAGE_SELF, &usage);
  return usage.ru_minflt;
}

long FaultsOfARun(const Scenario& scenario) {
  const long before = MinorFaults();
  {
    Simulation simulation(scenario);
    while (!simulation.done()) simulation.Advance();
    EXPECT_EQ(simulation.status(), RunStatus::kCompleted);
  }
  return MinorFaults() - before;
}

TEST(HeapPolicy, ASecondRunOfTheSameSizeReusesThePagesTheFirstFreed) {
#if defined(GUK_OWN_ALLOCATOR)
  GTEST_SKIP() << "the sanitizer's allocator does not take glibc's thresholds";
#endif
  ASSERT_TRUE(KeepFreedHeap());
  const ParseResult parsed =
      ParseScenario(test_support::RingScenario(9999, test_support::OneMetreSpacing(10000)));
  ASSERT_TRUE(parsed.scenario);
  // What earlier tests in this process freed goes back to the kernel, so the first run has to
  // fault its pages in whatever ran before it.
  malloc_trim(0);
  const long first = FaultsOfARun(*parsed.scenario);
  const long second = FaultsOfARun(*parsed.scenario);
  // About 3 500 pages of 4 KB the first time; with glibc's defaults the second run took as
  // many again.
  EXPECT_GT(first, 2000);
  EXPECT_LT(second, first / 10) << "first run " << first << " faults, second " << second;
}

}  // namespace
}  // namespace guk
