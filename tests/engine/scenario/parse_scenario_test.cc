#include "engine/scenario/scenario_json.h"
#include "engine/scenario_config.h"

#include <cmath>
#include <numbers>

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include "tests/engine/scenario/scenario_test_util.h"

namespace guk {
namespace {

using scenario_test::ErrorList;
using scenario_test::ErrorsOf;
using scenario_test::json;
using scenario_test::LoadFig3;
using scenario_test::Minimal;
using scenario_test::ParseValid;
using scenario_test::With;
using scenario_test::Without;
using ::testing::HasSubstr;

// ---- The paper's Fig. 3 set-up ----

TEST(ScenarioFig3, ParsesToThePapersNumbers) {
  const Scenario s = ParseValid(LoadFig3());
  EXPECT_EQ(s.version, 1);
  EXPECT_EQ(s.name, "paper-fig3");
  ASSERT_EQ(s.nodes(), 5);
  EXPECT_EQ(s.followers(), 4);
  EXPECT_EQ(s.robots[1].x, -4);
  EXPECT_EQ(s.robots[1].y, 4);
  EXPECT_EQ(s.robots[1].vx, 2);
  EXPECT_EQ(s.robots[1].omega, 0.2);
  EXPECT_DOUBLE_EQ(s.robots[2].theta, std::numbers::pi / 2);
  EXPECT_DOUBLE_EQ(s.robots[4].theta, 3 * std::numbers::pi / 2);
  EXPECT_EQ(s.robots[4].vy, -4);
  for (const RobotInitial& robot : s.robots) {
    EXPECT_EQ(robot.params, (RobotParams{1, 1, 0.05, 0.1}));
  }
  ASSERT_EQ(s.edges.size(), 6u);
  EXPECT_EQ(s.edges[0], (Edge{4, 1, 0.5}));
  EXPECT_EQ(s.edges[5], (Edge{3, 4, 0.3}));
  ASSERT_EQ(s.leader_links.size(), 1u);
  EXPECT_EQ(s.leader_links[0], (LeaderLink{1, 0.8}));
  EXPECT_EQ(s.leader.mode, LeaderMode::kReference);
  EXPECT_EQ(s.leader.q[0], "0.1*t");
  EXPECT_EQ(s.leader.q[1], "3*sin(2*pi*t/300)");
  EXPECT_FALSE(s.leader.alpha.has_value());
  EXPECT_EQ(s.alpha_leader(), 4);
  EXPECT_EQ(s.beta_leader(), 0.5);
  ASSERT_EQ(s.formation.params.size(), 1u);
  EXPECT_EQ(s.formation.params[0].name, "w");
  EXPECT_EQ(s.formation.params[0].value, 0.6);
  ASSERT_EQ(s.formation.lets.size(), 1u);
  EXPECT_EQ(s.formation.lets[0].name, "R");
  EXPECT_EQ(s.formation.lets[0].path, "/formation/let/R");
  ASSERT_EQ(s.formation.h.size(), 4u);
  EXPECT_EQ(s.formation.h[1][0], "R*sin(w*t + pi/2)");
  EXPECT_EQ(s.formation.h_paths[1][0], "/formation/h/1/0");
  EXPECT_EQ(s.formation.h_paths[3][2], "/formation/h/3/2");
  EXPECT_EQ(s.gains, (Gains{4, 0.5, 1, 1}));
  ASSERT_TRUE(s.region.has_value());
  EXPECT_FALSE(s.region->enforce);
  EXPECT_EQ(s.region->outer, (Box{-10, 50, -15, 15}));
  EXPECT_EQ(s.region->inner, (Box{-9.5, 49.5, -14.5, 14.5}));
  EXPECT_EQ(s.sim.t_end, 470);
  EXPECT_EQ(s.sim.dt_out, 0.1);
  EXPECT_EQ(s.sim.control_dt, 0.01);
  EXPECT_EQ(s.sim.actuation, Actuation::kIdeal);
  EXPECT_EQ(s.frame_count(), 4701);
  EXPECT_EQ(s.controls_per_frame(), 10);
}

TEST(ScenarioFig3, RoundTripsThroughJson) {
  const Scenario s = ParseValid(LoadFig3());
  const json written = ScenarioToJson(s);
  EXPECT_EQ(ParseValid(written), s);
  EXPECT_EQ(ParseValid(json::parse(written.dump())), s);  // through text as well
  EXPECT_EQ(ScenarioToJson(ParseValid(written)), written);
}

TEST(ScenarioFig3, EnforcedRegionRejectsNoRobot) {
  const Scenario s = ParseValid(With(LoadFig3(), "/region/enforce", true));
  EXPECT_TRUE(s.region->enforce);
}

// ---- Defaults ----

TEST(ScenarioDefaults, FillEverythingNotGiven) {
  const Scenario s = ParseValid(Minimal());
  EXPECT_EQ(s.name, "scenario");
  EXPECT_EQ(s.title, "");
  ASSERT_EQ(s.nodes(), 3);
  EXPECT_EQ(s.robots[0], RobotInitial{});
  EXPECT_EQ(s.robots[1].x, -1);
  EXPECT_EQ(s.robots[1].y, 0);
  EXPECT_EQ(s.robots[1].theta, 0);
  EXPECT_EQ(s.robots[1].omega, 0);
  EXPECT_EQ(s.robots[2].params, (RobotParams{1, 1, 0.05, 0.1}));
  EXPECT_EQ(s.leader.mode, LeaderMode::kNetwork);
  EXPECT_FALSE(s.region.has_value());
  EXPECT_EQ(s.gains.gamma1, 1);
  EXPECT_EQ(s.gains.gamma2, 1);
  EXPECT_EQ(s.sim.dt_out, 0.1);
  EXPECT_EQ(s.sim.control_dt, 0.01);
  EXPECT_EQ(s.sim.rtol, 1e-8);
  EXPECT_EQ(s.sim.atol, 1e-10);
  EXPECT_EQ(s.sim.actuation, Actuation::kIdeal);
  EXPECT_EQ(s.frame_count(), 101);
  EXPECT_EQ(s.controls_per_frame(), 10);
  EXPECT_TRUE(s.formation.params.empty());
  EXPECT_TRUE(s.formation.lets.empty());
}

TEST(ScenarioDefaults, LeaderObjectMeansReferenceMode) {
  json doc = With(Minimal(), "/leader", {{"q", {"0.1*t", 0, "0"}}, {"alpha", 2}});
  const Scenario s = ParseValid(doc);
  EXPECT_EQ(s.leader.mode, LeaderMode::kReference);
  EXPECT_EQ(s.leader.q[1], "0");  // numbers are taken as expressions
  EXPECT_EQ(s.alpha_leader(), 2);
  EXPECT_EQ(s.beta_leader(), 0.5);
}

TEST(ScenarioDefaults, NetworkModeIgnoresQ) {
  const Scenario s = ParseValid(With(Minimal(), "/leader", {{"mode", "network"}, {"q", 7}}));
  EXPECT_EQ(s.leader.mode, LeaderMode::kNetwork);
}

TEST(ScenarioDefaults, RobotsOverrideSharedParams) {
  json doc = With(Minimal(), "/robots/params", {{"m", 2}, {"d", 0.1}});
  doc["robots"]["initial"][1]["J"] = 3;
  doc["robots"]["initial"][2]["l"] = 0.2;
  doc["title"] = "Three robots";
  doc["description"] = "A leader and two followers";
  const Scenario s = ParseValid(doc);
  EXPECT_EQ(s.robots[0].params, (RobotParams{2, 1, 0.1, 0.1}));
  EXPECT_EQ(s.robots[1].params, (RobotParams{2, 3, 0.1, 0.1}));
  EXPECT_EQ(s.robots[2].params, (RobotParams{2, 1, 0.1, 0.2}));
  EXPECT_EQ(s.title, "Three robots");
  EXPECT_EQ(ParseValid(ScenarioToJson(s)), s);
}

TEST(ScenarioDefaults, NumbersInHBecomeExpressions) {
  const Scenario s = ParseValid(With(Minimal(), "/formation/h", {{-1, 0.5, 0}, {"-2", 1e-3, 2}}));
  EXPECT_EQ(s.formation.h[0], (std::array<std::string, 3>{"-1", "0.5", "0"}));
  EXPECT_EQ(s.formation.h[1], (std::array<std::string, 3>{"-2", "0.001", "2"}));
}

TEST(ScenarioDefaults, FrameCountToleratesRounding) {
  // 0.3 / 0.1 is 2.9999999999999996 in doubles: still frames at 0, 0.1, 0.2, 0.3.
  EXPECT_EQ(ParseValid(With(Minimal(), "/sim/t_end", 0.3)).frame_count(), 4);
  EXPECT_EQ(ParseValid(With(Minimal(), "/sim/t_end", 0.35)).frame_count(), 4);
  json doc = With(With(Minimal(), "/sim/dt_out", 0.05), "/sim/control_dt", 0.001);
  EXPECT_EQ(ParseValid(doc).controls_per_frame(), 50);
}

TEST(ScenarioRoundTrip, KeepsEveryField) {
  json doc = Minimal();
  doc["name"] = "round";
  doc["leader"] = {{"mode", "reference"}, {"q", {"t", "0", "0"}}, {"beta", 3}};
  doc["formation"]["params"] = {{"a", 1.5}, {"b", -2}};
  doc["formation"]["let"] = {{"R", "a*b"}};
  doc["gains"]["gamma2"] = 7;
  doc["region"] = json::parse(R"({"outer": {"x": [-10, 10], "y": [-5, 5]},
                                   "inner": {"x": [-9, 9], "y": [-4, 4]}})");
  doc["sim"] = {{"t_end", 3},   {"dt_out", 0.5}, {"control_dt", 0.25},
                {"rtol", 1e-6}, {"atol", 1e-9},  {"actuation", "wheels"}};
  doc["robots"]["initial"][2]["m"] = 4;
  const Scenario s = ParseValid(doc);
  const Scenario back = ParseValid(json::parse(ScenarioToJson(s).dump()));
  EXPECT_EQ(back, s);
  EXPECT_EQ(back.region->enforce, true);
  EXPECT_EQ(back.sim.actuation, Actuation::kWheels);
  EXPECT_EQ(back.robots[2].params.m, 4);
  EXPECT_EQ(*back.leader.beta, 3);
}

// ---- Document, version, name ----

TEST(ScenarioErrors, DocumentMustBeAnObject) {
  EXPECT_EQ(ErrorsOf(json::array()),
            (ErrorList{{"", "must be a JSON object (a scenario), got an array"}}));
}

TEST(ScenarioErrors, EmptyDocumentListsEveryRequiredField) {
  EXPECT_EQ(ErrorsOf(json::object()), (ErrorList{{"/version", "is required"},
                                                 {"/robots/initial", "is required"},
                                                 {"/formation/h", "is required"},
                                                 {"/gains/alpha", "is required"},
                                                 {"/gains/beta", "is required"},
                                                 {"/sim/t_end", "is required"}}));
}

TEST(ScenarioErrors, Version) {
  EXPECT_EQ(ErrorsOf(With(Minimal(), "/version", 2)),
            (ErrorList{{"/version", "unknown version 2, this build reads version 1"}}));
  EXPECT_EQ(ErrorsOf(With(Minimal(), "/version", "1")),
            (ErrorList{{"/version", "must be an integer, got string \"1\""}}));
  EXPECT_EQ(ErrorsOf(Without(Minimal(), "/version")), (ErrorList{{"/version", "is required"}}));
}

TEST(ScenarioErrors, NameTitleDescription) {
  EXPECT_EQ(ErrorsOf(With(Minimal(), "/name", 3)),
            (ErrorList{{"/name", "must be a string, got number 3"}}));
  EXPECT_EQ(ErrorsOf(With(Minimal(), "/name", "../etc")),
            (ErrorList{{"/name",
                        "must be a non-empty folder name without '/', '\\' or control characters, "
                        "not starting with '.', got \"../etc\""}}));
  EXPECT_EQ(ErrorsOf(With(Minimal(), "/title", false)),
            (ErrorList{{"/title", "must be a string, got false"}}));
  EXPECT_EQ(ErrorsOf(With(Minimal(), "/description", json::array())),
            (ErrorList{{"/description", "must be a string, got an array"}}));
}

// A misspelt key would otherwise fall back to its default without a word.
TEST(ScenarioErrors, UnknownKeysAreErrorsThatListTheValidOnes) {
  EXPECT_EQ(ErrorsOf(With(With(Minimal(), "/colour", "red"), "/sim/speed", 3)),
            (ErrorList{{"/sim/speed",
                        "unknown key, valid: t_end, dt_out, control_dt, rtol, atol, actuation"},
                       {"/colour",
                        "unknown key, valid: version, name, title, description, robots, "
                        "topology, leader, formation, gains, region, sim, constraints, plant, "
                        "disturbance, sensing, actuation"}}));
  EXPECT_EQ(ErrorsOf(With(Minimal(), "/gains/gama1", 2)),
            (ErrorList{{"/gains/gama1", "unknown key, valid: alpha, beta, gamma1, gamma2"}}));
  EXPECT_EQ(ErrorsOf(With(Minimal(), "/robots/initial/1/z", 2)),
            (ErrorList{{"/robots/initial/1/z",
                        "unknown key, valid: x, y, theta, vx, vy, omega, m, J, d, l"}}));
}

// ---- Robots ----

TEST(ScenarioErrors, RobotsInitial) {
  EXPECT_EQ(ErrorsOf(With(Minimal(), "/robots/initial", {{{"x", 1}}})),
            (ErrorList{{"/robots/initial",
                        "has 1 entry, needs at least 2 (the leader first, then the followers)"}}));
  EXPECT_EQ(ErrorsOf(With(Minimal(), "/robots/initial", "many")),
            (ErrorList{{"/robots/initial",
                        "must be an array of robots (the leader first) or {\"generator\": …}, got "
                        "string \"many\""}}));
  EXPECT_EQ(ErrorsOf(With(Minimal(), "/robots", 1)),
            (ErrorList{{"/robots", "must be an object, got number 1"}}));
  EXPECT_EQ(ErrorsOf(With(Minimal(), "/robots/initial/1", 5)),
            (ErrorList{{"/robots/initial/1",
                        "must be an object {x, y, theta, vx, vy, omega}, got number 5"}}));
  EXPECT_EQ(ErrorsOf(With(Minimal(), "/robots/initial/2/theta", "a")),
            (ErrorList{{"/robots/initial/2/theta", "must be a number, got string \"a\""}}));
}

TEST(ScenarioErrors, RobotParamsMustBePositive) {
  EXPECT_EQ(ErrorsOf(With(Minimal(), "/robots/params/m", -1)),
            (ErrorList{{"/robots/params/m", "must be > 0, got -1"}}));
  EXPECT_EQ(ErrorsOf(With(Minimal(), "/robots/params/d", 0)),
            (ErrorList{{"/robots/params/d", "must be > 0, got 0"}}));
  EXPECT_EQ(ErrorsOf(With(Minimal(), "/robots/initial/1/J", 0)),
            (ErrorList{{"/robots/initial/1/J", "must be > 0, got 0"}}));
  EXPECT_EQ(ErrorsOf(With(Minimal(), "/robots/initial/2/l", -0.5)),
            (ErrorList{{"/robots/initial/2/l", "must be > 0, got -0.5"}}));
  EXPECT_EQ(ErrorsOf(With(Minimal(), "/robots/params", {1, 2})),
            (ErrorList{{"/robots/params", "must be an object {m, J, d, l}, got an array"}}));
}

TEST(ScenarioErrors, RobotCountLimit) {
  ScenarioLimits limits;
  limits.max_robots = 2;
  EXPECT_EQ(ErrorsOf(Minimal(), limits),
            (ErrorList{{"/robots/initial", "has 3 robots, the limit is 2"}}));
}

// ---- Topology ----

TEST(ScenarioErrors, EdgeEndpoints) {
  json doc = With(Minimal(), "/topology/edges", json::parse(R"([{"from": 2, "to": 2, "weight": 1},
                                  {"from": 1, "to": 0, "weight": 1},
                                  {"from": 3, "to": 1, "weight": 1},
                                  {"from": 1, "to": 5, "weight": 1},
                                  {"from": -1, "to": 1, "weight": 1},
                                  {"from": 1.5, "to": 2, "weight": 1},
                                  {"from": 1, "to": 2, "weight": 1}])"));
  EXPECT_EQ(
      ErrorsOf(doc),
      (ErrorList{{"/topology/edges/0/to", "is 2, the same as from: a robot does not hear itself"},
                 {"/topology/edges/1/to",
                  "is 0, but the leader hears nobody: to must be a follower id in 1..2"},
                 {"/topology/edges/2/from", "must be a node id in 0..2, got 3"},
                 {"/topology/edges/3/to", "must be a follower id in 1..2, got 5"},
                 {"/topology/edges/4/from", "must be a node id in 0..2, got -1"},
                 {"/topology/edges/5/from", "must be an integer, got number 1.5"}}));
}

TEST(ScenarioErrors, WeightsWhoseSumOverflowsAreRefusedAtTheEntryThatOverflows) {
  // Robot 1 hears robot 2 and the leader with 1e308 each: l̄_11 = 2e308 is not a double.
  json doc = With(Minimal(), "/topology/edges", json::parse(R"([{"from": 1, "to": 2, "weight": 1},
                                  {"from": 2, "to": 1, "weight": 1e308},
                                  {"from": 0, "to": 1, "weight": 1e308}])"));
  ErrorList errors = ErrorsOf(doc);
  ASSERT_EQ(errors.size(), 1u) << ::testing::PrintToString(errors);
  EXPECT_EQ(errors[0].first, "/topology/edges/2/weight");
  EXPECT_THAT(errors[0].second,
              HasSubstr("the weights robot 1 hears add up to more than the largest double"));
  EXPECT_THAT(errors[0].second, HasSubstr("l̄_ii = Σ_j a_ij + b_i0 of i = 1 overflows"));

  // Robot 1 heard by robots 2 and 3 with 1e308 each: its column sum η_1 overflows.
  doc = With(Minimal(), "/robots/initial", json::parse(R"([{}, {"x": -1}, {"x": -2}, {"x": -3}])"));
  doc["formation"]["h"].push_back({"-3", "0", "0"});
  doc = With(doc, "/topology/edges", json::parse(R"([{"from": 1, "to": 2, "weight": 1e308},
                                  {"from": 1, "to": 3, "weight": 1e308}])"));
  errors = ErrorsOf(doc);
  ASSERT_EQ(errors.size(), 1u) << ::testing::PrintToString(errors);
  EXPECT_EQ(errors[0].first, "/topology/edges/1/weight");
  EXPECT_THAT(errors[0].second, HasSubstr("η_j = Σ_i l̄_ij (29) of j = 1 overflows"));

  // A generated topology's weights are its generator's fields: in a ring of 1e308, robot 1
  // hears robot 2 and then the leader with 1e308 each.
  doc = Minimal();
  doc["topology"] = json::parse(R"({"generator": {"kind": "ring", "weight": 1e308,
                                                   "leader_weight": 1e308}})");
  errors = ErrorsOf(doc);
  ASSERT_EQ(errors.size(), 1u) << ::testing::PrintToString(errors);
  EXPECT_EQ(errors[0].first, "/topology/generator/leader_weight");
}

