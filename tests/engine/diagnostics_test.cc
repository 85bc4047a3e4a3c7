#include "engine/diagnostics.h"

#include <algorithm>
#include <cmath>
#include <set>
#include <string>

#include <gtest/gtest.h>
#include <Eigen/Dense>

#include "engine/formation_extent.h"
#include "engine/scenario/diagnostics_json.h"
#include "engine/scenario/scenario_json.h"

namespace guk {
namespace {

using Complex = std::complex<double>;

// The paper's Fig. 3 set-up (§5), as engine/presets/paper-fig3.json has it.
Scenario Fig3Scenario() {
  Scenario scenario;
  scenario.name = "paper-fig3";
  const double pi = std::acos(-1.0);
  scenario.robots = {{0, 0, 0, 0, 0, 0, {}},
                     {-4, 4, 0, 2, 0, 0.2, {}},
                     {-4, 2, pi / 2, 0, 2, 0.8, {}},
                     {-4, -2, pi, -3, 0, 1.8, {}},
                     {-4, -4, 3 * pi / 2, 0, -4, 2, {}}};
  scenario.edges = {{4, 1, 0.5}, {1, 2, 0.6}, {3, 2, 0.3}, {2, 3, 0.3}, {1, 4, 0.5}, {3, 4, 0.3}};
  scenario.leader_links = {{1, 0.8}};
  scenario.gains.alpha = 4;
  scenario.gains.beta = 0.5;
  RegionConfig region;
  region.enforce = false;
  region.outer = {-10, 50, -15, 15};
  region.inner = {-9.5, 49.5, -14.5, 14.5};
  scenario.region = region;
  scenario.sim.t_end = 470;
  return scenario;
}

bool HasWarning(const Diagnostics& diagnostics, const std::string& part) {
  return std::any_of(
      diagnostics.warnings.begin(), diagnostics.warnings.end(),
      [&](const std::string& warning) { return warning.find(part) != std::string::npos; });
}

TEST(DiagnosticsTest, Fig3Values) {
  const Diagnostics diagnostics = Diagnose(Fig3Scenario());
  EXPECT_TRUE(diagnostics.valid);
  EXPECT_TRUE(diagnostics.errors.empty());
  EXPECT_TRUE(diagnostics.spanning_tree);
  EXPECT_TRUE(diagnostics.unreachable.empty());

  // Independently: EigenSolver on the paper's L + B̄ (§5).
  Eigen::Matrix4d block;
  block << 1.3, 0, 0, -0.5,  //
      -0.6, 0.9, -0.3, 0,    //
      0, -0.3, 0.3, 0,       //
      -0.5, 0, -0.3, 0.8;
  const Eigen::Vector4cd reference =
      Eigen::EigenSolver<Eigen::Matrix4d>(block, false).eigenvalues();
  ASSERT_EQ(diagnostics.eigenvalues.size(), 5u);
  EXPECT_EQ(diagnostics.eigenvalues[0], Complex(0, 0));
  std::vector<Complex> remaining(reference.data(), reference.data() + 4);
  for (int k = 1; k < 5; ++k) {
    auto nearest = std::min_element(remaining.begin(), remaining.end(), [&](Complex a, Complex b) {
      return std::abs(a - diagnostics.eigenvalues[k]) < std::abs(b - diagnostics.eigenvalues[k]);
    });
    EXPECT_LT(std::abs(*nearest - diagnostics.eigenvalues[k]), 1e-12);
    remaining.erase(nearest);
  }

  // Theorem 1 (43) with α = 4, β = 0.5.
  double bound = 0;
  for (const Complex& lambda : reference) {
    const double p = lambda.real() + 1, q2 = lambda.imag() * lambda.imag();
    bound = std::max(bound, q2 / (p * q2 + p * p * p));
  }
  EXPECT_NEAR(diagnostics.theorem1.bound, bound, 1e-12);
  EXPECT_DOUBLE_EQ(diagnostics.theorem1.ratio, 32.0);
  EXPECT_TRUE(diagnostics.theorem1.satisfied);
  EXPECT_NEAR(diagnostics.theorem1.margin(), 32.0 - bound, 1e-12);

  // The slowest root: largest real part of the roots of s² + 4(λ+1)s + 0.5(λ+1).
  double slowest = -INFINITY;
  for (const Complex& lambda : reference) {
    const Complex a = 4.0 * (lambda + 1.0), b = 0.5 * (lambda + 1.0);
    const Complex root = std::sqrt(a * a - 4.0 * b);
    slowest = std::max({slowest, (0.5 * (-a + root)).real(), (0.5 * (-a - root)).real()});
  }
  EXPECT_NEAR(diagnostics.slowest_root.real(), slowest, 1e-12);
  EXPECT_LT(diagnostics.slowest_root.real(), 0);

  EXPECT_EQ(diagnostics.rank_A, 12);         // 3 · rank L̄ = 3n
  EXPECT_EQ(diagnostics.null_space_dim, 3);  // 3(n+1) − 3n: N₁ = Q ⊗ I₃
  ASSERT_TRUE(diagnostics.initial_inside_region.has_value());
  EXPECT_TRUE(*diagnostics.initial_inside_region);
  EXPECT_TRUE(HasWarning(diagnostics, "region not enforced"));
  EXPECT_FALSE(HasWarning(diagnostics, "Theorem 1"));
}

TEST(DiagnosticsTest, JsonHasTheDesignShape) {
  const nlohmann::json json = ToJson(Diagnose(Fig3Scenario()));
  std::set<std::string> keys;
  for (const auto& item : json.items()) keys.insert(item.key());
  EXPECT_EQ(keys, (std::set<std::string>{"valid", "errors", "warnings", "spanning_tree",
                                         "unreachable", "eigenvalues", "theorem1", "slowest_root",
                                         "rank_A", "null_space_dim", "initial_inside_region"}));
  EXPECT_EQ(json["valid"], true);
  EXPECT_TRUE(json["errors"].is_array() && json["errors"].empty());
  EXPECT_TRUE(json["warnings"].is_array());
  EXPECT_EQ(json["spanning_tree"], true);
  EXPECT_EQ(json["unreachable"], nlohmann::json::array());
  ASSERT_EQ(json["eigenvalues"].size(), 5u);
  EXPECT_EQ(json["eigenvalues"][0], nlohmann::json::array({0.0, 0.0}));
  for (const auto& lambda : json["eigenvalues"])
    EXPECT_TRUE(lambda.is_array() && lambda.size() == 2);
  std::set<std::string> theorem_keys;
  for (const auto& item : json["theorem1"].items()) theorem_keys.insert(item.key());
  EXPECT_EQ(theorem_keys, (std::set<std::string>{"bound", "ratio", "satisfied", "margin"}));
  EXPECT_EQ(json["theorem1"]["ratio"], 32.0);
  EXPECT_EQ(json["theorem1"]["satisfied"], true);
  EXPECT_TRUE(json["slowest_root"].is_array() && json["slowest_root"].size() == 2);
  EXPECT_EQ(json["rank_A"], 12);
  EXPECT_EQ(json["null_space_dim"], 3);
  EXPECT_EQ(json["initial_inside_region"], true);

  Scenario no_region = Fig3Scenario();
  no_region.region.reset();
  const nlohmann::json without = ToJson(Diagnose(no_region));
  EXPECT_TRUE(without["initial_inside_region"].is_null());
  EXPECT_FALSE(without["warnings"].dump().find("region") != std::string::npos);
}

TEST(DiagnosticsTest, ErrorsAreListedWithPathAndMessage) {
  Diagnostics diagnostics;
  diagnostics.errors.push_back({"/topology/edges/3/weight", "must be > 0, got -1"});
  const nlohmann::json json = ToJson(diagnostics);
  EXPECT_EQ(json["errors"],
            nlohmann::json::parse(
                R"([{"path": "/topology/edges/3/weight", "message": "must be > 0, got -1"}])"));
}

TEST(DiagnosticsTest, Theorem1NotSatisfiedWarnsWithTheMargin) {
  Scenario scenario = Fig3Scenario();
  scenario.robots.resize(3);
  scenario.edges = {{2, 1, 0.5}, {1, 2, 0.5}};
  scenario.leader_links = {{1, 0.5}, {2, 0.5}};
  scenario.gains.alpha = 0.1;
  scenario.gains.beta = 1.0;
  Diagnostics diagnostics = Diagnose(scenario);
  EXPECT_TRUE(diagnostics.valid);
  // L + B̄ = [[1, −0.5], [−0.5, 1]]: real eigenvalues 0.5 and 1.5, so every α²/β satisfies it.
  EXPECT_EQ(diagnostics.theorem1.bound, 0.0);
  EXPECT_TRUE(diagnostics.theorem1.satisfied);

  // A directed 3-cycle barely hearing the leader: λ ≈ 0, 1.5 ± 0.87i, bound ≈ 0.043 > 0.01.
  scenario = Fig3Scenario();
  scenario.robots.resize(4);
  scenario.edges = {{3, 1, 1.0}, {1, 2, 1.0}, {2, 3, 1.0}};
  scenario.leader_links = {{1, 0.01}};
  scenario.gains.alpha = 0.1;
  scenario.gains.beta = 1.0;
  diagnostics = Diagnose(scenario);
  EXPECT_TRUE(diagnostics.valid);
  EXPECT_GT(diagnostics.theorem1.bound, 0.01);
  EXPECT_FALSE(diagnostics.theorem1.satisfied);
  EXPECT_LT(diagnostics.theorem1.margin(), 0);
  EXPECT_GE(diagnostics.slowest_root.real(), 0);
  EXPECT_TRUE(HasWarning(diagnostics, "Theorem 1 not satisfied: α²/β = 0.01 <= bound"));
  EXPECT_TRUE(HasWarning(diagnostics, "(margin -"));
}

TEST(DiagnosticsTest, EnforcedRegionWithARobotOutsideTheInnerBox) {
  Scenario scenario = Fig3Scenario();
  scenario.region->enforce = true;
  scenario.robots[3].x = -9.8;  // between the inner and the outer boundary
  Diagnostics diagnostics = Diagnose(scenario);
  EXPECT_TRUE(*diagnostics.initial_inside_region);
  EXPECT_TRUE(HasWarning(
      diagnostics, "robot(s) 3 start outside the inner box: the region force acts from t = 0"));
  EXPECT_FALSE(HasWarning(diagnostics, "region not enforced"));

  scenario.robots[4].y = 15;  // on the outer boundary: not strictly inside
  diagnostics = Diagnose(scenario);
  EXPECT_FALSE(*diagnostics.initial_inside_region);
  EXPECT_TRUE(HasWarning(diagnostics,
                         "robot(s) 4 start outside the outer box: the run ends "
                         "breached at t = 0"));
  EXPECT_TRUE(HasWarning(diagnostics, "robot(s) 3, 4 start outside the inner box"));
}

TEST(DiagnosticsTest, NoSpanningTreeIsInvalid) {
  Scenario scenario = Fig3Scenario();
  scenario.edges = {{4, 1, 0.5}, {3, 2, 0.3}, {2, 3, 0.3}, {1, 4, 0.5}, {3, 4, 0.3}};  // no 1 → 2
  const Diagnostics diagnostics = Diagnose(scenario);
  EXPECT_FALSE(diagnostics.valid);
  EXPECT_FALSE(diagnostics.spanning_tree);
  EXPECT_EQ(diagnostics.unreachable, (std::vector<int>{2, 3}));
  ASSERT_EQ(diagnostics.errors.size(), 1u);
  EXPECT_EQ(diagnostics.errors[0].path, "/topology");
  EXPECT_EQ(diagnostics.errors[0].message,
            "no spanning tree rooted at the leader: node(s) 2, 3 hear it neither directly nor "
            "through others");
  EXPECT_EQ(diagnostics.rank_A, 9);  // rank L̄ = 3 < n
  EXPECT_EQ(diagnostics.null_space_dim, 6);
}

TEST(DiagnosticsTest, BadTopologyInAHandBuiltScenario) {
  Scenario scenario = Fig3Scenario();
  scenario.edges.push_back({1, 7, 1.0});
  const Diagnostics diagnostics = Diagnose(scenario);
  EXPECT_FALSE(diagnostics.valid);
  ASSERT_EQ(diagnostics.errors.size(), 1u);
  EXPECT_EQ(diagnostics.errors[0].path, "/topology");
  EXPECT_EQ(diagnostics.errors[0].message, "BuildGraph: edge 6 to: node 7 out of range [1, 4]");
}

TEST(DiagnosticsTest, AStronglyConnectedBlockAboveTheLimitSkipsTheSpectrum) {
  // A directed ring of 501 followers is one block of 501 nodes.
  Scenario scenario = Fig3Scenario();
  scenario.region.reset();
  scenario.robots.assign(kMaxSpectrumBlock + 2, {});
  scenario.edges.clear();
  scenario.leader_links = {{1, 1.0}};
  for (int i = 2; i <= kMaxSpectrumBlock + 1; ++i) scenario.edges.push_back({i - 1, i, 1.0});
  scenario.edges.push_back({kMaxSpectrumBlock + 1, 1, 1.0});
  const Diagnostics diagnostics = Diagnose(scenario);
  EXPECT_TRUE(diagnostics.valid);
  EXPECT_TRUE(diagnostics.spanning_tree);
  EXPECT_TRUE(diagnostics.eigenvalues.empty());
  EXPECT_EQ(diagnostics.rank_A, 3 * (kMaxSpectrumBlock + 1));
  EXPECT_EQ(diagnostics.null_space_dim, 3);
  EXPECT_TRUE(HasWarning(diagnostics,
                         "spectrum not computed: a strongly connected block of 501 "
                         "nodes exceeds 500"));
  const nlohmann::json json = ToJson(diagnostics);
  EXPECT_TRUE(json["theorem1"]["bound"].is_null());
  EXPECT_TRUE(json["theorem1"]["satisfied"].is_null());
  EXPECT_TRUE(json["slowest_root"].is_null());
  EXPECT_EQ(json["theorem1"]["ratio"], 32.0);
}

TEST(DiagnosticsTest, ALongChainGetsItsFullSpectrumAndTheorem1) {
  // 100 000 followers in a chain: every block is one node, so the spectrum is exact and O(n).
  constexpr int kFollowers = 100000;
  Scenario scenario = Fig3Scenario();
  scenario.region.reset();
  scenario.robots.assign(kFollowers + 1, {});
  scenario.edges.clear();
  scenario.leader_links = {{1, 1.0}};
  for (int i = 2; i <= kFollowers; ++i) scenario.edges.push_back({i - 1, i, 1.0});
  const Diagnostics diagnostics = Diagnose(scenario);
  EXPECT_TRUE(diagnostics.valid);
  ASSERT_EQ(diagnostics.eigenvalues.size(), static_cast<std::size_t>(kFollowers + 1));
  for (std::size_t k = 1; k < diagnostics.eigenvalues.size(); ++k) {
    ASSERT_EQ(diagnostics.eigenvalues[k], Complex(1, 0)) << k;
  }
  EXPECT_EQ(diagnostics.theorem1.bound, 0.0);
  EXPECT_TRUE(diagnostics.theorem1.satisfied);
  // Every follower has s² + 2αs + 2β (λ = 1), so the slowest root is that polynomial's.
  EXPECT_EQ(diagnostics.slowest_root, CharacteristicRoots({1, 0}, 4, 0.5)[0]);
  EXPECT_FALSE(HasWarning(diagnostics, "spectrum not computed"));
}

TEST(DiagnosticsTest, TheTreeGeneratorWithUnitWeightsHasEveryFollowerEigenvalueExactlyOne) {
  // As a new user tries it: seed 7, unit weights. A dense solver on the whole (defective) L̄
  // gave 0.9757, 0.9778 ± 0.0114i, … and a bound of 8.9e-5.
  const auto doc = nlohmann::json::parse(R"({
    "version": 1,
    "robots": {"initial": {"generator": {"kind": "circle", "followers": 60, "radius": 5}}},
    "topology": {"generator": {"kind": "tree", "seed": 7}},
    "formation": {"h": {"generator": {"kind": "circle", "radius": 5}}},
    "gains": {"alpha": 1, "beta": 0.5},
    "sim": {"t_end": 1}
  })");
  const Diagnostics diagnostics = Diagnose(doc);
  ASSERT_TRUE(diagnostics.valid) << ToJson(diagnostics).dump();
  ASSERT_EQ(diagnostics.eigenvalues.size(), 61u);
  for (std::size_t k = 1; k < diagnostics.eigenvalues.size(); ++k) {
    EXPECT_EQ(diagnostics.eigenvalues[k], Complex(1, 0)) << k;
  }
  EXPECT_EQ(diagnostics.theorem1.bound, 0.0);
  EXPECT_EQ(diagnostics.theorem1.margin(), 2.0);
  // s² + 2s + 1 = (s + 1)²: the slowest root is −1, a double root.
  EXPECT_NEAR(diagnostics.slowest_root.real(), -1.0, 1e-15);
  EXPECT_EQ(diagnostics.slowest_root.imag(), 0.0);
}

TEST(DiagnosticsTest, AFormationWiderThanTheInnerBoxWarns) {
  // A radius-8 circle (16 m across) in a 10 × 10 box validates, and would breach at t = 1.84 s.
  auto doc = nlohmann::json::parse(R"({
    "version": 1,
    "robots": {"initial": {"generator": {"kind": "circle", "followers": 8, "radius": 4}}},
    "topology": {"generator": {"kind": "ring"}},
    "formation": {"h": {"generator": {"kind": "circle", "radius": 8, "angular_velocity": 0.1}}},
    "gains": {"alpha": 2, "beta": 1},
    "region": {"outer": {"x": [-5, 5], "y": [-5, 5]}, "inner": {"x": [-4.5, 4.5], "y": [-4.5, 4.5]}},
    "sim": {"t_end": 10}
  })");
  const Diagnostics wide = Diagnose(doc);
  EXPECT_TRUE(wide.valid);
  EXPECT_TRUE(HasWarning(wide,
                         "the formation cannot fit the inner box x∈[-4.5,4.5], y∈[-4.5,4.5] "
                         "(9 × 9 m)"))
      << ToJson(wide).dump(1);
  const auto fits = [&](double radius) {
    doc["formation"]["h"]["generator"]["radius"] = radius;
    return !HasWarning(Diagnose(doc), "the formation cannot fit");
  };
  EXPECT_TRUE(fits(4.4));   // 8.8 m across at most: fits the 9 m box
  EXPECT_FALSE(fits(4.6));  // 9.2 m
  doc.erase("region");
  EXPECT_FALSE(HasWarning(Diagnose(doc), "the formation cannot fit"));  // no box, no warning
}

