// engine/switching_graph.* and engine/expr/condition.*: topology entries with an `active`
// condition in t, the graph held over control intervals, and Theorem 1's facts per graph.

#include "engine/switching_graph.h"

#include <algorithm>
#include <cmath>
#include <string>
#include <vector>

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include "engine/diagnostics.h"
#include "engine/expr/condition.h"
#include "engine/scenario/diagnostics_json.h"
#include "engine/scenario/presets.h"
#include "engine/scenario/samples_csv.h"
#include "engine/scenario/scenario_json.h"
#include "engine/simulation.h"
#include "tests/engine/parse_or_fail.h"

namespace guk {
namespace {

using nlohmann::json;

struct RunOutput {
  std::string csv;
  std::vector<double> t, e_norm_total;
  RunStatus status = RunStatus::kRunning;
};

RunOutput RunScenario(const json& doc) {
  Simulation simulation(testing::ParseOrFail(doc));
  RunOutput out;
  const auto record = [&] {
    AppendFrameRows(simulation.frame(), out.csv, false);
    out.t.push_back(simulation.frame().t);
    out.e_norm_total.push_back(simulation.frame().e_norm_total);
  };
  record();
  while (simulation.Advance()) record();
  out.status = simulation.status();
  return out;
}

// ‖e‖ of the frame at t (frames every dt_out from 0).
double ErrorAt(const RunOutput& run, double t) {
  const auto k = std::lround(t / (run.t[1] - run.t[0]));
  EXPECT_NEAR(run.t[static_cast<std::size_t>(k)], t, 1e-9);
  return run.e_norm_total[static_cast<std::size_t>(k)];
}

// paper-fig3 with the leader's only link, b_10 (robot 1 is the one robot that hears the
// leader), cut for t ∈ [100, 150].
json Fig3WithLeaderLinkCut() {
  json doc = *FindPreset("paper-fig3");
  doc["topology"]["leader"][0]["active"] = "t < 100 || t > 150";
  return doc;
}

std::string ErrorsOf(const json& doc) {
  std::string all;
  for (const ValidationError& e : ParseScenario(doc).errors)
    all += e.path + ": " + e.message + "\n";
  return all;
}

TEST(SwitchingGraphTest, AConditionIsAComparisonALogicalOperationOrATernaryOfThem) {
  for (const char* source : {"t < 100 || t > 150", "!(t >= 3)", "t > 1 && t != 2",
                             "t < 10 ? t > 5 : t < 20", "(t == 0)"}) {
    EXPECT_NO_THROW(CheckCondition(source, "/p")) << source;
  }
  for (const char* source : {"t + 1", "1", "t < 10 ? 1 : t > 20", "sin(t > 1)"}) {
    try {
      CheckCondition(source, "/p");
      ADD_FAILURE() << source << " was taken for a condition";
    } catch (const ExprError& e) {
      EXPECT_NE(e.message().find("is not a condition"), std::string::npos) << e.what();
    }
  }
  // A condition is in t alone: any other name is the compiler's error.
  EXPECT_THROW(CheckCondition("x < 1", "/p"), ExprError);
}

TEST(SwitchingGraphTest, AnActiveThatIsNotAConditionIsAnErrorAtItsPointer) {
  json doc = *FindPreset("paper-fig3");
  doc["topology"]["edges"][2]["active"] = "t + 1";
  EXPECT_NE(ErrorsOf(doc).find("/topology/edges/2/active: is not a condition"), std::string::npos)
      << ErrorsOf(doc);
  doc["topology"]["edges"][2]["active"] = true;
  EXPECT_NE(ErrorsOf(doc).find("/topology/edges/2/active: must be a condition in t as a string"),
            std::string::npos)
      << ErrorsOf(doc);
  doc = *FindPreset("paper-fig3");
  doc["topology"]["leader"][0]["active"] = "t < q";
  EXPECT_NE(ErrorsOf(doc).find("/topology/leader/0/active: col 5: unknown name 'q'"),
            std::string::npos)
      << ErrorsOf(doc);
}

TEST(SwitchingGraphTest, TheActiveConditionRoundTripsThroughTheExplicitForm) {
  const Scenario scenario = testing::ParseOrFail(Fig3WithLeaderLinkCut());
  EXPECT_EQ(scenario.leader_link_active, (std::vector<std::string>{"t < 100 || t > 150"}));
  EXPECT_EQ(scenario.edge_active, std::vector<std::string>(6, ""));
  EXPECT_EQ(testing::ParseOrFail(ScenarioToJson(scenario)), scenario);
  EXPECT_FALSE(
      ScenarioToJson(testing::ParseOrFail(*FindPreset("paper-fig3")))["topology"]["edges"][0]
          .contains("active"));
}

TEST(SwitchingGraphTest, AnAlwaysTrueActiveGivesTheBytesOfTheFixedGraph) {
  json base = *FindPreset("paper-fig3");
  base["sim"]["t_end"] = 30;
  json always = base;
  for (json& edge : always["topology"]["edges"]) edge["active"] = "t >= 0";
  always["topology"]["leader"][0]["active"] = "t > -1";
  const std::string expected = RunScenario(base).csv;
  EXPECT_EQ(RunScenario(always).csv, expected);
  // A condition that does switch moves the samples (the comparison above can fail).
  always["topology"]["leader"][0]["active"] = "t < 10";
  EXPECT_NE(RunScenario(always).csv, expected);
}

TEST(SwitchingGraphTest, TheScheduleListsEachGraphWithTheControlInstantsItHoldsAt) {
  const Scenario scenario = testing::ParseOrFail(Fig3WithLeaderLinkCut());
  const auto switching = BuildSwitchingGraph(scenario);
  ASSERT_NE(switching, nullptr);
  const GraphSchedule schedule = CalcGraphSchedule(*switching, scenario, 100, 100000000);
  ASSERT_EQ(schedule.intervals.size(), 3u);
  EXPECT_FALSE(schedule.truncated);
  // Control instants every 0.01 s: the link is out from the instant t = 100 to the last one
  // at or before 150; the instant after 150 brings it back.
  EXPECT_EQ(schedule.intervals[0].t_begin, 0.0);
  EXPECT_EQ(schedule.intervals[0].t_end, 100.0);
  EXPECT_EQ(schedule.intervals[1].t_begin, 100.0);
  EXPECT_NEAR(schedule.intervals[1].t_end, 150.01, 1e-9);
  EXPECT_NEAR(schedule.intervals[2].t_end, 470.0, 1e-9);
  const GraphActivity& cut = schedule.intervals[1].activity;
  EXPECT_EQ(std::count(cut.begin(), cut.end(), 0), 1);
  EXPECT_EQ(cut.back(), 0);  // the leader link, listed after the six edges
  const Graph graph = ActiveGraph(*switching, cut);
  EXPECT_EQ(UnreachableFromLeader(graph), (std::vector<int>{1, 2, 3, 4}));
  // A cap on the stretches listed cuts the listing there.
  EXPECT_TRUE(CalcGraphSchedule(*switching, scenario, 2, 100000000).truncated);
}

TEST(SwitchingGraphTest, DiagnosticsGiveTheorem1PerGraphAndWarnOfTheIntervalWithoutATree) {
  const Diagnostics diagnostics = Diagnose(testing::ParseOrFail(Fig3WithLeaderLinkCut()));
  EXPECT_TRUE(diagnostics.valid);
  ASSERT_TRUE(diagnostics.switching.has_value());
  const std::vector<SwitchingGraphFacts>& graphs = diagnostics.switching->graphs;
  ASSERT_EQ(graphs.size(), 2u);  // the declared graph (twice) and the one without b_10
  ASSERT_EQ(graphs[0].intervals.size(), 2u);
  EXPECT_TRUE(graphs[0].spanning_tree);
  EXPECT_EQ(graphs[0].theorem1.bound, diagnostics.theorem1.bound);
  EXPECT_TRUE(graphs[0].theorem1.satisfied);
  ASSERT_EQ(graphs[1].intervals.size(), 1u);
  EXPECT_EQ(graphs[1].intervals[0][0], 100.0);
  EXPECT_FALSE(graphs[1].spanning_tree);
  EXPECT_EQ(graphs[1].unreachable, (std::vector<int>{1, 2, 3, 4}));
  EXPECT_EQ(graphs[1].inactive_leader_links, (std::vector<int>{0}));
  EXPECT_TRUE(graphs[1].inactive_edges.empty());
  const bool warned = std::any_of(
      diagnostics.warnings.begin(), diagnostics.warnings.end(), [](const std::string& w) {
        return w.find("no spanning tree rooted at the leader for t in [100, 150.01)") !=
               std::string::npos;
      });
  EXPECT_TRUE(warned);
  // The JSON of `guk validate` and the API: per graph, and Theorem 1 said not to apply.
  const json j = ToJson(diagnostics);
  EXPECT_EQ(j["switching"]["graphs"][1]["spanning_tree"], false);
  EXPECT_EQ(j["switching"]["graphs"][1]["intervals"][0][0], 100.0);
  EXPECT_EQ(j["switching"]["graphs"][1]["inactive"]["leader"], json::array({0}));
  EXPECT_EQ(j["theorem1"]["applies"], false);
  EXPECT_EQ(j["theorem1"]["voided_by"], json::array({"topology.active"}));
}

// Under (30) a robot tracks hᵢ relative to the mean of all robots through the [(I − Q) ⊗ I₃]
// term whatever the graph; the graph enters through L̄ζ and η alone, and the relative errors
// obey ε̈ = −(I + L̄)(αε̇ + βε), stable for any L̄ of positive weights that meets Theorem 1's
// bound. So the cut, a graph without a spanning tree, changes the run but does not make the
// error grow: it keeps decaying (6.4e-5 at t = 100, 1.1e-7 at t = 150, against 1.1e-7 on the
// fixed graph) and converges as on the fixed graph.
TEST(SwitchingGraphTest, CuttingFig3sLeaderLinkChangesTheRunFromTheCutButTheErrorKeepsDecaying) {
  const RunOutput fixed = RunScenario(*FindPreset("paper-fig3"));
  const RunOutput cut = RunScenario(Fig3WithLeaderLinkCut());
  ASSERT_EQ(cut.status, RunStatus::kCompleted);
  ASSERT_EQ(cut.t.size(), fixed.t.size());
  std::size_t k = 0;
  for (; cut.t[k] < 100.0; ++k) {
    ASSERT_EQ(cut.e_norm_total[k], fixed.e_norm_total[k]) << cut.t[k];
  }
  EXPECT_EQ(cut.e_norm_total[k], fixed.e_norm_total[k]);  // the frame at t = 100 itself
  EXPECT_NE(ErrorAt(cut, 100.1), ErrorAt(fixed, 100.1));  // the graph held from t = 100 on
  double peak_in_cut = 0;
  for (; cut.t[k] <= 150.0; ++k) peak_in_cut = std::max(peak_in_cut, cut.e_norm_total[k]);
  EXPECT_EQ(peak_in_cut, ErrorAt(cut, 100.0));
  EXPECT_LT(ErrorAt(cut, 150.0), 1e-2 * ErrorAt(cut, 100.0));
  EXPECT_NEAR(ErrorAt(cut, 150.0), ErrorAt(fixed, 150.0), 0.05 * ErrorAt(fixed, 150.0));
  EXPECT_NE(ErrorAt(cut, 150.1), ErrorAt(fixed, 150.1));
  EXPECT_LT(ErrorAt(cut, 470.0), 1e-9);
}

}  // namespace
}  // namespace guk
