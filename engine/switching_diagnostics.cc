// The diagnostics of a switching topology (Theorem 1's facts per graph) and which of the
// paper's guarantees a scenario's non-ideal keys void.

#include <algorithm>

#include "engine/diagnostics.h"
#include "engine/plant.h"
#include "engine/switching_graph.h"
#include "engine/value_format.h"

namespace guk {

namespace {

// A schedule of more stretches than this is listed up to here (a condition such as
// "sin(100*t) > 0" switches at every few control instants).
constexpr std::size_t kMaxIntervals = 1000;
// Control instants looked at before the listing stops (the run's own count is bounded apart).
constexpr long kMaxInstants = 10000000;

std::string Interval(const std::array<double, 2>& interval) {
  std::string text = "[";
  text += FormatTime(interval[0]);
  text += ", ";
  text += FormatTime(interval[1]);
  text += ")";
  return text;
}

}  // namespace

void FillSwitchingFacts(const Scenario& scenario, Diagnostics& out) {
  const std::shared_ptr<const SwitchingGraph> switching = BuildSwitchingGraph(scenario);
  if (!switching) return;
  const GraphSchedule schedule =
      CalcGraphSchedule(*switching, scenario, kMaxIntervals, kMaxInstants);
  SwitchingFacts facts;
  facts.truncated = schedule.truncated;
  std::vector<GraphActivity> seen;  // the activity of facts.graphs[k]
  const std::size_t edge_count = scenario.edges.size();
  for (const GraphInterval& interval : schedule.intervals) {
    const auto found = std::find(seen.begin(), seen.end(), interval.activity);
    if (found != seen.end()) {
      facts.graphs[static_cast<std::size_t>(found - seen.begin())].intervals.push_back(
          {interval.t_begin, interval.t_end});
      continue;
    }
    seen.push_back(interval.activity);
    SwitchingGraphFacts graph_facts;
    graph_facts.intervals.push_back({interval.t_begin, interval.t_end});
    for (std::size_t k = 0; k < interval.activity.size(); ++k) {
      if (interval.activity[k]) continue;
      if (k < edge_count) {
        graph_facts.inactive_edges.push_back(static_cast<int>(k));
      } else {
        graph_facts.inactive_leader_links.push_back(static_cast<int>(k - edge_count));
      }
    }
    Diagnostics of_graph;
    FillGraphFacts(ActiveGraph(*switching, interval.activity),
                   GainsUsed{scenario.gains.alpha, scenario.gains.beta}, of_graph);
    graph_facts.spanning_tree = of_graph.spanning_tree;
    graph_facts.unreachable = std::move(of_graph.unreachable);
    graph_facts.theorem1 = of_graph.theorem1;
    graph_facts.slowest_root = of_graph.slowest_root;
    facts.graphs.push_back(std::move(graph_facts));
  }
  for (const SwitchingGraphFacts& graph : facts.graphs) {
    if (graph.spanning_tree) continue;
    std::string when;
    for (const auto& interval : graph.intervals)
      when += (when.empty() ? "" : ", ") + Interval(interval);
    std::string nodes;
    for (int node : graph.unreachable) nodes += (nodes.empty() ? "" : ", ") + std::to_string(node);
    out.warnings.push_back("switching topology: no spanning tree rooted at the leader for t in " +
                           when + " (node(s) " + nodes +
                           " unreachable): Theorem 1 does not hold there and the formation "
                           "error need not decrease");
  }
  if (facts.truncated) {
    out.warnings.push_back("switching topology: the graphs are listed up to t = " +
                           FormatTime(facts.graphs.empty() || schedule.intervals.empty()
                                          ? 0.0
                                          : schedule.intervals.back().t_end) +
                           " only (more than " + std::to_string(kMaxIntervals) + " stretches or " +
                           std::to_string(kMaxInstants) + " control instants)");
  }
  // Theorem 1 is of one fixed graph: it holds only when the run stays on the declared one.
  const bool switches = facts.graphs.size() > 1 ||
                        (!facts.graphs.empty() && (!facts.graphs[0].inactive_edges.empty() ||
                                                   !facts.graphs[0].inactive_leader_links.empty()));
  if (switches) out.voided.theorem1.push_back("topology.active");
  out.switching = std::move(facts);
}

GuaranteesVoided CalcGuaranteesVoided(const Scenario& scenario) {
  GuaranteesVoided voided;
  const auto both = [&voided](const char* key) {
    voided.theorem1.push_back(key);
    voided.theorem2.push_back(key);
  };
  bool mismatch = false;
  for (int i = 0; i < scenario.nodes(); ++i) {
    mismatch = mismatch ||
               PlantParamsOf(scenario, i) != scenario.robots[static_cast<std::size_t>(i)].params;
  }
  if (mismatch) both("plant");
  const auto& disturbance = scenario.disturbance;
  if (disturbance && (disturbance->force != std::array<std::string, 3>{"0", "0", "0"} ||
                      (disturbance->noise && !disturbance->noise->neutral()))) {
    both("disturbance");
  }
  if (scenario.sensing && (scenario.sensing->position != 0 || scenario.sensing->heading != 0 ||
                           scenario.sensing->velocity != 0)) {
    both("sensing.noise");
  }
  // The region level is evaluated from each robot's own, current state (engine/sensing.h).
  if (scenario.sensing && scenario.sensing->delay > 0) voided.theorem1.push_back("sensing.delay");
  if (scenario.actuation.torque_limit) both("actuation.torque_limit");
  if (!scenario.region) voided.theorem2.clear();
  return voided;
}

}  // namespace guk
