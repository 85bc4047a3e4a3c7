#include "engine/scenario/generators.h"
#include "engine/scenario/scenario_json.h"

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
using ::testing::HasSubstr;

// Minimal() with n followers in a row, each h_i = (-i, 0, 0), and the given topology.
json WithFollowers(int n, json topology) {
  json doc = Minimal();
  doc["robots"]["initial"] = {{"generator", {{"kind", "line"}, {"followers", n}}}};
  doc["formation"]["h"] = {{"generator", {{"kind", "line"}}}};
  doc["topology"] = std::move(topology);
  return doc;
}

json TopologyGenerator(json generator) { return {{"generator", std::move(generator)}}; }

// ---- Topology ----

TEST(TopologyGenerator, RingEqualsTheHandWrittenRing) {
  const Scenario generated = ParseValid(WithFollowers(4, TopologyGenerator({{"kind", "ring"}})));
  json hand = WithFollowers(4, json::parse(R"({
    "edges": [{"from": 4, "to": 1, "weight": 1}, {"from": 1, "to": 2, "weight": 1},
              {"from": 2, "to": 3, "weight": 1}, {"from": 3, "to": 4, "weight": 1}],
    "leader": [{"to": 1, "weight": 1}]})"));
  EXPECT_EQ(generated, ParseValid(hand));
  EXPECT_EQ(generated.edges[0], (Edge{4, 1, 1}));
}

TEST(TopologyGenerator, ChainStarAndWeights) {
  const Scenario chain = ParseValid(WithFollowers(
      3, TopologyGenerator({{"kind", "chain"}, {"weight", 0.5}, {"leader_weight", 2}})));
  EXPECT_EQ(chain.edges, (std::vector<Edge>{{1, 2, 0.5}, {2, 3, 0.5}}));
  EXPECT_EQ(chain.leader_links, (std::vector<LeaderLink>{{1, 2}}));

  const Scenario star = ParseValid(WithFollowers(4, TopologyGenerator({{"kind", "star"}})));
  EXPECT_EQ(star.edges, (std::vector<Edge>{{1, 2, 1}, {1, 3, 1}, {1, 4, 1}}));

  const Scenario all =
      ParseValid(WithFollowers(3, TopologyGenerator({{"kind", "chain"}, {"leader", "all"}})));
  EXPECT_EQ(all.leader_links, (std::vector<LeaderLink>{{1, 1}, {2, 1}, {3, 1}}));

  const Scenario some =
      ParseValid(WithFollowers(3, TopologyGenerator({{"kind", "star"}, {"leader", {3, 1}}})));
  EXPECT_EQ(some.leader_links, (std::vector<LeaderLink>{{3, 1}, {1, 1}}));
}

TEST(TopologyGenerator, BidirectionalAddsEveryReverseEdgeOnce) {
  const Scenario chain =
      ParseValid(WithFollowers(3, TopologyGenerator({{"kind", "chain"}, {"bidirectional", true}})));
  EXPECT_EQ(chain.edges, (std::vector<Edge>{{2, 1, 1}, {1, 2, 1}, {3, 2, 1}, {2, 3, 1}}));
  // With two followers the ring already holds both directions.
  const Scenario ring =
      ParseValid(WithFollowers(2, TopologyGenerator({{"kind", "ring"}, {"bidirectional", true}})));
  EXPECT_EQ(ring.edges, (std::vector<Edge>{{2, 1, 1}, {1, 2, 1}}));
  const Scenario single = ParseValid(WithFollowers(1, TopologyGenerator({{"kind", "ring"}})));
  EXPECT_TRUE(single.edges.empty());
}

TEST(TopologyGenerator, TreeIsASeededSpanningTree) {
  auto tree = [](int seed, json leader = {1}) {
    return ParseValid(WithFollowers(
        30, TopologyGenerator({{"kind", "tree"}, {"seed", seed}, {"leader", std::move(leader)}})));
  };
  const Scenario a = tree(7);
  EXPECT_EQ(a, tree(7));  // deterministic
  EXPECT_NE(a.edges, tree(8).edges);
  // Every follower but the leader's listener hears exactly one node: n − 1 edges, and the
  // parse found no unreachable node.
  EXPECT_EQ(a.edges.size(), 29u);
  std::vector<int> heard(31, 0);
  for (const Edge& e : a.edges) ++heard[e.to];
  for (int i = 2; i <= 30; ++i) EXPECT_EQ(heard[i], 1) << i;
  EXPECT_EQ(heard[1], 0);
  const Scenario two_roots = tree(7, {5, 9});
  EXPECT_EQ(two_roots.edges.size(), 28u);
}

