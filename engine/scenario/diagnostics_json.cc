// Diagnose(json): the part of the diagnostics that needs ParseScenario. The graph facts of a
// document that did not parse and the JSON are diagnostics_to_json.cc; Diagnose(Scenario) and
// the graph facts themselves are the core's (engine/diagnostics.cc).

#include "engine/scenario/diagnostics_json.h"

#include <limits>
#include <optional>

#include "engine/graph.h"
#include "engine/scenario/scenario_json.h"

namespace guk {

Diagnostics Diagnose(const nlohmann::json& doc, const ScenarioLimits& limits) {
  ParseResult parsed = ParseScenario(doc, limits);
  if (parsed.scenario && parsed.errors.empty()) return Diagnose(*parsed.scenario);

  Diagnostics out;
  out.valid = false;
  out.errors = std::move(parsed.errors);
  if (parsed.graph) {
    // The robots and the topology were read: only other sections are in error.
    const GraphSections& graph = *parsed.graph;
    std::optional<GainsUsed> gains;
    if (graph.gains) gains = GainsUsed{graph.gains->alpha, graph.gains->beta};
    FillGraphFacts(BuildGraph(graph.nodes, graph.edges, graph.leader_links), gains, out);
    return out;
  }
  if (!DiagnoseTopology(doc, limits, out)) {
    // Nothing about the graph is known: say so rather than report zeros.
    const double nan = std::numeric_limits<double>::quiet_NaN();
    out.theorem1.bound = out.theorem1.ratio = nan;
    out.slowest_root = {nan, nan};
    out.warnings.push_back(
        "graph facts not computed: /robots/initial or /topology could not be read");
  }
  return out;
}

}  // namespace guk
