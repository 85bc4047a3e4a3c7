#pragma once

// Scenario JSON version 1 (DESIGN §3) read into the config structs of engine/scenario_config.h, and
// written back. Parsing validates every rule and reports each violation with the JSON pointer
// of the field.

#include <optional>
#include <vector>

#include <nlohmann/json.hpp>

#include "engine/scenario_config.h"

namespace guk {

// What the graph facts of a scenario need (engine/diagnostics.h FillGraphFacts).
struct GraphSections {
  int nodes = 0;  // n + 1
  std::vector<Edge> edges;
  std::vector<LeaderLink> leader_links;
  std::optional<Gains> gains;  // when /gains has no error
};

struct ParseResult {
  std::optional<Scenario> scenario;     // set when errors is empty
  std::vector<ValidationError> errors;  // every rule broken, in document order
  // With errors, set when the number of robots is known and no error lies under /topology: the
  // graph as read (generators expanded), so that errors elsewhere (a formation's, say) leave
  // the graph facts computable.
  std::optional<GraphSections> graph;
};

// Parses and validates a scenario document: structure, types, ranges, graph (spanning tree
// rooted at the leader), expressions (compiled once to check them) and the region.
// Generators (see README "Scenario generators") are expanded here, except formation.h's, which
// is kept as FormationGenerator and evaluated in closed form (engine/formation_reference.h).
ParseResult ParseScenario(const nlohmann::json& doc, const ScenarioLimits& limits = {});

// The scenario as a JSON document in the explicit v1 form (generators expanded).
nlohmann::json ScenarioToJson(const Scenario& scenario);

}  // namespace guk
