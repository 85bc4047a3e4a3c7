#pragma once

// The two-robot scenario the tests share, tests/support/small_scenario.json (the Python tests
// read the same file through tests/support/guk_testing.py): the leader on a line, one follower
// circling it at radius 2, 2 s at dt_out 0.1 (21 frames), small enough to run in milliseconds.

#include <fstream>
#include <stdexcept>
#include <string>

#include <nlohmann/json.hpp>

namespace guk::test_support {

inline nlohmann::json SmallScenarioDocument() {
  const std::string path = GUK_SOURCE_DIR "/tests/support/small_scenario.json";
  std::ifstream in(path);
  if (!in) throw std::runtime_error("cannot read " + path);
  return nlohmann::json::parse(in);
}

}  // namespace guk::test_support