TEST(ScenarioErrors, EdgeWeightAndDuplicates) {
  json doc = With(Minimal(), "/topology/edges", json::parse(R"([{"from": 1, "to": 2, "weight": 1},
                                  {"from": 0, "to": 2, "weight": 1},
                                  {"from": 2, "to": 1, "weight": 1},
                                  {"from": 2, "to": 1, "weight": -1},
                                  {"from": 1, "to": 2, "weight": 2},
                                  {"from": 1, "to": 2},
                                  {"from": 0, "to": 1, "weight": "heavy"},
                                  [1, 2]])"));
  EXPECT_EQ(
      ErrorsOf(doc),
      (ErrorList{{"/topology/edges/3/weight", "must be > 0, got -1"},
                 {"/topology/edges/3", "repeats the pair from 2 to 1 of /topology/edges/2"},
                 {"/topology/edges/4", "repeats the pair from 1 to 2 of /topology/edges/0"},
                 {"/topology/edges/5/weight", "is required"},
                 {"/topology/edges/5", "repeats the pair from 1 to 2 of /topology/edges/0"},
                 {"/topology/edges/6/weight", "must be a number, got string \"heavy\""},
                 {"/topology/edges/7", "must be an object {from, to, weight}, got an array"}}));
  EXPECT_EQ(ErrorsOf(With(Minimal(), "/topology/edges", "ring")),
            (ErrorList{{"/topology/edges",
                        "must be an array of {from, to, weight}, got string "
                        "\"ring\""}}));
}

