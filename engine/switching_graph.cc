#include "engine/switching_graph.h"

#include <algorithm>
#include <cmath>

#include "engine/frame_clock.h"

namespace guk {

std::shared_ptr<const SwitchingGraph> BuildSwitchingGraph(const Scenario& scenario) {
  const auto given = [](const std::vector<std::string>& active) {
    return std::any_of(active.begin(), active.end(),
                       [](const std::string& a) { return !a.empty(); });
  };
  if (!given(scenario.edge_active) && !given(scenario.leader_link_active)) return nullptr;
  auto switching = std::make_shared<SwitchingGraph>();
  switching->nodes = scenario.nodes();
  switching->edges = scenario.edges;
  switching->leader_links = scenario.leader_links;
  switching->declared = BuildGraph(scenario.nodes(), scenario.edges, scenario.leader_links);
  const auto add = [&](const std::vector<std::string>& active, std::size_t k,
                       const std::string& path) {
    const bool has = k < active.size() && !active[k].empty();
    switching->condition_of.push_back(has ? switching->conditions.Add(active[k], path) : -1);
  };
  for (std::size_t k = 0; k < scenario.edges.size(); ++k) {
    add(scenario.edge_active, k, "/topology/edges/" + std::to_string(k) + "/active");
  }
  for (std::size_t k = 0; k < scenario.leader_links.size(); ++k) {
    add(scenario.leader_link_active, k, "/topology/leader/" + std::to_string(k) + "/active");
  }
  return switching;
}

void CalcGraphActivity(const SwitchingGraph& switching, double t, ExpressionSet::Scratch& scratch,
                       GraphActivity& activity) {
  switching.conditions.Compute(t, scratch);
  activity.resize(switching.condition_of.size());
  for (std::size_t k = 0; k < activity.size(); ++k) {
    const int condition = switching.condition_of[k];
    activity[k] = condition < 0 || switching.conditions.Output(condition, scratch).v != 0.0;
  }
}

Graph ActiveGraph(const SwitchingGraph& switching, const GraphActivity& activity) {
  std::vector<Edge> edges;
  std::vector<LeaderLink> links;
  const std::size_t edge_count = switching.edges.size();
  for (std::size_t k = 0; k < edge_count; ++k) {
    if (activity[k]) edges.push_back(switching.edges[k]);
  }
  for (std::size_t k = 0; k < switching.leader_links.size(); ++k) {
    if (activity[edge_count + k]) links.push_back(switching.leader_links[k]);
  }
  return BuildGraph(switching.nodes, edges, links);
}

GraphSchedule CalcGraphSchedule(const SwitchingGraph& switching, const Scenario& scenario,
                                std::size_t max_intervals, long max_instants) {
  GraphSchedule schedule;
  const SimConfig& sim = scenario.sim;
  const FrameClock clock(sim);
  const long controls_per_frame = std::max(1L, scenario.controls_per_frame());
  const long last_frame = std::max(0L, scenario.frame_count() - 1);
  long instants = 0;
  ExpressionSet::Scratch scratch;
  GraphActivity activity;
  const auto sample = [&](double t) {
    if (++instants > max_instants) {
      schedule.truncated = true;
      if (!schedule.intervals.empty()) schedule.intervals.back().t_end = t;
      return false;
    }
    CalcGraphActivity(switching, t, scratch, activity);
    if (!schedule.intervals.empty() && schedule.intervals.back().activity == activity) return true;
    if (!schedule.intervals.empty()) schedule.intervals.back().t_end = t;
    if (schedule.intervals.size() == max_intervals) {
      schedule.truncated = true;
      return false;
    }
    schedule.intervals.push_back({t, sim.t_end, activity});
    return true;
  };
  for (long k = 0; k < last_frame; ++k) {
    for (long c = 0; c < controls_per_frame; ++c) {
      if (!sample(clock.ControlTime(k, c))) return schedule;
    }
  }
  sample(clock.FrameTime(last_frame));
  return schedule;
}

}  // namespace guk