TEST(TopologyGenerator, TreeIsPinned) {
  // The expansion is part of the format: a stored scenario must expand the same everywhere.
  const Scenario s = ParseValid(
      WithFollowers(6, TopologyGenerator({{"kind", "tree"}, {"seed", 42}, {"weight", 2}})));
  EXPECT_EQ(s.edges, (std::vector<Edge>{{1, 2, 2}, {1, 3, 2}, {1, 4, 2}, {1, 5, 2}, {4, 6, 2}}));
}

TEST(TopologyGenerator, Errors) {
  EXPECT_EQ(ErrorsOf(WithFollowers(4, TopologyGenerator({{"kind", "mesh"}}))),
            (ErrorList{{"/topology/generator/kind",
                        "unknown kind \"mesh\", valid: ring, chain, star, tree"}}));
  EXPECT_EQ(ErrorsOf(WithFollowers(4, TopologyGenerator(json::object()))),
            (ErrorList{{"/topology/generator/kind", "is required"}}));
  EXPECT_EQ(
      ErrorsOf(WithFollowers(4, TopologyGenerator("ring"))),
      (ErrorList{{"/topology/generator", "must be an object {\"kind\": …}, got string \"ring\""}}));
  EXPECT_EQ(ErrorsOf(WithFollowers(4, TopologyGenerator({{"kind", "ring"},
                                                         {"weight", 0},
                                                         {"leader_weight", -1},
                                                         {"bidirectional", 1},
                                                         {"seed", -3},
                                                         {"leader", {5, 2, 2, 0}}}))),
            (ErrorList{{"/topology/generator/weight", "must be > 0, got 0"},
                       {"/topology/generator/leader_weight", "must be > 0, got -1"},
                       {"/topology/generator/bidirectional", "must be true or false, got number 1"},
                       {"/topology/generator/seed", "must be an integer ≥ 0, got -3"},
                       {"/topology/generator/leader/0", "must be a follower id in 1..4, got 5"},
                       {"/topology/generator/leader/2", "repeats follower 2"},
                       {"/topology/generator/leader/3", "must be a follower id in 1..4, got 0"}}));
  EXPECT_EQ(ErrorsOf(WithFollowers(4, TopologyGenerator({{"kind", "ring"}, {"leader", "some"}}))),
            (ErrorList{{"/topology/generator/leader",
                        "must be an array of follower ids or \"all\", got string \"some\""}}));
  json both = TopologyGenerator({{"kind", "ring"}});
  both["edges"] = json::array();
  EXPECT_EQ(ErrorsOf(WithFollowers(4, both)),
            (ErrorList{{"/topology/edges", "cannot be given together with /topology/generator"}}));
  // A chain entered in the middle leaves its head unreachable.
  EXPECT_EQ(ErrorsOf(WithFollowers(4, TopologyGenerator({{"kind", "chain"}, {"leader", {3}}}))),
            (ErrorList{{"/topology",
                        "no spanning tree rooted at the leader: nodes 1, 2 are unreachable"}}));
}

// ---- Initial positions ----