TEST(ScenarioErrors, LeaderLinks) {
  json doc = With(Minimal(), "/topology/leader",
                  json::parse(R"([{"to": 1, "weight": 1}, {"to": 0, "weight": 1},
                                  {"to": 3, "weight": 1}, {"to": 1, "weight": 2},
                                  {"to": 2, "weight": 0}, {"weight": 1}])"));
  EXPECT_EQ(ErrorsOf(doc),
            (ErrorList{{"/topology/leader/1/to",
                        "is 0, but the leader hears nobody: to must be a follower id in 1..2"},
                       {"/topology/leader/2/to", "must be a follower id in 1..2, got 3"},
                       {"/topology/leader/3", "repeats the link to 1 of /topology/leader/0"},
                       {"/topology/leader/4/weight", "must be > 0, got 0"},
                       {"/topology/leader/5/to", "is required"}}));
}

TEST(ScenarioErrors, SpanningTreeRootedAtTheLeader) {
  json doc = LoadFig3();
  doc["topology"]["leader"][0]["to"] = 3;  // 3 ↔ 2 hear each other, nobody hears 1 or 4 from them
  doc["topology"]["edges"] = json::parse(R"([{"from": 4, "to": 1, "weight": 0.5},
                                             {"from": 3, "to": 2, "weight": 0.3},
                                             {"from": 2, "to": 3, "weight": 0.3},
                                             {"from": 1, "to": 4, "weight": 0.5}])");
  EXPECT_EQ(ErrorsOf(doc),
            (ErrorList{{"/topology",
                        "no spanning tree rooted at the leader: nodes 1, 4 are unreachable"}}));
  EXPECT_EQ(ErrorsOf(Without(Minimal(), "/topology/edges")),
            (ErrorList{{"/topology",
                        "no spanning tree rooted at the leader: node 2 is "
                        "unreachable"}}));
  EXPECT_EQ(ErrorsOf(Without(Minimal(), "/topology")),
            (ErrorList{{"/topology",
                        "no spanning tree rooted at the leader: nodes 1, 2 are "
                        "unreachable"}}));
}

