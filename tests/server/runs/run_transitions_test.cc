// The table of a run's status transitions: a run starts queued, computes running or paused, and
// ends in one of five statuses it never leaves (DESIGN §5).

#include "server/runs/run_transitions.h"

#include <array>

#include <gtest/gtest.h>

namespace guk::runs {
namespace {

using storage::RunStatus;

constexpr std::array kAll = {RunStatus::kQueued,    RunStatus::kRunning,    RunStatus::kPaused,
                             RunStatus::kCompleted, RunStatus::kFailed,     RunStatus::kBreached,
                             RunStatus::kCancelled, RunStatus::kInterrupted};

TEST(RunTransitions, AQueuedRunStartsOrEndsWithoutComputing) {
  for (const RunStatus to : kAll) {
    const bool allowed = to == RunStatus::kRunning || to == RunStatus::kCancelled ||
                         to == RunStatus::kInterrupted || to == RunStatus::kFailed;
    EXPECT_EQ(AllowedTransition(RunStatus::kQueued, to), allowed) << storage::RunStatusName(to);
  }
}

TEST(RunTransitions, AComputingRunPausesResumesOrEndsAnyWayButNeverQueuesAgain) {
  for (const RunStatus from : {RunStatus::kRunning, RunStatus::kPaused}) {
    for (const RunStatus to : kAll) {
      const bool allowed = to != RunStatus::kQueued && to != from;
      EXPECT_EQ(AllowedTransition(from, to), allowed)
          << storage::RunStatusName(from) << " -> " << storage::RunStatusName(to);
    }
  }
}

TEST(RunTransitions, AnEndIsNeverLeft) {
  for (const RunStatus from : kAll) {
    if (!storage::IsFinished(from)) continue;
    for (const RunStatus to : kAll) {
      EXPECT_FALSE(AllowedTransition(from, to))
          << storage::RunStatusName(from) << " -> " << storage::RunStatusName(to);
    }
  }
}

}  // namespace
}  // namespace guk::runs
