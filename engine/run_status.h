#pragma once

// A run's status (DESIGN §5), one enum for the simulation and the stored run. A simulation is
// kRunning until it ends kCompleted, kFailed or kBreached; the server adds the states around
// it: kQueued before it starts, kPaused while a user pauses a live run, kCancelled by a user and
// kInterrupted by a server that stopped. Header-only, so the storage library uses it without
// linking the engine. The names are the stored and the API's words, in the enum's order.

#include <array>
#include <cstddef>
#include <optional>
#include <string_view>

namespace guk {

enum class RunStatus {
  kQueued,
  kRunning,
  kPaused,
  kCompleted,
  kFailed,
  kBreached,
  kCancelled,
  kInterrupted
};

inline constexpr std::array<std::string_view, 8> kRunStatusNames = {
    "queued", "running", "paused", "completed", "failed", "breached", "cancelled", "interrupted"};

constexpr std::string_view RunStatusName(RunStatus status) {  // "queued", ...
  return kRunStatusNames[static_cast<std::size_t>(status)];
}

constexpr std::optional<RunStatus> ParseRunStatus(std::string_view name) {
  for (std::size_t k = 0; k < kRunStatusNames.size(); ++k) {
    if (kRunStatusNames[k] == name) return static_cast<RunStatus>(k);
  }
  return std::nullopt;
}

// completed, failed, breached, cancelled, interrupted: the run will not change any more.
constexpr bool IsFinished(RunStatus status) {
  return status != RunStatus::kQueued && status != RunStatus::kRunning &&
         status != RunStatus::kPaused;
}

}  // namespace guk