TEST(DiagnosticsTest, TheFormationExtentIsSampledOverTheRun) {
  // h₁ = (t, 0): 0 wide at t = 0, 10 wide at t_end = 10; the box is 6 wide.
  const auto doc = nlohmann::json::parse(R"({
    "version": 1,
    "robots": {"initial": [{}, {}]},
    "topology": {"leader": [{"to": 1, "weight": 1}]},
    "formation": {"h": [["t", "0", "0"]]},
    "gains": {"alpha": 2, "beta": 1},
    "region": {"enforce": false, "outer": {"x": [-4, 4], "y": [-4, 4]},
               "inner": {"x": [-3, 3], "y": [-3, 3]}},
    "sim": {"t_end": 10}
  })");
  const ParseResult parsed = ParseScenario(doc);
  ASSERT_TRUE(parsed.scenario);
  const FormationExtent extent = SampleFormationExtent(*parsed.scenario);
  EXPECT_EQ(extent.samples, 101);  // every frame of a small scenario
  EXPECT_EQ(extent.width, 10.0);
  EXPECT_EQ(extent.width_t, 10.0);
  EXPECT_EQ(extent.height, 0.0);
  EXPECT_TRUE(HasWarning(Diagnose(doc), "10 m wide at t = 10; robots will be outside it"));
}

