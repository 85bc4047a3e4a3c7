// libFuzzer: arbitrary bytes as one text message a viewer sends on a run's WebSocket, read by
// the code the session reads it with (runs::ParseCommandText: JSON with the server's default
// depth limit, then the command), and what follows for a command it takes. Refused, the error
// must name a code and say what was wrong, and be sent as the session sends it. Taken, the
// command must hold what its parser promises (a speed in [0.001, 1000], finite gains > 0, a set
// that changes something), apply to a run's controls and show as the client sees them, and the
// event it is stored as (its name, and its params written as JSON text) read back the way a
// replay reads it must be the same command: otherwise a replay would not be exact. No input may
// crash, leak or hit undefined behaviour.

#include <cmath>
#include <cstddef>
#include <cstdint>
#include <string>
#include <string_view>
#include <variant>

#include <nlohmann/json.hpp>

#include "engine/region_geometry.h"
#include "engine/scenario/json_text.h"
#include "server/runs/run_command.h"

namespace {

using guk::runs::CommandError;
using guk::runs::CommandKind;
using guk::runs::RunCommand;
using nlohmann::json;

constexpr int kMaxJsonDepth = 64;  // ServeOptions' default

void Require(bool fact) {
  if (!fact) __builtin_trap();
}

bool Gain(const std::optional<double>& gain) {
  return !gain || (std::isfinite(*gain) && *gain > 0);
}

bool SameCommand(const RunCommand& a, const RunCommand& b) {
  return a.kind == b.kind && a.speed == b.speed && a.alpha == b.alpha && a.beta == b.beta &&
         a.gamma1 == b.gamma1 && a.gamma2 == b.gamma2 && a.region == b.region &&
         a.params == b.params;
}

// The controls of a running run with a region: Fig. 6's boxes and gains.
guk::Controls RunControls() {
  guk::Controls controls;
  controls.gains = {4, 0.5, 1, 1};
  guk::RegionConfig region;
  region.outer = {-10, 50, -15, 15};
  region.inner = {-9.5, 49.5, -14.5, 14.5};
  controls.region = region;
  return controls;
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const std::string_view text(reinterpret_cast<const char*>(data), size);
  const auto parsed = guk::runs::ParseCommandText(text, kMaxJsonDepth);
  if (const auto* error = std::get_if<CommandError>(&parsed)) {
    Require(!error->code.empty() && !error->message.empty());
    Require(error->path.empty() || error->path.front() == '/');
    // The session's error message: text from the client may be in it, not always UTF-8.
    const std::string sent = json{
        {"type", "error"},
        {"code", error->code},
        {"message", error->message},
        {"path", error->path}}.dump(-1, ' ', false, json::error_handler_t::replace);
    Require(!sent.empty());
    return 0;
  }
  const RunCommand& command = std::get<RunCommand>(parsed);
  Require(command.params.is_object() && !command.params.contains("cmd"));
  if (command.kind == CommandKind::kSpeed) {
    Require(command.speed >= guk::runs::kMinSpeed && command.speed <= guk::runs::kMaxSpeed);
  }
  Require(Gain(command.alpha) && Gain(command.beta) && Gain(command.gamma1) &&
          Gain(command.gamma2));
  if (command.kind == CommandKind::kSet) {
    Require(command.alpha || command.beta || command.gamma1 || command.gamma2 || command.region);
    const guk::Controls after = guk::runs::ApplySet(RunControls(), command);
    Require(!guk::runs::ControlsJson(after).dump().empty());
    if (after.region) {
      // Where the robots are is checked when the set applies: two robots, one of them at the
      // origin, the other far outside any box.
      const double q[6] = {0, 0, 0, 1e300, -1e300, 0};
      (void)guk::RegionMisfit(*after.region, q, 2);
    }
  }
  // Stored as an event (its name, its params as JSON text) and read back as a replay reads it
  // (api_runs.cc): the same command.
  const std::string stored = command.params.dump();
  json event = json::parse(stored, nullptr, false);
  Require(event.is_object());
  event["cmd"] = guk::runs::CommandName(command.kind);
  const auto replayed = guk::runs::ParseCommand(event);
  Require(std::holds_alternative<RunCommand>(replayed));
  Require(SameCommand(command, std::get<RunCommand>(replayed)));
  return 0;
}