TEST(RobotsGenerator, LineGridCircle) {
  json doc = WithFollowers(3, TopologyGenerator({{"kind", "chain"}}));
  doc["robots"]["initial"]["generator"] = {
      {"kind", "line"}, {"followers", 3}, {"spacing", 2}, {"origin", {1, 1}}, {"theta", 0.5}};
  doc["robots"]["initial"]["leader"] = {{"x", 1}, {"y", 1}, {"vx", 3}};
  Scenario s = ParseValid(doc);
  ASSERT_EQ(s.nodes(), 4);
  EXPECT_EQ(s.robots[0].vx, 3);
  EXPECT_EQ(s.robots[1].x, -1);
  EXPECT_EQ(s.robots[3].x, -5);
  EXPECT_EQ(s.robots[3].y, 1);
  EXPECT_EQ(s.robots[2].theta, 0.5);
  EXPECT_EQ(s.robots[2].vx, 0);

  doc["robots"]["initial"]["generator"] = {
      {"kind", "line"}, {"followers", 3}, {"direction", {0, 3}}};
  s = ParseValid(doc);
  EXPECT_EQ(s.robots[2].x, 0);
  EXPECT_EQ(s.robots[2].y, 2);

  doc["robots"]["initial"]["generator"] = {{"kind", "grid"}, {"followers", 5}, {"spacing", 2}};
  doc["formation"]["h"]["generator"]["kind"] = "grid";
  doc["robots"]["params"] = {{"m", 3}};
  s = ParseValid(doc);
  ASSERT_EQ(s.followers(), 5);  // 3 columns by default: ⌈√5⌉
  EXPECT_EQ(s.robots[1].x, -2);
  EXPECT_EQ(s.robots[1].y, -2);
  EXPECT_EQ(s.robots[3].y, 2);
  EXPECT_EQ(s.robots[4].x, -4);
  EXPECT_EQ(s.robots[5].y, 0);
  EXPECT_EQ(s.robots[5].params.m, 3);
  EXPECT_EQ(s.robots[0].params.m, 3);

  doc["robots"]["initial"]["generator"] = {
      {"kind", "circle"}, {"followers", 4}, {"radius", 4}, {"origin", {10, 0}}};
  s = ParseValid(doc);
  EXPECT_EQ(s.robots[1].x, 10);
  EXPECT_EQ(s.robots[1].y, 4);
  EXPECT_NEAR(s.robots[2].x, 14, 1e-12);
  EXPECT_NEAR(s.robots[2].y, 0, 1e-12);
  EXPECT_NEAR(s.robots[3].y, -4, 1e-12);
}

TEST(RobotsGenerator, Errors) {
  json doc = WithFollowers(3, TopologyGenerator({{"kind", "chain"}}));
  doc["robots"]["initial"]["generator"] = {{"kind", "blob"}};
  EXPECT_EQ(ErrorsOf(doc), (ErrorList{{"/robots/initial/generator/kind",
                                       "unknown kind \"blob\", valid: line, grid, circle"},
                                      {"/robots/initial/generator/followers", "is required"}}));
  doc["robots"]["initial"]["generator"] = {{"kind", "circle"}, {"followers", 0}};
  EXPECT_EQ(ErrorsOf(doc),
            (ErrorList{{"/robots/initial/generator/followers", "must be an integer ≥ 1, got 0"},
                       {"/robots/initial/generator/radius", "is required"}}));
  doc["robots"]["initial"]["generator"] = {{"kind", "grid"}, {"followers", 3}, {"columns", 0},
                                           {"spacing", -1},  {"origin", {1}},  {"theta", "up"}};
  EXPECT_EQ(ErrorsOf(doc),
            (ErrorList{{"/robots/initial/generator/origin", "must be [x, y], got 1 entries"},
                       {"/robots/initial/generator/theta", "must be a number, got string \"up\""},
                       {"/robots/initial/generator/spacing", "must be > 0, got -1"},
                       {"/robots/initial/generator/columns", "must be an integer ≥ 1, got 0"}}));
  doc["robots"]["initial"]["generator"] = {
      {"kind", "line"}, {"followers", 3}, {"direction", {0, 0}}};
  EXPECT_EQ(ErrorsOf(doc),
            (ErrorList{{"/robots/initial/generator/direction", "must not be [0, 0]"}}));
  doc["robots"]["initial"] = {{"leader", 3}, {"generator", {{"kind", "line"}, {"followers", 3}}}};
  EXPECT_EQ(ErrorsOf(doc),
            (ErrorList{{"/robots/initial/leader",
                        "must be an object {x, y, theta, vx, vy, omega}, got number 3"}}));
  doc["robots"]["initial"] = {{"leader", json::object()}};
  EXPECT_EQ(ErrorsOf(doc), (ErrorList{{"/robots/initial",
                                       "must be an array of robots (the leader first) or "
                                       "{\"generator\": …}, got an object"}}));
}

