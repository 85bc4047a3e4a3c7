// Sweep parameters named by JSON pointers into the scenario (engine/scenario/sweep.h): their
// place in the canonical order, the values written into each point's document, and errors that
// point into the sweep.

#include <string>
#include <vector>

#include <gmock/gmock.h>
#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include "engine/scenario/sweep.h"
#include "engine/scenario/sweep_random.h"
#include "engine/scenario/sweep_summary.h"
#include "tests/engine/scenario/scenario_test_util.h"

namespace guk {
namespace {

using nlohmann::json;
using ::testing::ElementsAre;
using ::testing::HasSubstr;
using ::testing::Pair;

SweepExpansion Expand(const char* key, const json& definition) {
  json sweep = {{"kind", "sweep"}, {"scenario", scenario_test::Minimal()}};
  sweep[key] = definition;
  return ExpandSweep(sweep, [](const std::string&) { return std::nullopt; });
}

std::vector<std::pair<std::string, std::string>> Errors(const SweepExpansion& out) {
  std::vector<std::pair<std::string, std::string>> errors;
  for (const ValidationError& e : out.errors) errors.emplace_back(e.path, e.message);
  return errors;
}

TEST(SweepPointers, AGridRunsNamesFirstThenPointersLexicographicallyWithTheLastFastest) {
  // Written in another order: the canonical one is alpha, /formation/params/w, /sim/t_end.
  const SweepExpansion out = Expand(
      "grid", {{"/sim/t_end", {5, 7}}, {"/formation/params/w", {0.2, 0.4}}, {"alpha", {3, 6}}});
  ASSERT_TRUE(out.errors.empty()) << out.errors.front().path << ": " << out.errors.front().message;
  ASSERT_EQ(out.points.size(), 8u);
  std::vector<std::vector<double>> seen;
  for (const SweepPoint& p : out.points) {
    seen.push_back({p.document["gains"]["alpha"].get<double>(),
                    p.document["formation"]["params"]["w"].get<double>(),
                    p.document["sim"]["t_end"].get<double>()});
    // The values are written into the point's document and reach its parsed scenario.
    EXPECT_EQ(p.scenario.sim.t_end, seen.back()[2]);
    EXPECT_EQ(p.params["/sim/t_end"], p.document["sim"]["t_end"]);
  }
  const std::vector<std::vector<double>> expected = {{3, 0.2, 5}, {3, 0.2, 7}, {3, 0.4, 5},
                                                     {3, 0.4, 7}, {6, 0.2, 5}, {6, 0.2, 7},
                                                     {6, 0.4, 5}, {6, 0.4, 7}};
  EXPECT_EQ(seen, expected);
  // A point's name and folder hold no '/': a point with a pointer parameter is "point K".
  EXPECT_EQ(out.points[5].label, "point 5");
  EXPECT_EQ(out.points[5].document["name"], "scenario [point 5]");
  // The value as written: 5 stays the integer 5 in the document.
  EXPECT_TRUE(out.points[0].document["sim"]["t_end"].is_number_integer());
}

TEST(SweepPointers, ARandomStudyDrawsThePointersAfterTheNamesFromOneStream) {
  const SweepExpansion out = Expand("random", {{"count", 3},
                                               {"seed", 11u},
                                               {"/topology/edges/0/weight", {{"uniform", {1, 2}}}},
                                               {"beta", {{"uniform", {0.5, 1}}}}});
  ASSERT_TRUE(out.errors.empty()) << out.errors.front().path << ": " << out.errors.front().message;
  ASSERT_EQ(out.points.size(), 3u);
  SweepRandom random(11);
  for (const SweepPoint& p : out.points) {
    const double beta = random.Draw({Distribution::kUniform, 0.5, 1});
    const double weight = random.Draw({Distribution::kUniform, 1, 2});
    EXPECT_EQ(p.document["gains"]["beta"].get<double>(), beta);
    EXPECT_EQ(p.document["topology"]["edges"][0]["weight"].get<double>(), weight);
    EXPECT_EQ(p.params["/topology/edges/0/weight"].get<double>(), weight);
    // The other members of the edge stay as the base has them.
    EXPECT_EQ(p.document["topology"]["edges"][0]["from"], 1);
  }
}

TEST(SweepPointers, AListedPointSetsAnyValueIncludingOnesTheBaseLeavesOut) {
  // /region/inner/x comes before /region/outer: each makes the objects on its way.
  const SweepExpansion out = Expand("points", json::parse(R"([{
      "/region/outer": {"x": [-5, 5], "y": [-5, 5]},
      "/region/inner/x": [-4, 4], "/region/inner/y": [-4, 4], "/sim/t_end": 3}])"));
  ASSERT_TRUE(out.errors.empty()) << out.errors.front().path << ": " << out.errors.front().message;
  ASSERT_EQ(out.points.size(), 1u);
  EXPECT_EQ(out.points[0].document["region"]["outer"]["x"], json({-5, 5}));
  EXPECT_EQ(out.points[0].document["region"]["inner"]["y"], json({-4, 4}));
  EXPECT_EQ(out.points[0].scenario.sim.t_end, 3);
}

TEST(SweepPointers, AValueTheScenarioRefusesIsReportedAtItsPlaceInTheStudy) {
  EXPECT_THAT(
      Errors(Expand("grid", {{"/sim/t_end", {5, -1}}})),
      ElementsAre(Pair(std::string("/grid/~1sim~1t_end/1"), ::testing::StartsWith("must be"))));
  EXPECT_THAT(
      Errors(Expand("points", json::array({{{"alpha", 2}}, {{"/gains/beta", -2}}}))),
      ElementsAre(Pair(std::string("/points/1/~1gains~1beta"), ::testing::StartsWith("must be"))));
  const SweepExpansion drawn =
      Expand("random", {{"count", 2}, {"seed", 1u}, {"/sim/t_end", {{"uniform", {-2, -1}}}}});
  ASSERT_FALSE(drawn.errors.empty());
  EXPECT_EQ(drawn.errors[0].path, "/random/~1sim~1t_end");
  EXPECT_THAT(drawn.errors[0].message, HasSubstr("point 0 drew -1."));
}

TEST(SweepPointers, APointerThatLeadsNowhereIsRefusedAtTheParameter) {
  EXPECT_THAT(Errors(Expand("grid", {{"/topology/edges/5/weight", {1, 2}}})),
              ElementsAre(Pair(std::string("/grid/~1topology~1edges~15~1weight"),
                               HasSubstr("is a list of 1 values; '5' is not an index into "
                                         "it (an index is 0 to 0)"))));
  EXPECT_THAT(
      Errors(Expand("grid", {{"/sim/t_end/x", {1}}})),
      ElementsAre(
          Pair(std::string("/grid/~1sim~1t_end~1x"),
               HasSubstr("the scenario's /sim/t_end is number 10, which has no 'x' inside it"))));
  EXPECT_THAT(
      Errors(Expand("grid", {{"/sim/~2", {1}}})),
      ElementsAre(Pair(std::string("/grid/~1sim~1~02"), HasSubstr("is not a JSON pointer"))));
  // A key the scenario does not know is the scenario's own error, at the parameter's value.
  const SweepExpansion unknown = Expand("grid", {{"/sim/t_ned", {1}}});
  ASSERT_FALSE(unknown.errors.empty());
  EXPECT_EQ(unknown.errors[0].path, "/grid/~1sim~1t_ned/0");
}

TEST(SweepPointers, TheSummaryTableHasThePointersAsWrittenAfterTheNames) {
  const SweepExpansion out =
      Expand("grid", {{"/sim/t_end", {5}}, {"/formation/h/0/0", {"-1.5"}}, {"beta", {1}}});
  ASSERT_TRUE(out.errors.empty()) << out.errors.front().path << ": " << out.errors.front().message;
  std::vector<SweepSummaryRow> rows;
  for (const SweepPoint& p : out.points) rows.push_back({p.index, p.params, {}, "queued", {}});
  EXPECT_THAT(SweepParameterNames(rows), ElementsAre("beta", "/formation/h/0/0", "/sim/t_end"));
  const std::string csv = SweepSummaryCsv(rows);
  EXPECT_TRUE(csv.starts_with("point,beta,/formation/h/0/0,/sim/t_end,run,status,")) << csv;
  EXPECT_THAT(csv, HasSubstr("\n0,1,-1.5,5,,queued,"));
}

}  // namespace
}  // namespace guk
