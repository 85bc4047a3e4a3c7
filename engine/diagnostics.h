#pragma once

// Diagnostics of a scenario before a run (DESIGN §2, §5): the JSON `guk validate` prints,
// `/api/scenarios/validate` answers, `summary.diagnostics` and the WebSocket `hello` carry.

#include <complex>
#include <optional>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "engine/scenario.h"

namespace guk {

struct Theorem1Check {
  double bound = 0;  // max_i Im²λ/((Reλ+1)Im²λ + (Reλ+1)³) over the follower eigenvalues
  double ratio = 0;  // α²/β
  bool satisfied = false;
  double margin() const { return ratio - bound; }
};

struct Diagnostics {
  bool valid = false;
  std::vector<ValidationError> errors;
  std::vector<std::string> warnings;
  bool spanning_tree = false;
  std::vector<int> unreachable;
  std::vector<std::complex<double>> eigenvalues;  // of L̄, the leader's zero first
  Theorem1Check theorem1;
  std::complex<double> slowest_root;
  int rank_A = 0;
  int null_space_dim = 0;                     // dof − rank A: what is left for the region
  std::optional<bool> initial_inside_region;  // null without a region
};

// Diagnostics of a parsed document: on parse errors, valid = false with the errors and
// whatever graph facts could still be computed.
Diagnostics Diagnose(const nlohmann::json& doc, const ScenarioLimits& limits = {});
Diagnostics Diagnose(const Scenario& scenario);

nlohmann::json ToJson(const Diagnostics& diagnostics);

}  // namespace guk
