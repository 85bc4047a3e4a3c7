#pragma once

// A communication graph whose edges and leader links switch (the `active` condition of a
// topology entry). Activity is discrete state, decided the way the region's on/off is (DESIGN
// §2 "Switching"): at each control instant t_k every condition is evaluated at t_k and the
// edges it holds at are the graph of L̄ over [t_k, t_{k+1}); the controller's (30) and the
// sensing's neighbour views use that graph. The formation error (34) of the frames is measured
// on the declared graph (every entry, active or not), so a cut link shows as a growing error
// rather than as the error of a graph that no longer sees the robot.

#include <cstdint>
#include <memory>
#include <vector>

#include "engine/expr/expr.h"
#include "engine/graph.h"
#include "engine/scenario_config.h"

namespace guk {

struct SwitchingGraph {
  int nodes = 0;
  std::vector<Edge> edges;               // as declared
  std::vector<LeaderLink> leader_links;  // as declared
  // One compiled condition per entry with an `active`; entry k (edges, then leader links) is
  // condition_of[k], or −1 when it is always active.
  ExpressionSet conditions{{}, {}};
  std::vector<int> condition_of;
  Graph declared;  // every entry: what (34) is measured on
};

// nullptr when no entry has an `active` (the graph is fixed). Throws ExprError for a condition
// that does not compile (the scenario reader reports those first).
std::shared_ptr<const SwitchingGraph> BuildSwitchingGraph(const Scenario& scenario);

// One flag per entry (edges, then leader links): 1 where its condition holds at t (any
// non-zero value is true) or it has none.
using GraphActivity = std::vector<std::uint8_t>;
void CalcGraphActivity(const SwitchingGraph& switching, double t, ExpressionSet::Scratch& scratch,
                       GraphActivity& activity);

// The graph of the active entries.
Graph ActiveGraph(const SwitchingGraph& switching, const GraphActivity& activity);

// The distinct graphs a run goes through over [0, t_end], its activity sampled at the control
// instants k·control_dt (the frames' instants among them): maximal runs of instants with one
// activity, each [t_begin, t_end) up to the next change (the last ends at t_end).
struct GraphInterval {
  double t_begin = 0, t_end = 0;
  GraphActivity activity;
};
// At most `max_intervals` are listed and `max_instants` instants looked at; `truncated` says
// there was more (the last interval listed then ends where the listing stopped).
struct GraphSchedule {
  std::vector<GraphInterval> intervals;
  bool truncated = false;
};
GraphSchedule CalcGraphSchedule(const SwitchingGraph& switching, const Scenario& scenario,
                                std::size_t max_intervals, long max_instants);

}  // namespace guk