TEST(RobotsGenerator, CountLimitIsCheckedBeforeExpanding) {
  json doc = WithFollowers(1000000000, TopologyGenerator({{"kind", "ring"}}));
  EXPECT_EQ(ErrorsOf(doc), (ErrorList{{"/robots/initial/generator/followers",
                                       "asks for 1000000001 robots with the leader, the limit is "
                                       "100000"}}));
}

TEST(RobotsGenerator, EnforcedRegionNamesTheRobot) {
  json doc = WithFollowers(12, TopologyGenerator({{"kind", "chain"}}));
  doc["region"] = json::parse(R"({"outer": {"x": [-10, 50], "y": [-15, 15]},
                                   "inner": {"x": [-9.5, 49.5], "y": [-14.5, 14.5]}})");
  EXPECT_EQ(ErrorsOf(doc),
            (ErrorList{{"/robots/initial/generator",
                        "robot 10 starts at (-10, 0), outside the outer box x∈[-10,50], "
                        "y∈[-15,15] of the enforced region"},
                       {"/robots/initial/generator",
                        "robot 11 starts at (-11, 0), outside the outer box x∈[-10,50], "
                        "y∈[-15,15] of the enforced region"},
                       {"/robots/initial/generator",
                        "robot 12 starts at (-12, 0), outside the outer box x∈[-10,50], "
                        "y∈[-15,15] of the enforced region"}}));
}

// ---- Formation ----

// The explicit h a generated formation stands for (what the v1 form writes).
std::vector<std::array<std::string, 3>> H(const Scenario& s) {
  return detail::ExplicitFormationH(s.formation);
}

TEST(FormationGenerator, CircleOfFourIsThePapersFormation) {
  const json paper = LoadFig3();
  json doc = paper;
  doc["formation"]["h"] = {
      {"generator", {{"kind", "circle"}, {"radius", "R"}, {"angular_velocity", "w"}}}};
  const Scenario generated = ParseValid(doc);
  EXPECT_EQ(generated, ParseValid(paper));
  ASSERT_TRUE(generated.formation.generator);
  EXPECT_EQ(generated.formation.generator->path, "/formation/h/generator");
  EXPECT_TRUE(generated.formation.h.empty());  // kept as the generator, not 3n strings
}

TEST(FormationGenerator, CircleLineGridText) {
  json doc = WithFollowers(3, TopologyGenerator({{"kind", "chain"}}));
  doc["formation"]["params"] = {{"w", 0.1}};
  doc["formation"]["h"]["generator"] = {
      {"kind", "circle"}, {"radius", 2}, {"angular_velocity", "w/2"}, {"phase", "-1"}};
  Scenario s = ParseValid(doc);
  EXPECT_EQ(H(s)[0], (std::array<std::string, 3>{"2*sin((w/2)*t + (-1))", "2*cos((w/2)*t + (-1))",
                                                 "(w/2)*t + (-1)"}));
  EXPECT_EQ(H(s)[1][2], "(w/2)*t + (-1) + 2*pi/3");
  doc["formation"]["h"]["generator"] = {{"kind", "circle"}, {"radius", "1 + w"}};
  s = ParseValid(doc);
  EXPECT_EQ(H(s)[0][0], "(1 + w)*sin(0)");
  EXPECT_EQ(H(s)[2][1], "(1 + w)*cos(4*pi/3)");

  doc["formation"]["h"]["generator"] = {{"kind", "line"}, {"spacing", "w"}, {"theta", "0.5"}};
  s = ParseValid(doc);
  EXPECT_EQ(H(s), (std::vector<std::array<std::string, 3>>{
                      {"-w", "0", "0.5"}, {"-2*w", "0", "0.5"}, {"-3*w", "0", "0.5"}}));
  doc["formation"]["h"]["generator"] = {{"kind", "line"}, {"direction", {0, 1}}};
  s = ParseValid(doc);
  EXPECT_EQ(H(s)[1], (std::array<std::string, 3>{"0", "2", "0"}));

  doc["robots"]["initial"]["generator"]["followers"] = 5;
  doc["topology"]["generator"]["kind"] = "star";
  doc["formation"]["h"]["generator"] = {{"kind", "grid"}, {"spacing", "2*w"}, {"columns", 2}};
  s = ParseValid(doc);
  EXPECT_EQ(H(s), (std::vector<std::array<std::string, 3>>{{"-(2*w)", "-0.5*(2*w)", "0"},
                                                           {"-(2*w)", "0.5*(2*w)", "0"},
                                                           {"-2*(2*w)", "-0.5*(2*w)", "0"},
                                                           {"-2*(2*w)", "0.5*(2*w)", "0"},
                                                           {"-3*(2*w)", "-0.5*(2*w)", "0"}}));
}

