#pragma once

// The immutable model of a run (MuJoCo's mjModel): built once from a scenario. What a live
// `set` may change (gains, region) is kept apart in Controls.

#include <memory>
#include <optional>
#include <vector>

#include "engine/formation_reference.h"
#include "engine/graph.h"
#include "engine/plant.h"
#include "engine/scenario_config.h"
#include "engine/sensing.h"
#include "engine/switching_graph.h"

namespace guk {

struct Model {
  int nodes = 0;  // n + 1, node 0 the leader
  int dof = 0;    // 3(n + 1)
  // L̄ of the controller. Fixed unless the topology switches; then it is the graph of the
  // entries active over the current control interval, replaced only by the simulation's
  // sampling at control instants (engine/switching_graph.h), like the region's held flag.
  Graph graph;
  std::vector<RobotParams> robot_params;  // (n + 1)
  // h_1..h_n and, in reference mode, q₀ʳ: compiled, or a generator's closed form.
  References references;
  LeaderMode leader_mode = LeaderMode::kNetwork;
  Actuation actuation = Actuation::kIdeal;
  bool has_region = false;
  // The robots as they move when they differ from this model (engine/plant.h); nullptr when
  // they do not.
  std::shared_ptr<const Plant> plant;
  // What the controller sees when it is not the exact state (engine/sensing.h); nullptr when
  // it is.
  std::shared_ptr<const Sensing> sensing;
  // The conditions of a switching topology; nullptr when the graph is fixed.
  std::shared_ptr<const SwitchingGraph> switching;

  // The graph the formation error (34) is measured on: every declared entry.
  const Graph& declared_graph() const { return switching ? switching->declared : graph; }
};

// Held between control instants; a live `set` replaces it at the next one.
struct Controls {
  Gains gains;
  std::optional<double> alpha_leader;  // α_L of the leader-path task; α when unset
  std::optional<double> beta_leader;   // β_L; β when unset
  std::optional<RegionConfig> region;

  double AlphaLeader() const { return alpha_leader.value_or(gains.alpha); }
  double BetaLeader() const { return beta_leader.value_or(gains.beta); }

  bool region_enforced() const { return region && region->enforce; }
};

Model BuildModel(const Scenario& scenario);
Controls InitialControls(const Scenario& scenario);

}  // namespace guk
