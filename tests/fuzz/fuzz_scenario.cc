// libFuzzer: the scenario parser, from request text on: JSON (depth 64, numbers that overflow
// a double refused with line and column), then the scenario with the server's limits scaled
// down so that a valid input stays small, then the diagnostics. Errors are the answer; no input
// may crash, hang, leak or hit undefined behaviour.

#include <cstddef>
#include <cstdint>
#include <string_view>

#include "engine/diagnostics.h"
#include "engine/scenario/diagnostics_json.h"
#include "engine/scenario/json_text.h"
#include "engine/scenario/scenario_json.h"
#include "engine/scenario_config.h"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const std::string_view text(reinterpret_cast<const char*>(data), size);
  auto parsed = guk::ParseJsonText(text, 64);
  const auto* doc = std::get_if<nlohmann::json>(&parsed);
  if (doc == nullptr) return 0;
  guk::ScenarioLimits limits;
  limits.max_robots = 200;
  limits.max_robot_frames = 1e5;
  guk::ParseResult result = guk::ParseScenario(*doc, limits);
  if (result.scenario) (void)guk::Diagnose(*result.scenario);
  return 0;
}