// ---- Leader ----

TEST(ScenarioErrors, LeaderModeAndPath) {
  EXPECT_EQ(ErrorsOf(With(Minimal(), "/leader", {{"mode", "follow"}})),
            (ErrorList{{"/leader/mode", "unknown mode \"follow\", valid: reference, network"}}));
  EXPECT_EQ(ErrorsOf(With(Minimal(), "/leader", {{"mode", 1}})),
            (ErrorList{{"/leader/mode", "must be a string, got number 1"}}));
  EXPECT_EQ(ErrorsOf(With(Minimal(), "/leader", json::object())),
            (ErrorList{{"/leader/q",
                        "is required in reference mode: [x, y, θ] of the leader's "
                        "path as expressions of t"}}));
  EXPECT_EQ(ErrorsOf(With(Minimal(), "/leader", {{"q", {"t", "0"}}})),
            (ErrorList{{"/leader/q",
                        "must be an array of 3 expressions [x, y, θ], got 2 "
                        "entries"}}));
  EXPECT_EQ(
      ErrorsOf(With(Minimal(), "/leader", {{"q", {"t", "0", json::object()}}})),
      (ErrorList{{"/leader/q/2", "must be an expression string or a number, got an object"}}));
  EXPECT_EQ(ErrorsOf(With(Minimal(), "/leader", {{"mode", "network"}, {"alpha", 0}, {"beta", -2}})),
            (ErrorList{{"/leader/alpha", "must be > 0, got 0"},
                       {"/leader/beta", "must be > 0, got -2"}}));
  EXPECT_EQ(ErrorsOf(With(Minimal(), "/leader", "reference")),
            (ErrorList{{"/leader", "must be an object, got string \"reference\""}}));
}

