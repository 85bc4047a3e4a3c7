#pragma once

// Sweeps (DESIGN §5): a scenario and a list of gain points, e.g. the paper's Fig. 9
// {"kind": "sweep", "scenario": "paper-fig6", "points": [{"alpha": 2, "beta": 1}, …]}.

#include <functional>
#include <optional>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "engine/scenario.h"

namespace guk {

bool IsSweep(const nlohmann::json& doc);

struct SweepPoint {
  std::string label;        // "alpha=2,beta=1"
  nlohmann::json gains;     // the point as given
  nlohmann::json document;  // the scenario document with the point's gains
  Scenario scenario;
};

struct SweepExpansion {
  std::string name;
  std::vector<SweepPoint> points;
  std::vector<ValidationError> errors;
};

// Looks up a scenario document by name (a preset, or a file for the CLI).
using ScenarioResolver = std::function<std::optional<nlohmann::json>(const std::string&)>;

// A sweep document: "scenario" is a name given to resolve, or an inline scenario object.
SweepExpansion ExpandSweep(const nlohmann::json& sweep, const ScenarioResolver& resolve);

// The points applied to one scenario document; errors point into /points/K/KEY
// (gain keys: alpha, beta, gamma1, gamma2) and into /scenario for the scenario's own.
SweepExpansion ExpandPoints(const nlohmann::json& scenario, const nlohmann::json& points);

}  // namespace guk
