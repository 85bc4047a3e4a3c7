#pragma once

// The commands a client sends to a live run, over the WebSocket or POST /api/runs/ID/control
// (DESIGN §4): {"cmd": "pause"|"resume"|"step"|"stop"}, {"cmd": "speed", "value": 2} and
// {"cmd": "set", "alpha", "beta", "gamma1", "gamma2", "region": {"outer", "inner", "enforce"}}
// (any subset of the set keys, at least one). The keys after cmd may also come wrapped as
// {"cmd": …, "params": {…}}, the shape of a stored event.

#include <memory>
#include <optional>
#include <string>
#include <string_view>
#include <variant>

#include <nlohmann/json.hpp>

#include "engine/frame.h"
#include "engine/model.h"
#include "engine/scenario_config.h"

namespace guk::runs {

enum class CommandKind { kPause, kResume, kStep, kSpeed, kSet, kStop };
const char* CommandName(CommandKind kind);

inline constexpr double kMaxSpeed = 1000;  // × real time
// Below this a pace deadline is further away than the clock can count (1e-320 overflowed a
// duration_cast); a thousandth of real time is slow enough for anyone.
inline constexpr double kMinSpeed = 1e-3;
// "must be a number in [0.001, 1000] (× real time)", for the error messages.
std::string SpeedRange();

struct RunCommand {
  CommandKind kind = CommandKind::kPause;
  double speed = 1;  // kSpeed: [kMinSpeed, kMaxSpeed]
  std::optional<double> alpha, beta, gamma1, gamma2;
  std::optional<RegionConfig> region;
  nlohmann::json params = nlohmann::json::object();  // the event's params: the command minus cmd
};

// What was wrong with a command, with the JSON pointer into it.
struct CommandError {
  std::string code;  // "invalid_command"
  std::string message;
  std::string path;
};

std::variant<RunCommand, CommandError> ParseCommand(const nlohmann::json& command);

// A command as a viewer sends it over the WebSocket, as text: JSON no deeper than
// max_json_depth (else "invalid_json" with the line and column), then ParseCommand.
std::variant<RunCommand, CommandError> ParseCommandText(std::string_view text, int max_json_depth);

// The controls after a `set`.
Controls ApplySet(Controls controls, const RunCommand& set);

// The controls a run has now, as a client shows them: {"alpha", "beta", "gamma1", "gamma2",
// "region": null | {"enforce", "outer": {"x": [lo, hi], "y": […]}, "inner": {…}}}.
nlohmann::json ControlsJson(const Controls& controls);

}  // namespace guk::runs
