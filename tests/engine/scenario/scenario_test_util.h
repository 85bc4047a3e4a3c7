#pragma once

// Helpers shared by the scenario tests: small documents, edits by JSON pointer, and the
// errors of a parse as (path, message) pairs that gtest prints readably.

#include <fstream>
#include <ostream>
#include <sstream>
#include <string>
#include <utility>
#include <vector>

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include "engine/scenario/scenario_json.h"
#include "engine/scenario_config.h"

namespace guk {

// Readable gtest output for the structs compared in the tests.
inline void PrintTo(const Edge& e, std::ostream* os) {
  *os << "{from " << e.from << ", to " << e.to << ", weight " << e.weight << "}";
}
inline void PrintTo(const LeaderLink& l, std::ostream* os) {
  *os << "{to " << l.to << ", weight " << l.weight << "}";
}

}  // namespace guk

namespace guk::scenario_test {

using nlohmann::json;
using ErrorList = std::vector<std::pair<std::string, std::string>>;

inline json LoadFig3() {
  std::ifstream in(GUK_SOURCE_DIR "/engine/presets/paper-fig3.json");
  EXPECT_TRUE(in.good());
  std::stringstream text;
  text << in.rdbuf();
  return json::parse(text.str());
}

// A leader and two followers, everything else at its default.
inline json Minimal() {
  return json::parse(R"({
    "version": 1,
    "robots": {"initial": [{}, {"x": -1}, {"x": -2}]},
    "topology": {"edges": [{"from": 1, "to": 2, "weight": 1}],
                 "leader": [{"to": 1, "weight": 1}]},
    "formation": {"h": [["-1", "0", "0"], ["-2", "0", "0"]]},
    "gains": {"alpha": 4, "beta": 0.5},
    "sim": {"t_end": 10}
  })");
}

inline json With(json doc, const std::string& pointer, json value) {
  doc[json::json_pointer(pointer)] = std::move(value);
  return doc;
}

inline json Without(json doc, const std::string& pointer) {
  const json::json_pointer ptr(pointer);
  doc[ptr.parent_pointer()].erase(ptr.back());
  return doc;
}

inline ErrorList ErrorsOf(const json& doc, const ScenarioLimits& limits = {}) {
  ErrorList out;
  for (const ValidationError& e : ParseScenario(doc, limits).errors) {
    out.emplace_back(e.path, e.message);
  }
  return out;
}

inline Scenario ParseValid(const json& doc) {
  ParseResult result = ParseScenario(doc);
  EXPECT_TRUE(result.errors.empty()) << ::testing::PrintToString(ErrorsOf(doc));
  EXPECT_TRUE(result.scenario.has_value());
  return result.scenario.value_or(Scenario{});
}

}  // namespace guk::scenario_test
