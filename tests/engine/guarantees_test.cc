// Which of the paper's guarantees the diagnostics say no longer apply (engine/diagnostics.h
// GuaranteesVoided): with a non-ideal key, theorem1 (and theorem2 with a region) carry
// "applies": false and the keys that void them; an ideal scenario's diagnostics keep their bytes.

#include <string>
#include <vector>

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include "engine/diagnostics.h"
#include "engine/scenario/diagnostics_json.h"
#include "engine/scenario/presets.h"
#include "engine/scenario/scenario_json.h"

namespace guk {
namespace {

using nlohmann::json;

json DiagnosticsOf(const json& doc) {
  ParseResult parsed = ParseScenario(doc);
  EXPECT_TRUE(parsed.scenario.has_value());
  return ToJson(Diagnose(*parsed.scenario));
}

TEST(GuaranteesTest, AnIdealScenarioStatesTheorem1WithTheKeysItAlwaysHad) {
  const json diagnostics = DiagnosticsOf(*FindPreset("paper-fig6"));
  EXPECT_EQ(diagnostics["theorem1"].size(), 4u);  // bound, ratio, satisfied, margin
  EXPECT_TRUE(diagnostics["theorem1"]["satisfied"].get<bool>());
  EXPECT_FALSE(diagnostics.contains("theorem2"));
  EXPECT_FALSE(diagnostics.contains("switching"));
  // Neutral keys void nothing.
  json neutral = *FindPreset("paper-fig6");
  neutral["plant"] = {{"params", {{"m", 1}}}};
  neutral["sensing"] = {{"delay", 0}};
  neutral["disturbance"] = {{"force", {"0", "0", "0"}}};
  EXPECT_EQ(DiagnosticsOf(neutral)["theorem1"], diagnostics["theorem1"]);
  EXPECT_FALSE(DiagnosticsOf(neutral).contains("theorem2"));
}

TEST(GuaranteesTest, EachNonIdealKeySaysWhichTheoremNoLongerApplies) {
  struct Case {
    const char* key;
    json value;
    std::vector<std::string> theorem1, theorem2;
  };
  const std::vector<Case> cases = {
      {"plant", {{"params", {{"m", 1.2}}}}, {"plant"}, {"plant"}},
      {"disturbance", {{"force", {"0.01", "0", "0"}}}, {"disturbance"}, {"disturbance"}},
      {"sensing",
       {{"noise", {{"position", 0.01}, {"seed", 3}}}},
       {"sensing.noise"},
       {"sensing.noise"}},
      {"sensing", {{"delay", 5}}, {"sensing.delay"}, {}},
  };
  for (const Case& c : cases) {
    json doc = *FindPreset("paper-fig6");
    doc[c.key] = c.value;
    const json diagnostics = DiagnosticsOf(doc);
    EXPECT_EQ(diagnostics["theorem1"]["applies"], false) << c.key;
    EXPECT_EQ(diagnostics["theorem1"]["voided_by"], json(c.theorem1)) << c.key;
    if (c.theorem2.empty()) {
      EXPECT_FALSE(diagnostics.contains("theorem2")) << c.key;
    } else {
      EXPECT_EQ(diagnostics["theorem2"]["applies"], false) << c.key;
      EXPECT_EQ(diagnostics["theorem2"]["voided_by"], json(c.theorem2)) << c.key;
    }
  }
  json limited = *FindPreset("paper-fig6");
  limited["sim"]["actuation"] = "wheels";
  limited["actuation"] = {{"torque_limit", 0.2}};
  EXPECT_EQ(DiagnosticsOf(limited)["theorem1"]["voided_by"], json({"actuation.torque_limit"}));
  EXPECT_EQ(DiagnosticsOf(limited)["theorem2"]["voided_by"], json({"actuation.torque_limit"}));
  // A switching graph voids Theorem 1 (one fixed graph); one active at every instant does not.
  EXPECT_EQ(DiagnosticsOf(*FindPreset("switching-graph"))["theorem1"]["voided_by"],
            json({"topology.active"}));
  json always = *FindPreset("paper-fig3");
  always["topology"]["leader"][0]["active"] = "t >= 0";
  EXPECT_FALSE(DiagnosticsOf(always)["theorem1"].contains("applies"));
}

}  // namespace
}  // namespace guk
