#pragma once

// The diagnostics of a scenario document (engine/diagnostics.h) as DESIGN §5's JSON, also for a
// document that did not parse.

#include <nlohmann/json.hpp>

#include "engine/diagnostics.h"

namespace guk {

// Diagnostics of a parsed document: on parse errors, valid = false with the errors and
// whatever graph facts could still be computed (see DiagnoseTopology).
Diagnostics Diagnose(const nlohmann::json& doc, const ScenarioLimits& limits = {});

// The graph facts of a document that did not parse, when its robots or topology have errors
// (otherwise ParseResult::graph has them): reads /robots/initial (its size only),
// /topology/edges, /topology/leader and, if they are positive numbers, /gains/alpha and
// /gains/beta, never throwing. When every topology entry is well formed, fills spanning_tree,
// unreachable, eigenvalues, rank_A, null_space_dim, theorem1 and slowest_root (the last two
// need the gains) and returns true; otherwise leaves diagnostics untouched and returns false.
bool DiagnoseTopology(const nlohmann::json& doc, const ScenarioLimits& limits,
                      Diagnostics& diagnostics);

// The DESIGN §5 object. Numbers that were not computed (NaN) or are unbounded (a bound of +∞)
// are null: theorem1.bound, ratio and margin, and slowest_root as a whole.
nlohmann::json ToJson(const Diagnostics& diagnostics);

}  // namespace guk
