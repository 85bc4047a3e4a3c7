#include "server/runs/run_command.h"

#include <array>
#include <cmath>
#include <string_view>
#include <utility>
#include <vector>

#include "engine/region_geometry.h"
#include "engine/scenario/controls_json.h"
#include "engine/scenario/error_format.h"
#include "engine/scenario/json_text.h"

namespace guk::runs {

namespace {

using nlohmann::json;

CommandError Invalid(std::string message, std::string path) {
  return {"invalid_command", std::move(message), std::move(path)};
}

// Every command with its name on the wire, in the order the messages list them.
constexpr std::array<std::pair<CommandKind, std::string_view>, 6> kCommands = {{
    {CommandKind::kPause, "pause"},
    {CommandKind::kResume, "resume"},
    {CommandKind::kStep, "step"},
    {CommandKind::kSpeed, "speed"},
    {CommandKind::kSet, "set"},
    {CommandKind::kStop, "stop"},
}};

std::optional<CommandKind> KindOf(std::string_view name) {
  for (const auto& [kind, command_name] : kCommands) {
    if (command_name == name) return kind;
  }
  return std::nullopt;
}

// "pause, resume, step, speed, set, stop"
std::string CommandList() {
  std::string list;
  for (const auto& [kind, name] : kCommands) list += (list.empty() ? "" : ", ") + std::string(name);
  return list;
}

std::variant<RunCommand, CommandError> ParseSet(const json& command, RunCommand out) {
  std::vector<ValidationError> errors;
  bool any = false;
  for (const auto& [key, value] : command.items()) {
    if (key == "cmd") continue;
    const std::string path = Pointer("", key);
    if (key == "alpha" || key == "beta" || key == "gamma1" || key == "gamma2") {
      auto number = ReadGain(value, path, errors);
      if (!number) continue;
      (key == "alpha"    ? out.alpha
       : key == "beta"   ? out.beta
       : key == "gamma1" ? out.gamma1
                         : out.gamma2) = *number;
    } else if (key == "region") {
      // Positions are checked when the set is applied, against where the robots are then.
      out.region = ReadRegionBoxes(value, errors);
    } else {
      errors.push_back(
          {path, "unknown key for set; it takes alpha, beta, gamma1, gamma2 and region"});
      continue;
    }
    any = true;
  }
  if (!errors.empty()) return Invalid(errors.front().message, errors.front().path);
  if (!any) return Invalid("set needs at least one of alpha, beta, gamma1, gamma2, region", "");
  return out;
}

}  // namespace

const char* CommandName(CommandKind kind) {
  for (const auto& [command_kind, name] : kCommands) {
    if (command_kind == kind) return name.data();  // the literals are NUL-terminated
  }
  return "?";
}

std::variant<RunCommand, CommandError> ParseCommand(const json& given) {
  // {"cmd": "set", "params": {…}} (the shape of a stored event) reads as the flat form.
  json command = given;
  if (command.is_object() && command.contains("params") && command["params"].is_object()) {
    const json params = std::move(command["params"]);
    command.erase("params");
    for (const auto& [key, value] : params.items()) {
      if (command.contains(key)) {
        return Invalid("given twice, in the command and in its params", "/params/" + key);
      }
      command[key] = value;
    }
  }
  if (!command.is_object()) {
    return Invalid("a command must be a JSON object {\"cmd\": ...}, got " + Describe(command), "");
  }
  const auto cmd = command.find("cmd");
  if (cmd == command.end() || !cmd->is_string()) {
    return Invalid("\"cmd\" is required: one of " + CommandList(), "/cmd");
  }
  const std::optional<CommandKind> kind = KindOf(cmd->get<std::string>());
  if (!kind) {
    return Invalid(
        "unknown command " + Quote(cmd->get<std::string>()) + "; the commands are " + CommandList(),
        "/cmd");
  }
  RunCommand out;
  out.kind = *kind;
  out.params = command;
  out.params.erase("cmd");
  if (*kind == CommandKind::kSet) return ParseSet(command, std::move(out));
  if (*kind == CommandKind::kSpeed) {
    const auto value = command.find("value");
    if (value == command.end()) return Invalid("speed needs \"value\" (× real time)", "/value");
    if (!value->is_number() || !(value->get<double>() >= kMinSpeed) ||
        !(value->get<double>() <= kMaxSpeed)) {
      return Invalid(SpeedRange() + ", got " + Describe(*value), "/value");
    }
    out.speed = value->get<double>();
  }
  for (const auto& [key, value] : command.items()) {
    if (key != "cmd" && !(key == "value" && *kind == CommandKind::kSpeed)) {
      return Invalid("unknown key for " + cmd->get<std::string>(), Pointer("", key));
    }
  }
  return out;
}

std::variant<RunCommand, CommandError> ParseCommandText(std::string_view text, int max_json_depth) {
  auto parsed = ParseJsonText(text, max_json_depth);
  if (auto* error = std::get_if<JsonTextError>(&parsed)) {
    return CommandError{"invalid_json", error->message, error->path};
  }
  return ParseCommand(std::get<json>(parsed));
}

Controls ApplySet(Controls controls, const RunCommand& set) {
  if (set.alpha) controls.gains.alpha = *set.alpha;
  if (set.beta) controls.gains.beta = *set.beta;
  if (set.gamma1) controls.gains.gamma1 = *set.gamma1;
  if (set.gamma2) controls.gains.gamma2 = *set.gamma2;
  if (set.region) controls.region = *set.region;
  return controls;
}

nlohmann::json ControlsJson(const Controls& controls) {
  const auto box = [](const Box& b) {
    return json{{"x", {b.x_lo, b.x_hi}}, {"y", {b.y_lo, b.y_hi}}};
  };
  json region = nullptr;
  if (controls.region) {
    region = {{"enforce", controls.region->enforce},
              {"outer", box(controls.region->outer)},
              {"inner", box(controls.region->inner)}};
  }
  return {{"alpha", controls.gains.alpha},
          {"beta", controls.gains.beta},
          {"gamma1", controls.gains.gamma1},
          {"gamma2", controls.gains.gamma2},
          {"region", std::move(region)}};
}

std::string SpeedRange() {
  return "must be a number in [" + FormatNumber(kMinSpeed) + ", " + FormatNumber(kMaxSpeed) +
         "] (× real time)";
}

}  // namespace guk::runs