// ---- Formation ----

TEST(ScenarioErrors, FormationHShape) {
  json doc = LoadFig3();
  doc["formation"]["h"].erase(3);
  EXPECT_EQ(ErrorsOf(doc),
            (ErrorList{{"/formation/h", "has 3 entries, expected 4 (one per follower)"}}));
  EXPECT_EQ(ErrorsOf(With(Minimal(), "/formation/h/1", {"1", "2"})),
            (ErrorList{{"/formation/h/1",
                        "must be an array of 3 expressions [x, y, θ], got 2 "
                        "entries"}}));
  EXPECT_EQ(ErrorsOf(With(Minimal(), "/formation/h/0", "R")),
            (ErrorList{{"/formation/h/0",
                        "must be an array of 3 expressions [x, y, θ], got "
                        "string \"R\""}}));
  EXPECT_EQ(ErrorsOf(With(Minimal(), "/formation/h/1/2", true)),
            (ErrorList{{"/formation/h/1/2",
                        "must be an expression string or a number, got "
                        "true"}}));
  EXPECT_EQ(ErrorsOf(With(Minimal(), "/formation/h", 4)),
            (ErrorList{{"/formation/h",
                        "must be an array of [x, y, θ] per follower or "
                        "{\"generator\": …}, got number 4"}}));
}

