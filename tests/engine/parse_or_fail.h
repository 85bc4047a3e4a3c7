#pragma once

// A scenario document the test wrote as valid, parsed: its errors (path: message) fail the test,
// which then goes on with a default scenario.

#include <string>

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include "engine/scenario/scenario_json.h"

namespace guk::testing {

inline Scenario ParseOrFail(const nlohmann::json& doc) {
  ParseResult parsed = ParseScenario(doc);
  if (!parsed.scenario) {
    std::string all;
    for (const ValidationError& e : parsed.errors) all += e.path + ": " + e.message + "\n";
    ADD_FAILURE() << all;
    return {};
  }
  return *parsed.scenario;
}

}  // namespace guk::testing
