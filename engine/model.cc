#include "engine/model.h"

#include <string>

namespace guk {

Model BuildModel(const Scenario& scenario) {
  Model model{
      .nodes = scenario.nodes(),
      .dof = 3 * scenario.nodes(),
      .graph = BuildGraph(scenario.nodes(), scenario.edges, scenario.leader_links),
      .robot_params = {},
      .references = ExpressionSet(scenario.formation.params, scenario.formation.lets, ExprLimits{}),
      .leader_mode = scenario.leader.mode,
      .actuation = scenario.sim.actuation,
      .has_region = scenario.region.has_value()};
  for (const RobotInitial& robot : scenario.robots) model.robot_params.push_back(robot.params);
  const auto& h = scenario.formation.h;
  for (std::size_t i = 0; i < h.size(); ++i) {
    for (int k = 0; k < 3; ++k) {
      const bool has_path = i < scenario.formation.h_paths.size();
      const std::string path = has_path
                                   ? scenario.formation.h_paths[i][k]
                                   : "/formation/h/" + std::to_string(i) + "/" + std::to_string(k);
      model.references.Add(h[i][k], path);
    }
  }
  if (model.leader_mode == LeaderMode::kReference) {
    for (int k = 0; k < 3; ++k) {
      model.references.Add(scenario.leader.q[k], "/leader/q/" + std::to_string(k));
    }
  }
  return model;
}

Controls InitialControls(const Scenario& scenario) {
  return Controls{.gains = scenario.gains,
                  .alpha_leader = scenario.leader.alpha,
                  .beta_leader = scenario.leader.beta,
                  .region = scenario.region};
}

}  // namespace guk