TEST(ScenarioErrors, FormationParamsAndLets) {
  EXPECT_EQ(ErrorsOf(With(LoadFig3(), "/formation/params/w", "0.6")),
            (ErrorList{{"/formation/params/w", "must be a number, got string \"0.6\""}}));
  EXPECT_EQ(
      ErrorsOf(With(LoadFig3(), "/formation/let/R", json::array())),
      (ErrorList{{"/formation/let/R", "must be an expression string or a number, got an array"}}));
  EXPECT_EQ(ErrorsOf(With(Minimal(), "/formation/params", {1})),
            (ErrorList{{"/formation/params", "must be an object {name: number}, got an array"}}));
  EXPECT_EQ(ErrorsOf(With(Minimal(), "/formation/let", "R = 2")),
            (ErrorList{
                {"/formation/let", "must be an object {name: expression}, got string \"R = 2\""}}));
  // A let may be a plain number.
  const Scenario s = ParseValid(With(LoadFig3(), "/formation/let/R", 4));
  EXPECT_EQ(s.formation.lets[0].source, "4");
}

TEST(ScenarioErrors, ExpressionErrorsCarryTheirPointer) {
  json doc = LoadFig3();
  doc["formation"]["h"][1][0] = "R*sin(q*t)";
  doc["leader"]["q"][1] = "3*sin(2*pi*t/T)";
  const ErrorList errors = ErrorsOf(doc);
  ASSERT_EQ(errors.size(), 2u) << ::testing::PrintToString(errors);
  EXPECT_EQ(errors[0].first, "/leader/q/1");
  EXPECT_THAT(errors[0].second, HasSubstr("unknown name 'T'"));
  EXPECT_EQ(errors[1].first, "/formation/h/1/0");
  EXPECT_THAT(errors[1].second, HasSubstr("unknown name 'q'"));
  EXPECT_THAT(errors[1].second, HasSubstr("col "));

  const ErrorList let_errors = ErrorsOf(With(LoadFig3(), "/formation/let/R", "4 + z"));
  ASSERT_EQ(let_errors.size(), 1u) << ::testing::PrintToString(let_errors);
  EXPECT_EQ(let_errors[0].first, "/formation/let/R");
  EXPECT_THAT(let_errors[0].second, HasSubstr("unknown name 'z'"));
}

