#pragma once

// Diagnostics of a scenario before a run (DESIGN §2, §5): the JSON `guk validate` prints,
// `/api/scenarios/validate` answers, `summary.diagnostics` and the WebSocket `hello` carry.

#include <complex>
#include <optional>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "engine/graph_spectrum.h"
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

// The spectrum is computed per strongly connected component (graph_spectrum.h); a scenario
// with a component above kMaxSpectrumBlock nodes skips it: the eigenvalues stay empty, Theorem
// 1's bound and the slowest root are NaN (null in JSON) and a warning names the block's size.
// rank_A is always exact from the structure (StructuralRankLaplacianBar).

// Diagnostics of a parsed document: on parse errors, valid = false with the errors and
// whatever graph facts could still be computed (see DiagnoseTopology).
// Defined in diagnostics_json.cc, the only part that needs ParseScenario.
Diagnostics Diagnose(const nlohmann::json& doc, const ScenarioLimits& limits = {});
Diagnostics Diagnose(const Scenario& scenario);

// The graph facts of a document that did not parse: reads /robots/initial (its size only),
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
