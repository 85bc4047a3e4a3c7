#pragma once

// Three robots the CLI tests share: the leader on a line, follower 1 hearing it and follower 2
// hearing follower 1, each circling at radius 2 on opposite sides; frames every 0.1 s, so a
// run of t_end has 10 t_end + 1 frames.

#include <nlohmann/json.hpp>

namespace guk::test_support {

inline nlohmann::json ThreeRobotScenario(double t_end) {
  nlohmann::json doc = nlohmann::json::parse(R"json({
    "version": 1, "name": "small",
    "robots": {"initial": [{"x": 0, "y": 0}, {"x": 1, "y": 1, "vx": 0.5},
                           {"x": -1, "y": 1, "theta": 1}]},
    "topology": {"leader": [{"to": 1, "weight": 1}], "edges": [{"from": 1, "to": 2, "weight": 1}]},
    "leader": {"q": ["0.2*t", "0", "0"]},
    "formation": {"h": [["2*cos(t)", "2*sin(t)", "t"], ["-2*cos(t)", "-2*sin(t)", "t"]]},
    "gains": {"alpha": 2, "beta": 1},
    "sim": {"dt_out": 0.1}})json");
  doc["sim"]["t_end"] = t_end;
  return doc;
}

}  // namespace guk::test_support
