#include "engine/model.h"

namespace guk {

Model BuildModel(const Scenario& scenario) {
  Model model{.nodes = scenario.nodes(),
              .dof = 3 * scenario.nodes(),
              .graph = BuildGraph(scenario.nodes(), scenario.edges, scenario.leader_links),
              .robot_params = {},
              .references = References(scenario),
              .leader_mode = scenario.leader.mode,
              .actuation = scenario.sim.actuation,
              .has_region = scenario.region.has_value(),
              .plant = BuildPlant(scenario),
              .sensing = BuildSensing(scenario),
              .switching = BuildSwitchingGraph(scenario)};
  for (const RobotInitial& robot : scenario.robots) model.robot_params.push_back(robot.params);
  return model;
}

Controls InitialControls(const Scenario& scenario) {
  return Controls{.gains = scenario.gains,
                  .alpha_leader = scenario.leader.alpha,
                  .beta_leader = scenario.leader.beta,
                  .region = scenario.region};
}

}  // namespace guk