TEST(FormationGenerator, MatchesTheRobotsGeneratorAtTimeZero) {
  // Same kind and spacing: every follower starts at h_i(0) relative to a leader at the origin.
  json doc = WithFollowers(7, TopologyGenerator({{"kind", "star"}}));
  doc["robots"]["initial"]["generator"] = {{"kind", "grid"}, {"followers", 7}};
  doc["formation"]["h"]["generator"] = {{"kind", "grid"}};
  const Scenario s = ParseValid(doc);
  for (int i = 1; i <= 7; ++i) {
    const std::array<std::string, 3> h = H(s)[i - 1];
    auto coefficient = [](const std::string& text) {
      return text == "0" ? 0.0 : text == "1" ? 1.0 : text == "-1" ? -1.0 : std::stod(text);
    };
    EXPECT_EQ(coefficient(h[0]), s.robots[i].x) << i;
    EXPECT_EQ(coefficient(h[1]), s.robots[i].y) << i;
  }
}

TEST(FormationGenerator, Errors) {
  json doc = WithFollowers(3, TopologyGenerator({{"kind", "chain"}}));
  doc["formation"]["h"]["generator"] = {{"kind", "spiral"}};
  EXPECT_EQ(ErrorsOf(doc), (ErrorList{{"/formation/h/generator/kind",
                                       "unknown kind \"spiral\", valid: circle, line, grid"}}));
  doc["formation"]["h"]["generator"] = {{"kind", "circle"}, {"phase", json::object()}};
  EXPECT_EQ(ErrorsOf(doc),
            (ErrorList{{"/formation/h/generator/radius", "is required"},
                       {"/formation/h/generator/phase",
                        "must be an expression string or a number, got an object"}}));
  doc["formation"]["h"]["generator"] = {{"kind", "grid"}, {"columns", 1.5}};
  EXPECT_EQ(ErrorsOf(doc),
            (ErrorList{{"/formation/h/generator/columns", "must be an integer, got number 1.5"}}));
  // Expression errors point at the generator field the user wrote.
  doc["formation"]["h"]["generator"] = {{"kind", "circle"}, {"radius", "4*k"}};
  const ErrorList errors = ErrorsOf(doc);
  ASSERT_EQ(errors.size(), 1u) << ::testing::PrintToString(errors);
  EXPECT_EQ(errors[0].first, "/formation/h/generator/radius");
  EXPECT_THAT(errors[0].second, HasSubstr("unknown name 'k'"));
}

TEST(Generators, LargeScenarioExpandsAndRoundTrips) {
  json doc = Minimal();
  doc["robots"]["initial"] = {
      {"generator", {{"kind", "circle"}, {"followers", 2000}, {"radius", 20}}}};
  doc["topology"] = TopologyGenerator({{"kind", "tree"}, {"seed", 3}, {"leader", {1, 2, 3}}});
  doc["formation"]["h"] = {{"generator", {{"kind", "circle"}, {"radius", 20}}}};
  const Scenario s = ParseValid(doc);
  EXPECT_EQ(s.followers(), 2000);
  EXPECT_EQ(s.edges.size(), 1997u);
  EXPECT_EQ(H(s).size(), 2000u);
  const json explicit_form = ScenarioToJson(s);
  EXPECT_TRUE(explicit_form["robots"]["initial"].is_array());
  EXPECT_TRUE(explicit_form["topology"]["edges"].is_array());
  EXPECT_EQ(ParseValid(explicit_form), s);
}

}  // namespace
}  // namespace guk
