// An optimisation study's definition (engine/scenario/sweep_optimize.h): what is refused and
// where, and how a run's summary becomes the objective, the constraint margins and feasibility.

#include "engine/scenario/sweep_optimize.h"

#include <cmath>
#include <string>
#include <vector>

#include <gmock/gmock.h>
#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include "engine/scenario/sweep.h"
#include "engine/scenario/sweep_random.h"
#include "tests/engine/scenario/scenario_test_util.h"

namespace guk {
namespace {

using nlohmann::json;
using ::testing::HasSubstr;

json Definition() {
  return json::parse(R"({"parameters": {"beta": [0.05, 4], "alpha": [0.5, 12]},
                         "objective": "settling_time + 0.2*max_abs_uce",
                         "constraints": ["min_boundary_distance >= 0.2", "steps <= 1e6"],
                         "algorithm": "cobyla", "budget": 150, "starts": 4, "seed": 1})");
}

std::vector<ValidationError> ErrorsOf(const json& definition) {
  std::vector<ValidationError> errors;
  ReadOptimize(definition, 100000, errors);
  return errors;
}

TEST(SweepOptimize, TheIssuesDefinitionIsReadWithItsParametersInCanonicalOrder) {
  std::vector<ValidationError> errors;
  const auto spec = ReadOptimize(Definition(), 100000, errors);
  ASSERT_TRUE(spec) << errors.front().path << ": " << errors.front().message;
  ASSERT_EQ(spec->parameters.size(), 2u);
  EXPECT_EQ(spec->parameters[0].key, "alpha");
  EXPECT_EQ(spec->parameters[0].lower, 0.5);
  EXPECT_EQ(spec->parameters[1].key, "beta");
  EXPECT_EQ(spec->budget, 150u);
  EXPECT_EQ(spec->starts, 4);
  ASSERT_EQ(spec->constraints.size(), 2u);
  EXPECT_TRUE(spec->constraints[0].at_least);
  EXPECT_FALSE(spec->constraints[1].at_least);
}

TEST(SweepOptimize, BadDefinitionsAreRefusedWhereTheyAreWritten) {
  const auto first = [](const json& d) {
    const std::vector<ValidationError> errors = ErrorsOf(d);
    return errors.empty() ? std::pair<std::string, std::string>{}
                          : std::pair{errors[0].path, errors[0].message};
  };
  json d = Definition();
  d["algorithm"] = "lbfgs";
  EXPECT_EQ(first(d).first, "/optimize/algorithm");
  EXPECT_THAT(first(d).second, HasSubstr("valid: cobyla, bobyqa, neldermead, sbplx, isres, crs2"));
  d = Definition();
  d["objective"] = "settling_tme";
  EXPECT_EQ(first(d).first, "/optimize/objective");
  EXPECT_THAT(first(d).second, HasSubstr("col 1: unknown name 'settling_tme'"));
  EXPECT_THAT(first(d).second, HasSubstr("the figures are final_e_norm_total"));
  d = Definition();
  d["constraints"][1] = "steps <= (1e6";
  EXPECT_EQ(first(d).first, "/optimize/constraints/1");
  EXPECT_THAT(first(d).second, HasSubstr("col "));
  d["constraints"][1] = "steps == 3";
  EXPECT_THAT(first(d).second, HasSubstr("must be \"EXPRESSION >= EXPRESSION\""));
  d = Definition();
  d["parameters"]["beta"] = {4, 0.05};
  EXPECT_EQ(first(d).first, "/optimize/parameters/beta");
  d["parameters"]["beta"] = {-1e308, 1e308};  // the box's width overflows
  EXPECT_EQ(first(d).first, "/optimize/parameters/beta");
  d = Definition();
  d["parameters"]["initial.theta"] = {0, 1};
  EXPECT_EQ(first(d).first, "/optimize/parameters/initial.theta");
  d = Definition();
  d["parameters"]["/sim/~2"] = {0, 1};
  EXPECT_EQ(first(d).first, "/optimize/parameters/~1sim~1~02");
  d = Definition();
  d["budget"] = 3;  // fewer evaluations than starts
  const std::vector<ValidationError> errors = ErrorsOf(d);
  ASSERT_EQ(errors.size(), 1u);
  EXPECT_EQ(errors[0].path, "/optimize/budget");
  d = Definition();
  d["budget"] = -1;
  EXPECT_EQ(first(d).first, "/optimize/budget");
  d["budget"] = 9;  // a signed integer, as a document built in code holds it
  d["starts"] = 3;
  EXPECT_TRUE(ErrorsOf(d).empty());
  d = Definition();
  d["budgte"] = 3;
  EXPECT_EQ(first(d).first, "/optimize/budgte");
}

TEST(SweepOptimize, ABreachedOrFailedRunIsInfeasibleAndTheMarginsAreTheConstraintsSlack) {
  std::vector<ValidationError> errors;
  const OptimizeSpec spec = *ReadOptimize(Definition(), 100000, errors);
  json summary = {{"status", "completed"},        {"settling_time", 10.0}, {"max_abs_uce", 5.0},
                  {"min_boundary_distance", 0.5}, {"steps", 1000},         {"breach", nullptr}};
  OptimizeFigures f = EvaluateFigures(spec, summary);
  EXPECT_TRUE(f.feasible);
  EXPECT_DOUBLE_EQ(f.objective, 11.0);
  ASSERT_EQ(f.margins.size(), 2u);
  EXPECT_DOUBLE_EQ(f.margins[0], 0.2 - 0.5);
  EXPECT_DOUBLE_EQ(f.margins[1], 1000 - 1e6);

  summary["min_boundary_distance"] = 0.1;
  EXPECT_FALSE(EvaluateFigures(spec, summary).feasible);
  summary["min_boundary_distance"] = 0.5;
  summary["breach"] = {{"t", 3.0}, {"robot", 2}};
  f = EvaluateFigures(spec, summary);
  EXPECT_FALSE(f.feasible);
  EXPECT_FALSE(f.completed);
  EXPECT_DOUBLE_EQ(f.objective, 11.0);  // still a number NLopt can use
  summary["breach"] = nullptr;
  summary["status"] = "failed";
  EXPECT_FALSE(EvaluateFigures(spec, summary).feasible);
  summary["status"] = "completed";
  summary["settling_time"] = nullptr;  // never settled: no objective
  f = EvaluateFigures(spec, summary);
  EXPECT_FALSE(f.feasible);
  EXPECT_TRUE(std::isnan(f.objective));
  EXPECT_FALSE(EvaluateFigures(spec, nullptr).feasible);
}

TEST(SweepOptimize, StartsAreTheMiddleThenSeededUniformDraws) {
  std::vector<ValidationError> errors;
  const OptimizeSpec spec = *ReadOptimize(Definition(), 100000, errors);
  const std::vector<std::vector<double>> starts = StartPoints(spec);
  ASSERT_EQ(starts.size(), 4u);
  EXPECT_EQ(starts[0], (std::vector<double>{6.25, 2.025}));
  SweepRandom random(1);
  for (std::size_t s = 1; s < 4; ++s) {
    EXPECT_EQ(starts[s][0], random.Draw({Distribution::kUniform, 0.5, 12}));
    EXPECT_EQ(starts[s][1], random.Draw({Distribution::kUniform, 0.05, 4}));
  }
}

TEST(SweepOptimize, ASweepWithOptimizeIsPlannedWithItsBudgetAsTheBound) {
  const json sweep = {
      {"kind", "sweep"}, {"scenario", scenario_test::Minimal()}, {"optimize", Definition()}};
  const SweepPlan plan = PlanSweep(sweep, [](const std::string&) { return std::nullopt; });
  ASSERT_TRUE(plan.errors.empty()) << plan.errors.front().path << plan.errors.front().message;
  EXPECT_EQ(plan.kind, SweepKind::kOptimize);
  EXPECT_EQ(plan.count, 150u);
  // A point it tries is an ordinary point; a value the scenario refuses is reported at its bound.
  PointResult point = MakePoint(plan, 3, {{"alpha", 2.5}, {"beta", 1.0}});
  ASSERT_TRUE(point.point);
  EXPECT_EQ(point.point->document["gains"]["alpha"], 2.5);
  point = MakePoint(plan, 3, {{"alpha", -2.5}, {"beta", 1.0}});
  ASSERT_FALSE(point.errors.empty());
  EXPECT_EQ(point.errors[0].path, "/optimize/parameters/alpha");
  EXPECT_THAT(point.errors[0].message, HasSubstr("point 3 tried -2.5: must be > 0"));
}

}  // namespace
}  // namespace guk
