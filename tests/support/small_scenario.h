#pragma once

// The two-robot scenario the C++ tests share (tests/support/guk_testing.py holds the same for
// the Python tests): the leader on a line, one follower circling it at radius 2, 2 s at
// dt_out 0.1 (21 frames), small enough to run in milliseconds.

#include <nlohmann/json.hpp>

namespace guk::test_support {

inline nlohmann::json SmallScenarioDocument() {
  return nlohmann::json::parse(R"json({
    "version": 1, "name": "small",
    "robots": {"initial": [{"x": 0, "y": 0}, {"x": 1, "y": 1, "vx": 0.5}]},
    "topology": {"leader": [{"to": 1, "weight": 1}]},
    "leader": {"q": ["0.2*t", "0", "0"]},
    "formation": {"h": [["2*cos(t)", "2*sin(t)", "t"]]},
    "gains": {"alpha": 2, "beta": 1},
    "sim": {"t_end": 2, "dt_out": 0.1}
  })json");
}

}  // namespace guk::test_support