TEST(ScenarioErrors, NetworkLeaderQIsNotCompiled) {
  json doc = With(LoadFig3(), "/leader/mode", "network");
  doc["leader"]["q"][0] = "nonsense_name";
  EXPECT_EQ(ErrorsOf(doc), ErrorList{});
}

// ---- Gains ----

TEST(ScenarioErrors, Gains) {
  json doc = With(With(Minimal(), "/gains/alpha", -1), "/gains/gamma1", 0);
  doc["gains"].erase("beta");
  doc["gains"]["gamma2"] = "1";
  EXPECT_EQ(ErrorsOf(doc), (ErrorList{{"/gains/alpha", "must be > 0, got -1"},
                                      {"/gains/beta", "is required"},
                                      {"/gains/gamma1", "must be > 0, got 0"},
                                      {"/gains/gamma2", "must be a number, got string \"1\""}}));
}

// ---- Region ----

json WithRegion(json doc, bool enforce) {
  doc["region"] = json::parse(R"({"outer": {"x": [-10, 50], "y": [-15, 15]},
                                   "inner": {"x": [-9.5, 49.5], "y": [-14.5, 14.5]}})");
  doc["region"]["enforce"] = enforce;
  return doc;
}

TEST(ScenarioErrors, RegionBoxes) {
  EXPECT_EQ(ErrorsOf(With(Minimal(), "/region", json::object())),
            (ErrorList{{"/region/outer", "is required"}, {"/region/inner", "is required"}}));
  json doc = WithRegion(Minimal(), true);
  doc["region"]["outer"]["x"] = {5, 5};
  doc["region"]["outer"]["y"] = 3;
  doc["region"]["inner"]["x"] = {0, 1, 2};
  doc["region"]["inner"]["y"] = {0, "1"};
  EXPECT_EQ(ErrorsOf(doc),
            (ErrorList{{"/region/outer/x", "must have lo < hi, got [5, 5]"},
                       {"/region/outer/y", "must be [lo, hi], got number 3"},
                       {"/region/inner/x", "must be [lo, hi], got 3 entries"},
                       {"/region/inner/y/1", "must be a number, got string \"1\""}}));
  EXPECT_EQ(ErrorsOf(With(WithRegion(Minimal(), true), "/region/enforce", "yes")),
            (ErrorList{{"/region/enforce", "must be true or false, got string \"yes\""}}));
  EXPECT_EQ(ErrorsOf(With(WithRegion(Minimal(), true), "/region/inner", {1, 2})),
            (ErrorList{{"/region/inner",
                        "must be an object {\"x\": [lo, hi], \"y\": [lo, hi]}, got an array"}}));
}

TEST(ScenarioErrors, InnerBoxStrictlyInsideOuter) {
  json doc = WithRegion(Minimal(), true);
  doc["region"]["inner"]["x"] = {-11, 49.5};
  doc["region"]["inner"]["y"] = {-14.5, 15};
  EXPECT_EQ(ErrorsOf(doc), (ErrorList{{"/region/inner/x",
                                       "must lie strictly inside the outer box's x range "
                                       "[-10, 50], got [-11, 49.5]"},
                                      {"/region/inner/y",
                                       "must lie strictly inside the outer box's y range "
                                       "[-15, 15], got [-14.5, 15]"}}));
}

TEST(ScenarioErrors, EnforcedRegionNeedsEveryRobotInside) {
  json doc = WithRegion(Minimal(), true);
  doc["robots"]["initial"][2]["x"] = 51;
  doc["robots"]["initial"][1]["y"] = -15;  // on the boundary is outside
  EXPECT_EQ(ErrorsOf(doc), (ErrorList{{"/robots/initial/1",
                                       "starts at (-1, -15), outside the outer box "
                                       "x∈[-10,50], y∈[-15,15] of the enforced region"},
                                      {"/robots/initial/2",
                                       "starts at (51, 0), outside the outer box "
                                       "x∈[-10,50], y∈[-15,15] of the enforced region"}}));
  doc["region"]["enforce"] = false;  // kept for drawing and breach metrics only
  EXPECT_EQ(ErrorsOf(doc), ErrorList{});
}

// ---- Sim ----

TEST(ScenarioErrors, SimRanges) {
  json doc = Minimal();
  doc["sim"] = {{"t_end", 0}, {"dt_out", -0.1}, {"control_dt", "fast"},
                {"rtol", 0},  {"atol", -1},     {"actuation", "magic"}};
  EXPECT_EQ(ErrorsOf(doc),
            (ErrorList{{"/sim/t_end", "must be > 0, got 0"},
                       {"/sim/dt_out", "must be > 0, got -0.1"},
                       {"/sim/control_dt", "must be a number, got string \"fast\""},
                       {"/sim/rtol", "must be > 0, got 0"},
                       {"/sim/atol", "must be > 0, got -1"},
                       {"/sim/actuation", "unknown actuation \"magic\", valid: ideal, wheels"}}));
  EXPECT_EQ(ParseValid(With(Minimal(), "/sim/actuation", "wheels")).sim.actuation,
            Actuation::kWheels);
}

