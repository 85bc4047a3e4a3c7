#pragma once

// The scenario key `constraints` (engine/constraint_config.h): reading with every violation under
// its JSON pointer, and writing back.

#include <nlohmann/json.hpp>

#include "engine/scenario/reader.h"
#include "engine/scenario_config.h"

namespace guk::detail {

// Reads the array at /constraints into scenario.constraints. Needs the robots, the formation's
// params and lets and the gains read first (defaults come from them): unknown keys and names,
// robot ids out of range, bounds not ordered (outer ⊃ inner), expressions that do not compile,
// and an initial state not strictly inside an outer bound are errors.
void ReadConstraints(const nlohmann::json& constraints, Scenario& scenario, Errors& errors);

}  // namespace guk::detail

namespace guk {

class ConstraintSolver;

// A summary's figures of constraints given as data: `constraints` (per constraint: name, kind,
// min_margin to outer (positive inside; null for an equality), frames_active, max_abs_phi for an
// equality) and each conflict as a warning {kind: "constraint_conflict", level, constraints,
// max_residual, first: {t}, count} appended to summary.warnings.
void AddConstraintFigures(const ConstraintSolver& solver, nlohmann::json& summary);

// The constraints as the scenario format writes them (the array of `constraints`).
nlohmann::json ConstraintsToJson(const std::vector<ConstraintConfig>& constraints);

}  // namespace guk
