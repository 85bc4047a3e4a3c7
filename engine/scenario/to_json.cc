// A Scenario written back as JSON in the explicit version-1 form: generators expanded, every
// default spelled out, so that ParseScenario reads it back to an equal Scenario.

#include "engine/scenario/scenario_json.h"

#include <algorithm>

#include "engine/scenario/constraints.h"
#include "engine/scenario/generators.h"
#include "engine/scenario/sections.h"

namespace guk {
namespace {

using nlohmann::json;

json ParamsToJson(const RobotParams& params) {
  return {{"m", params.m}, {"J", params.inertia}, {"d", params.d}, {"l", params.l}};
}

json RobotToJson(const RobotInitial& robot, const RobotParams& shared) {
  json out = {{"x", robot.x},   {"y", robot.y},   {"theta", robot.theta},
              {"vx", robot.vx}, {"vy", robot.vy}, {"omega", robot.omega}};
  // Only what differs from robots.params, as a user would write an override.
  if (robot.params.m != shared.m) out["m"] = robot.params.m;
  if (robot.params.inertia != shared.inertia) out["J"] = robot.params.inertia;
  if (robot.params.d != shared.d) out["d"] = robot.params.d;
  if (robot.params.l != shared.l) out["l"] = robot.params.l;
  return out;
}

json BoxToJson(const Box& box) {
  return {{"x", {box.x_lo, box.x_hi}}, {"y", {box.y_lo, box.y_hi}}};
}

json TripleToJson(const std::array<std::string, 3>& triple) {
  return json::array({triple[0], triple[1], triple[2]});
}

}  // namespace

bool operator==(const FormationConfig& a, const FormationConfig& b) {
  auto same_params = [](const NamedValue& x, const NamedValue& y) {
    return x.name == y.name && x.value == y.value;
  };
  auto same_lets = [](const NamedSource& x, const NamedSource& y) {
    return x.name == y.name && x.source == y.source;
  };
  return std::equal(a.params.begin(), a.params.end(), b.params.begin(), b.params.end(),
                    same_params) &&
         std::equal(a.lets.begin(), a.lets.end(), b.lets.begin(), b.lets.end(), same_lets) &&
         detail::ExplicitFormationH(a) == detail::ExplicitFormationH(b);
}

json ScenarioToJson(const Scenario& scenario) {
  json doc = {{"version", scenario.version}, {"name", scenario.name}};
  if (!scenario.title.empty()) doc["title"] = scenario.title;
  if (!scenario.description.empty()) doc["description"] = scenario.description;

  const RobotParams shared = scenario.robots.empty() ? RobotParams{} : scenario.robots[0].params;
  json initial = json::array();
  for (const RobotInitial& robot : scenario.robots) initial.push_back(RobotToJson(robot, shared));
  doc["robots"] = {{"params", ParamsToJson(shared)}, {"initial", std::move(initial)}};

  json edges = json::array();
  for (const Edge& edge : scenario.edges) {
    edges.push_back({{"from", edge.from}, {"to", edge.to}, {"weight", edge.weight}});
    const std::size_t k = edges.size() - 1;
    if (k < scenario.edge_active.size() && !scenario.edge_active[k].empty()) {
      edges.back()["active"] = scenario.edge_active[k];
    }
  }
  json links = json::array();
  for (const LeaderLink& link : scenario.leader_links) {
    links.push_back({{"to", link.to}, {"weight", link.weight}});
    const std::size_t k = links.size() - 1;
    if (k < scenario.leader_link_active.size() && !scenario.leader_link_active[k].empty()) {
      links.back()["active"] = scenario.leader_link_active[k];
    }
  }
  doc["topology"] = {{"edges", std::move(edges)}, {"leader", std::move(links)}};

  const LeaderConfig& leader = scenario.leader;
  json leader_json = json::object();
  if (leader.mode == LeaderMode::kReference) {
    leader_json["mode"] = "reference";
    leader_json["q"] = TripleToJson(leader.q);
  } else {
    leader_json["mode"] = "network";
  }
  if (leader.alpha) leader_json["alpha"] = *leader.alpha;
  if (leader.beta) leader_json["beta"] = *leader.beta;
  doc["leader"] = std::move(leader_json);

  const FormationConfig& formation = scenario.formation;
  json params = json::object();
  for (const NamedValue& param : formation.params) params[param.name] = param.value;
  json lets = json::object();
  for (const NamedSource& let : formation.lets) lets[let.name] = let.source;
  json h = json::array();
  for (const auto& triple : detail::ExplicitFormationH(formation))
    h.push_back(TripleToJson(triple));
  doc["formation"] = {{"params", std::move(params)}, {"let", std::move(lets)}, {"h", std::move(h)}};

  const Gains& gains = scenario.gains;
  doc["gains"] = {{"alpha", gains.alpha},
                  {"beta", gains.beta},
                  {"gamma1", gains.gamma1},
                  {"gamma2", gains.gamma2}};

  if (scenario.region) {
    doc["region"] = {{"enforce", scenario.region->enforce},
                     {"outer", BoxToJson(scenario.region->outer)},
                     {"inner", BoxToJson(scenario.region->inner)}};
  }

  const SimConfig& sim = scenario.sim;
  doc["sim"] = {{"t_end", sim.t_end},
                {"dt_out", sim.dt_out},
                {"control_dt", sim.control_dt},
                {"rtol", sim.rtol},
                {"atol", sim.atol},
                {"actuation", sim.actuation == Actuation::kWheels ? "wheels" : "ideal"}};
  if (!scenario.constraints.empty()) doc["constraints"] = ConstraintsToJson(scenario.constraints);
  detail::RobustnessToJson(scenario, doc);
  return doc;
}

}  // namespace guk