TEST(ScenarioErrors, ControlStepDividesFrameStep) {
  EXPECT_EQ(ErrorsOf(With(Minimal(), "/sim/control_dt", 0.2)),
            (ErrorList{{"/sim/control_dt", "must be ≤ dt_out (0.1), got 0.2"}}));
  EXPECT_EQ(ErrorsOf(With(Minimal(), "/sim/control_dt", 0.03)),
            (ErrorList{{"/sim/control_dt",
                        "must divide dt_out (0.1) into a whole number of control steps, got 0.03 "
                        "(dt_out/control_dt = 3.3333333333333335)"}}));
  EXPECT_EQ(ErrorsOf(With(Minimal(), "/sim/dt_out", 0.005)),  // the default control_dt is 0.01
            (ErrorList{{"/sim/control_dt", "must be ≤ dt_out (0.005), got 0.01"}}));
  const Scenario s = ParseValid(With(Minimal(), "/sim/control_dt", 0.1));
  EXPECT_EQ(s.controls_per_frame(), 1);
  // 0.3 / 0.1 = 2.9999999999999996: an integer within the 1e-9 relative tolerance.
  json doc = With(With(Minimal(), "/sim/dt_out", 0.3), "/sim/control_dt", 0.1);
  EXPECT_EQ(ParseValid(doc).controls_per_frame(), 3);
}

TEST(ScenarioErrors, RobotFramesLimit) {
  json doc = With(LoadFig3(), "/sim/dt_out", 0.5);
  doc["sim"]["t_end"] = 6e6 - 0.5;  // 12 000 000 frames × 5 robots
  EXPECT_EQ(ErrorsOf(doc), (ErrorList{{"/sim",
                                       "5 robots × 12000000 frames = 60000000 "
                                       "robot-frames, the limit is 50000000: raise dt_out "
                                       "or shorten t_end"}}));
  doc["sim"]["t_end"] = 5e6 - 0.5;  // exactly 5e7 robot-frames
  EXPECT_EQ(ErrorsOf(doc), ErrorList{});
}

// ---- Several errors at once, in document order ----

TEST(ScenarioErrors, AllErrorsAreReportedInDocumentOrder) {
  json doc = LoadFig3();
  doc["sim"]["dt_out"] = 0;
  doc["gains"]["beta"] = -1;
  doc["topology"]["edges"][3]["weight"] = -1;
  doc["robots"]["initial"][2]["x"] = "left";
  doc["version"] = 2;
  doc["region"]["enforce"] = true;
  doc["robots"]["initial"][4]["x"] = 51;
  doc["formation"]["h"][0] = {"1", "2"};
  EXPECT_EQ(ErrorsOf(doc),
            (ErrorList{{"/version", "unknown version 2, this build reads version 1"},
                       {"/robots/initial/2/x", "must be a number, got string \"left\""},
                       {"/robots/initial/4",
                        "starts at (51, -4), outside the outer box "
                        "x∈[-10,50], y∈[-15,15] of the enforced region"},
                       {"/topology/edges/3/weight", "must be > 0, got -1"},
                       {"/formation/h/0",
                        "must be an array of 3 expressions [x, y, θ], got 2 "
                        "entries"},
                       {"/gains/beta", "must be > 0, got -1"},
                       {"/sim/dt_out", "must be > 0, got 0"}}));
  EXPECT_FALSE(ParseScenario(doc).scenario.has_value());
}

TEST(ScenarioErrors, LongStringsAreCutBetweenCharacters) {
  std::string thetas;
  for (int i = 0; i < 30; ++i) thetas += "θ";  // two bytes each
  std::string shown;
  for (int i = 0; i < 18; ++i) shown += "θ";
  EXPECT_EQ(ErrorsOf(With(Minimal(), "/sim/t_end", thetas)),
            (ErrorList{{"/sim/t_end", "must be a number, got string \"" + shown + "...\""}}));
  // Invalid UTF-8 (possible in a document built in memory) is replaced, not thrown on.
  EXPECT_EQ(ErrorsOf(With(Minimal(), "/sim/t_end", std::string("\xff"))),
            (ErrorList{{"/sim/t_end", "must be a number, got string \"\xEF\xBF\xBD\""}}));
}

TEST(ScenarioErrors, PointersEscapeNames) {
  json doc = LoadFig3();
  doc["formation"]["params"]["a/b~c"] = "x";
  EXPECT_EQ(ErrorsOf(doc),
            (ErrorList{{"/formation/params/a~1b~0c", "must be a number, got string \"x\""}}));
}

}  // namespace
}  // namespace guk
