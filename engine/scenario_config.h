#pragma once

// Scenario version 1 (DESIGN §3) as plain config structs with defaults, what the numerics read.
// Reading them from JSON (every rule checked, each violation under the JSON pointer of the
// field) and writing them back is engine/scenario/scenario_json.h; this header does not need
// the JSON library.

#include <array>
#include <optional>
#include <string>
#include <vector>

#include "engine/constraint_config.h"
#include "engine/expr/expr.h"
#include "engine/robustness_config.h"

namespace guk {

struct RobotParams {
  double m = 1.0;        // mass
  double inertia = 1.0;  // J, central moment of inertia
  double d = 0.05;       // wheel radius
  double l = 0.1;        // distance from the wheel axis to the centre

  friend bool operator==(const RobotParams&, const RobotParams&) = default;
};

struct RobotInitial {
  double x = 0, y = 0, theta = 0;
  double vx = 0, vy = 0, omega = 0;
  RobotParams params;

  friend bool operator==(const RobotInitial&, const RobotInitial&) = default;
};

struct Edge {
  int from = 0;  // j: the node heard
  int to = 0;    // i: the node that hears (a_ij > 0)
  double weight = 0;

  friend bool operator==(const Edge&, const Edge&) = default;
};

struct LeaderLink {
  int to = 0;  // i with b_i0 > 0
  double weight = 0;

  friend bool operator==(const LeaderLink&, const LeaderLink&) = default;
};

enum class LeaderMode { kReference, kNetwork };

struct LeaderConfig {
  LeaderMode mode = LeaderMode::kNetwork;
  std::array<std::string, 3> q;  // q0ʳ(t) = (x, y, θ), reference mode only
  std::optional<double> alpha;   // α_L; defaults to gains.alpha
  std::optional<double> beta;    // β_L; defaults to gains.beta

  friend bool operator==(const LeaderConfig&, const LeaderConfig&) = default;
};

enum class FormationShape { kCircle, kLine, kGrid };

// formation.h.generator as written (README "Scenario generators"). Kept rather than expanded to
// 3n expression strings: the engine evaluates its few expressions once per call and each
// robot's h_i in closed form (engine/formation_reference.h), with the very doubles the expanded
// strings would give (FormationGeneratorText in engine/scenario/generators.h writes those).
// Every expression sees the formation's params and lets.
struct FormationGenerator {
  FormationShape shape = FormationShape::kCircle;
  int followers = 0;                          // n
  std::string radius;                         // circle: R
  std::string angular_velocity = "0";         // circle: ω, φ_i = ω t + phase + 2π(i−1)/n
  std::string phase = "0";                    // circle
  std::string spacing = "1";                  // line, grid
  std::string theta = "0";                    // line, grid: h_i,θ
  std::array<double, 2> direction = {-1, 0};  // line: unit vector
  long long columns = 1;                      // grid
  std::string path;                           // JSON pointer of the generator object

  friend bool operator==(const FormationGenerator&, const FormationGenerator&) = default;
};

struct FormationConfig {
  std::vector<NamedValue> params;
  std::vector<NamedSource> lets;                    // path of each is /formation/let/NAME
  std::vector<std::array<std::string, 3>> h;        // h_1..h_n (h_0 = 0); empty with a generator
  std::vector<std::array<std::string, 3>> h_paths;  // JSON pointer of each h entry
  std::optional<FormationGenerator> generator;      // h given by a generator

  // Same params, lets (name and source) and h, a generator compared by the h it expands to;
  // the JSON pointers are where the text came from, not what it says, so they are left out.
  friend bool operator==(const FormationConfig& a, const FormationConfig& b);
};

struct Gains {
  double alpha = 0;
  double beta = 0;
  double gamma1 = 1;
  double gamma2 = 1;

  friend bool operator==(const Gains&, const Gains&) = default;
};

struct Box {
  double x_lo = 0, x_hi = 0;
  double y_lo = 0, y_hi = 0;
  // The closed box (the inner box's test); strictly inside the outer one is InsideOuterBox
  // (engine/region_geometry.h).
  bool Contains(double x, double y) const {
    return x_lo <= x && x <= x_hi && y_lo <= y && y <= y_hi;
  }

  friend bool operator==(const Box&, const Box&) = default;
};

struct RegionConfig {
  bool enforce = true;
  Box outer;  // x_o, x_f, y_o, y_f: the constraint (44)
  Box inner;  // x_b, x_c, y_b, y_c: the region force acts once a robot leaves it

  friend bool operator==(const RegionConfig&, const RegionConfig&) = default;
};

enum class Actuation { kIdeal, kWheels };

struct SimConfig {
  double t_end = 0;
  double dt_out = 0.1;
  double control_dt = 0.01;
  double rtol = 1e-8;
  double atol = 1e-10;
  Actuation actuation = Actuation::kIdeal;

  friend bool operator==(const SimConfig&, const SimConfig&) = default;
};

struct ScenarioLimits {
  ExprLimits expr;
  int max_robots = 100000;
  double max_robot_frames = 5e7;  // (n+1) × frames per run
  // t_end / control_dt: the region's on/off is decided at each, so a run of 10¹⁵ would never
  // end; 10⁸ is 11 days of simulated time at the default 0.01 s.
  double max_control_instants = 1e8;
};

struct Scenario {
  int version = 1;
  std::string name = "scenario";
  std::string title;                 // optional, for people (preset lists, the browser)
  std::string description;           // optional
  std::vector<RobotInitial> robots;  // [0] is the leader; n + 1 entries
  std::vector<Edge> edges;
  std::vector<LeaderLink> leader_links;
  // The `active` of each topology entry, a condition in t (engine/expr/condition.h): entry k of
  // edges (of leader_links) is in L̄ over the control intervals whose instant it holds at, ""
  // always. Both empty when no entry has one, else as long as their lists.
  std::vector<std::string> edge_active, leader_link_active;
  LeaderConfig leader;
  FormationConfig formation;
  Gains gains;
  std::optional<RegionConfig> region;
  SimConfig sim;
  // Constraints given as data (engine/constraint_config.h); empty: the paper's stack alone.
  std::vector<ConstraintConfig> constraints;
  // Robots that differ from the model (engine/robustness_config.h); neutral when absent.
  std::optional<PlantConfig> plant;
  std::optional<DisturbanceConfig> disturbance;
  std::optional<SensingConfig> sensing;
  ActuationConfig actuation;

  int followers() const { return static_cast<int>(robots.size()) - 1; }  // n
  int nodes() const { return static_cast<int>(robots.size()); }          // n + 1
  double alpha_leader() const { return leader.alpha.value_or(gains.alpha); }
  double beta_leader() const { return leader.beta.value_or(gains.beta); }
  // Frames at k·dt_out for k = 0..frame_count()-1.
  long frame_count() const;
  // Control instants per frame interval (dt_out / control_dt).
  long controls_per_frame() const;

  friend bool operator==(const Scenario&, const Scenario&) = default;
};

struct ValidationError {
  std::string path;  // JSON pointer, "" for the whole document
  std::string message;
};

}  // namespace guk
