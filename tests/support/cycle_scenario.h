#pragma once

// Three followers where robot 1 hears robots 2 and 3 and both hear it back (one strongly
// connected block of three nodes), robots 2 and 3 hear the leader: with `weight` on the two edges
// into robot 1. At 1e308 those weights add up past the largest double, and the eigenvalue
// iteration on the block does not converge.

#include <nlohmann/json.hpp>

namespace guk::test_support {

inline nlohmann::json CycleScenarioDocument(double weight) {
  nlohmann::json doc = nlohmann::json::parse(R"({
    "version": 1,
    "robots": {"initial": [{"x": 0}, {"x": 1}, {"x": 2}, {"x": 3}]},
    "topology": {"edges": [{"from": 2, "to": 1, "weight": 1}, {"from": 3, "to": 1, "weight": 1},
                           {"from": 1, "to": 2, "weight": 1}, {"from": 1, "to": 3, "weight": 1}],
                 "leader": [{"to": 2, "weight": 1}, {"to": 3, "weight": 1}]},
    "formation": {"h": [["1", "0", "0"], ["2", "0", "0"], ["3", "0", "0"]]},
    "gains": {"alpha": 2, "beta": 1},
    "sim": {"t_end": 1}
  })");
  doc["topology"]["edges"][0]["weight"] = weight;
  doc["topology"]["edges"][1]["weight"] = weight;
  return doc;
}

}  // namespace guk::test_support
