#pragma once

// Diagnostics of a scenario before a run (DESIGN §2, §5): what `guk validate` prints,
// `/api/scenarios/validate` answers, `summary.diagnostics` and the WebSocket `hello` carry.
// Their JSON, and the diagnostics of a document that did not parse, are
// engine/scenario/diagnostics_json.h.

#include <array>
#include <complex>
#include <limits>
#include <optional>
#include <string>
#include <vector>

#include "engine/graph.h"
#include "engine/graph_spectrum.h"
#include "engine/scenario_config.h"

namespace guk {

struct Theorem1Check {
  double bound = 0;  // max_i Im²λ/((Reλ+1)Im²λ + (Reλ+1)³) over the follower eigenvalues
  // α²/β; NaN (null in JSON) while α or β is not a positive number, so nothing is compared.
  double ratio = std::numeric_limits<double>::quiet_NaN();
  bool satisfied = false;
  double margin() const { return ratio - bound; }
};

// Theorem 1's facts for one graph a switching topology goes through (engine/switching_graph.h).
struct SwitchingGraphFacts {
  std::vector<std::array<double, 2>> intervals;  // [t_begin, t_end) of each stretch on it
  std::vector<int> inactive_edges;               // indices into /topology/edges
  std::vector<int> inactive_leader_links;        // indices into /topology/leader
  bool spanning_tree = false;
  std::vector<int> unreachable;
  Theorem1Check theorem1;
  std::complex<double> slowest_root;
};

struct SwitchingFacts {
  std::vector<SwitchingGraphFacts> graphs;  // in the order the run first reaches them
  bool truncated = false;                   // the schedule was cut (switching_graph.h)
};

// The scenario keys that void a theorem's guarantee ("plant", "disturbance", "sensing.noise",
// "sensing.delay", "actuation.torque_limit", "topology.active"); empty: it applies.
struct GuaranteesVoided {
  std::vector<std::string> theorem1;  // assumes the exact model, exact undelayed state, fixed graph
  std::vector<std::string> theorem2;  // assumes the region force it asks for acts on the model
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
  std::optional<SwitchingFacts> switching;    // with an `active` topology entry only
  GuaranteesVoided voided;
};

// The spectrum is computed per strongly connected component (graph_spectrum.h); a scenario
// with a component above kMaxSpectrumBlock nodes skips it, and one whose spectrum is not
// resolved in double precision (LaplacianBarSpectrum::resolved) does not report it: the
// eigenvalues stay empty, Theorem 1's bound and the slowest root are NaN (null in JSON) and a
// warning names the block (its size, or its robots, weights and rounding).
// rank_A is always exact from the structure (StructuralRankLaplacianBar).
Diagnostics Diagnose(const Scenario& scenario);

// α and β when they are known (a document that did not parse may lack them).
struct GainsUsed {
  double alpha;
  double beta;
};

// Everything that depends on the graph alone (and on α, β when known): spanning_tree,
// unreachable, rank_A, null_space_dim, eigenvalues, theorem1 and slowest_root, with their
// warnings.
void FillGraphFacts(const Graph& graph, std::optional<GainsUsed> gains, Diagnostics& out);

// With a switching topology: the facts of each graph the run goes through, and a warning for
// each one without a spanning tree rooted at the leader (engine/switching_diagnostics.cc).
void FillSwitchingFacts(const Scenario& scenario, Diagnostics& out);

// Which guarantees the scenario's non-ideal keys void (engine/switching_diagnostics.cc).
GuaranteesVoided CalcGuaranteesVoided(const Scenario& scenario);

}  // namespace guk
