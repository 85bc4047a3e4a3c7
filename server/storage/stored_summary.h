#pragma once

// A run's summary as the runs table stores it and as the API serves it. The stored summary has
// no "status": the runs.status column is the run's one status (written by
// ActiveRun::Transition alone). The served summary (GET /api/runs/ID, the WebSocket `end`) is
// the stored one with that status, so its bytes are the engine's SummaryJson.

#include <string>

#include <nlohmann/json.hpp>

#include "engine/run_status.h"

namespace guk::storage {

// The text the runs table stores: `summary` without its "status".
inline std::string StoredSummary(nlohmann::json summary) {
  if (summary.is_object()) summary.erase("status");
  return summary.dump();
}

// What a client sees: the stored summary (an object, or null when there is none) with the
// run's status.
inline nlohmann::json ServedSummary(nlohmann::json stored, RunStatus status) {
  if (stored.is_object()) stored["status"] = RunStatusName(status);
  return stored;
}

}  // namespace guk::storage
