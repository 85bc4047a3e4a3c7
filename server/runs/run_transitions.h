#pragma once

// The transitions of a run's status (DESIGN §5's statuses): queued until a worker starts it,
// running and paused while it computes, then one of the five ends, which it never leaves.
//   queued           → running | cancelled | interrupted | failed
//   running, paused  → each other | completed | failed | breached | cancelled | interrupted
// ActiveRun::Transition is the only writer of a run's status and refuses any other step as a
// programming error.

#include "server/storage/store.h"

namespace guk::runs {

constexpr bool AllowedTransition(storage::RunStatus from, storage::RunStatus to) {
  using storage::RunStatus;
  switch (from) {
    case RunStatus::kQueued:
      return to == RunStatus::kRunning || to == RunStatus::kCancelled ||
             to == RunStatus::kInterrupted || to == RunStatus::kFailed;
    case RunStatus::kRunning:
    case RunStatus::kPaused:
      return to != RunStatus::kQueued && to != from;
    case RunStatus::kCompleted:
    case RunStatus::kFailed:
    case RunStatus::kBreached:
    case RunStatus::kCancelled:
    case RunStatus::kInterrupted:
      return false;
  }
  return false;
}

}  // namespace guk::runs
