#pragma once

// The engine's status of a simulation as the status stored for its run: one function, so the
// two enums meet here and nowhere else (no round trip through their names).

#include "engine/metrics.h"
#include "server/storage/store.h"

namespace guk::runs {

constexpr storage::RunStatus StoredStatus(RunStatus engine) {
  switch (engine) {
    case RunStatus::kRunning:
      return storage::RunStatus::kRunning;
    case RunStatus::kCompleted:
      return storage::RunStatus::kCompleted;
    case RunStatus::kFailed:
      return storage::RunStatus::kFailed;
    case RunStatus::kBreached:
      return storage::RunStatus::kBreached;
  }
  return storage::RunStatus::kFailed;
}

}  // namespace guk::runs
