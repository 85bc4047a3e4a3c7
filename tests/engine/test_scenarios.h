#pragma once

// Scenarios built in code for the engine tests: random directed graphs with a spanning tree
// rooted at the leader, random states.

#include <cmath>
#include <random>
#include <string>

#include "engine/scenario_config.h"

namespace guk::testing {

// n followers; each follower i ≥ 1 hears one earlier node (a spanning tree rooted at 0) plus
// extra random edges; h_i are smooth time functions that differ per robot.
inline Scenario RandomScenario(int followers, std::mt19937_64& rng, bool reference_leader) {
  std::uniform_real_distribution<double> weight(0.2, 2.0);
  std::uniform_real_distribution<double> unit(-1.0, 1.0);
  Scenario s;
  s.name = "random";
  s.robots.resize(followers + 1);
  for (auto& r : s.robots) {
    r.x = 5 * unit(rng);
    r.y = 5 * unit(rng);
    r.theta = 3 * unit(rng);
    r.vx = unit(rng);
    r.vy = unit(rng);
    r.omega = unit(rng);
    r.params = {1.0 + 0.5 * unit(rng), 1.0 + 0.5 * unit(rng), 0.05, 0.1};
  }
  for (int i = 1; i <= followers; ++i) {
    const int parent = std::uniform_int_distribution<int>(0, i - 1)(rng);
    if (parent == 0) {
      s.leader_links.push_back({i, weight(rng)});
    } else {
      s.edges.push_back({parent, i, weight(rng)});
    }
  }
  for (int extra = 0; extra < followers; ++extra) {
    const int from = std::uniform_int_distribution<int>(1, followers)(rng);
    const int to = std::uniform_int_distribution<int>(1, followers)(rng);
    if (from == to) continue;
    bool duplicate = false;
    for (const Edge& e : s.edges) duplicate = duplicate || (e.from == from && e.to == to);
    if (!duplicate) s.edges.push_back({from, to, weight(rng)});
  }
  for (int i = 1; i <= followers; ++i) {
    const std::string phase = std::to_string(0.7 * i);
    s.formation.h.push_back({"(3 + sin(0.2*t))*sin(0.5*t + " + phase + ")",
                             "(3 + sin(0.2*t))*cos(0.5*t + " + phase + ")", "0.5*t + " + phase});
  }
  if (reference_leader) {
    s.leader.mode = LeaderMode::kReference;
    s.leader.q = {"0.3*t", "2*sin(0.1*t)", "0.2*cos(t)"};
  }
  s.gains = {2.0 + unit(rng), 1.0 + 0.5 * unit(rng), 1.5, 0.7};
  s.sim.t_end = 1.0;
  return s;
}

inline RegionConfig TestRegion() {
  return RegionConfig{true, Box{-10, 50, -15, 15}, Box{-9.5, 49.5, -14.5, 14.5}};
}

}  // namespace guk::testing
