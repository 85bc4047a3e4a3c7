#pragma once

// Readers of the scenario sections that stand on their own, used by ParseScenario
// (parse_scenario.cc). Each records every violation under its JSON pointer.

#include <optional>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "engine/scenario/reader.h"
#include "engine/scenario/scenario_json.h"
#include "engine/scenario_config.h"

namespace guk::detail {

// The `topology` object: explicit edges and leader links or a generator. followers is n, or
// -1 when robots.initial is invalid (ids are then only checked to be ≥ 0 or ≥ 1). With n
// known and the lists valid, also checks for a spanning tree rooted at the leader.
void ReadTopology(const nlohmann::json& topology, int followers, Scenario& scenario,
                  Errors& errors);

// Where each robot's initial state was given: robot_paths[i] for robot i; with `generated`
// the path names the generator and messages name the robot.
struct RobotOrigins {
  std::vector<std::string> paths;
  bool generated = false;
};

// The `region` object: both boxes, inner strictly inside outer and, when enforced, every
// robot starting strictly inside the outer box.
std::optional<RegionConfig> ReadRegion(const nlohmann::json& region,
                                       const std::vector<RobotInitial>& robots,
                                       const RobotOrigins& origins, Errors& errors);

// The keys of robots that differ from the model (`plant`, `disturbance`, `actuation`;
// engine/robustness_config.h), read after robots, formation and sim; and written back into doc.
void ReadRobustness(const nlohmann::json& doc, const ExprLimits& limits, Scenario& scenario,
                    Errors& errors);
void RobustnessToJson(const Scenario& scenario, nlohmann::json& doc);

}  // namespace guk::detail