TEST(DiagnosticsTest, TopologyOfAnUnparsedDocument) {
  // The document does not parse (α is a string) but its topology reads: the facts are there.
  const auto doc = nlohmann::json::parse(R"({
    "robots": {"initial": [{}, {}, {}, {}]},
    "topology": {"edges": [{"from": 1, "to": 2, "weight": 1}, {"from": 2, "to": 3, "weight": 1},
                           {"from": 3, "to": 2, "weight": 1}],
                 "leader": [{"to": 1, "weight": 2}]},
    "gains": {"alpha": "four", "beta": 0.5}
  })");
  Diagnostics diagnostics;
  ASSERT_TRUE(DiagnoseTopology(doc, {}, diagnostics));
  EXPECT_TRUE(diagnostics.spanning_tree);
  EXPECT_EQ(diagnostics.rank_A, 9);
  EXPECT_EQ(diagnostics.eigenvalues.size(), 4u);
  EXPECT_TRUE(std::isnan(diagnostics.slowest_root.real()));  // α unreadable
  // Nothing to compare: no α²/β, and Theorem 1 is neither satisfied nor violated in the JSON
  // (it once read "α²/β = 0 ≤ bound 0").
  EXPECT_TRUE(std::isnan(diagnostics.theorem1.ratio));
  const nlohmann::json theorem1 = ToJson(diagnostics)["theorem1"];
  EXPECT_TRUE(theorem1["ratio"].is_null());
  EXPECT_TRUE(theorem1["satisfied"].is_null());
  EXPECT_TRUE(theorem1["margin"].is_null());

  const auto no_tree = nlohmann::json::parse(R"({
    "robots": {"initial": [{}, {}, {}, {}]},
    "topology": {"edges": [{"from": 3, "to": 2, "weight": 1}, {"from": 2, "to": 3, "weight": 1}],
                 "leader": [{"to": 1, "weight": 2}]},
    "gains": {"alpha": 4, "beta": 0.5}
  })");
  diagnostics = {};
  ASSERT_TRUE(DiagnoseTopology(no_tree, {}, diagnostics));
  EXPECT_FALSE(diagnostics.spanning_tree);
  EXPECT_EQ(diagnostics.unreachable, (std::vector<int>{2, 3}));
  EXPECT_DOUBLE_EQ(diagnostics.theorem1.ratio, 32.0);
  EXPECT_EQ(diagnostics.null_space_dim, 6);

  // Unreadable: a bad weight, an edge into the leader, a node out of range, no robots.
  for (
      const char* text : {
          R"({"robots": {"initial": [{}, {}]}, "topology": {"edges": [{"from": 0, "to": 1, "weight": -1}]}})",
          R"({"robots": {"initial": [{}, {}]}, "topology": {"edges": [{"from": 1, "to": 0, "weight": 1}]}})",
          R"({"robots": {"initial": [{}, {}]}, "topology": {"leader": [{"to": 2, "weight": 1}]}})",
          R"({"robots": {"initial": {}}, "topology": {}})",
          R"([1, 2])",
      }) {
    diagnostics = {};
    EXPECT_FALSE(DiagnoseTopology(nlohmann::json::parse(text), {}, diagnostics)) << text;
    EXPECT_TRUE(diagnostics.eigenvalues.empty()) << text;
  }
}

}  // namespace
}  // namespace guk
