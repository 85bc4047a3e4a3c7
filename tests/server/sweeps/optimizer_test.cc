// NLopt's searches of an optimisation study (server/sweeps/optimizer.h), with every evaluation
// a simulation run here in the process: on paper-fig6 it beats a 12 × 12 grid of the same box,
// and the same definition gives the same points in the same order.

#include "server/sweeps/optimizer.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <limits>
#include <string>
#include <thread>
#include <vector>

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include "engine/diagnostics.h"
#include "engine/scenario/presets.h"
#include "engine/scenario/summary.h"
#include "engine/scenario/sweep.h"
#include "engine/simulation.h"

namespace guk::sweeps {
namespace {

using nlohmann::json;

// paper-fig6 over 120 s (the paper's 470 s): every gain pair of the box settles well before,
// and the claim below is stated for this horizon (docs/sweeps.md).
json Fig6Short() {
  json doc = *FindPreset("paper-fig6");
  doc["sim"]["t_end"] = 120;
  return doc;
}

json Summarise(const Scenario& scenario) {
  Simulation simulation(scenario);
  while (!simulation.done()) simulation.Advance();
  return SummaryJson(simulation, Diagnose(scenario));
}

// The points of a plan run two at a time; a point that is no scenario gives null.
std::vector<json> RunPoints(const SweepPlan& plan, std::size_t first,
                            const std::vector<json>& params) {
  std::vector<json> summaries(params.size());
  for (std::size_t from = 0; from < params.size(); from += 2) {
    std::vector<std::thread> threads;
    for (std::size_t i = from; i < std::min(params.size(), from + 2); ++i) {
      threads.emplace_back([&, i] {
        PointResult point = MakePoint(plan, first + i, params[i]);
        if (point.point) summaries[i] = Summarise(point.point->scenario);
      });
    }
    for (std::thread& t : threads) t.join();
  }
  return summaries;
}

SweepPlan Plan(const json& definition) {
  json sweep = {{"kind", "sweep"}, {"scenario", Fig6Short()}};
  sweep.update(definition);
  SweepPlan plan = PlanSweep(sweep, [](const std::string&) { return std::nullopt; });
  EXPECT_TRUE(plan.errors.empty())
      << plan.errors.front().path << ": " << plan.errors.front().message;
  return plan;
}

const json kFig6Study = json::parse(R"({"optimize": {
    "parameters": {"alpha": [0.5, 12], "beta": [0.05, 4]},
    "objective": "settling_time", "constraints": ["min_boundary_distance >= 0.2"],
    "algorithm": "cobyla", "budget": 60, "starts": 2, "seed": 1}})");

TEST(Optimizer, OnPaperFig6CobylaBeatsTheBestFeasiblePointOfA12By12GridIn60Evaluations) {
  // The grid: 12 evenly spaced values of each bound, the constraint checked on every point.
  std::vector<double> alphas, betas;
  for (int i = 0; i < 12; ++i) {
    alphas.push_back(0.5 + (12 - 0.5) * i / 11.0);
    betas.push_back(0.05 + (4 - 0.05) * i / 11.0);
  }
  const SweepPlan grid = Plan({{"grid", {{"alpha", alphas}, {"beta", betas}}}});
  const SweepPlan study = Plan(kFig6Study);
  const std::vector<json> grid_summaries = RunPoints(grid, 0, PointParameters(grid));
  double grid_best = std::numeric_limits<double>::infinity();
  json grid_best_at;
  for (std::size_t k = 0; k < grid_summaries.size(); ++k) {
    const OptimizeFigures f = EvaluateFigures(*study.optimize, grid_summaries[k]);
    if (f.feasible && f.objective < grid_best) {
      grid_best = f.objective;
      grid_best_at = PointParameters(grid, k);
    }
  }
  ASSERT_TRUE(std::isfinite(grid_best));

  const OptimizeOutcome outcome = RunOptimization(
      *study.optimize,
      [&](std::size_t first, const std::vector<json>& p) { return RunPoints(study, first, p); });
  ASSERT_TRUE(outcome.best);
  const OptimizeEvaluation& best = outcome.evaluations[*outcome.best];
  std::printf(
      "12 x 12 grid: best feasible settling_time %.6g s at %s (144 runs)\n"
      "cobyla: %.6g s at %s after %zu evaluations (stop: %s)\n",
      grid_best, grid_best_at.dump().c_str(), best.figures.objective, best.params.dump().c_str(),
      outcome.evaluations.size(), outcome.stop.c_str());
  EXPECT_LE(outcome.evaluations.size(), 60u);
  EXPECT_TRUE(best.figures.feasible);
  EXPECT_LE(best.figures.objective, grid_best);
  // The incumbent of every evaluation is the best feasible one so far.
  std::optional<std::size_t> incumbent;
  for (const OptimizeEvaluation& e : outcome.evaluations) {
    if (e.figures.feasible &&
        (!incumbent || e.figures.objective < outcome.evaluations[*incumbent].figures.objective)) {
      incumbent = e.point;
    }
    EXPECT_EQ(e.incumbent, incumbent) << "point " << e.point;
  }
  EXPECT_EQ(incumbent, outcome.best);
}

// The points and their order, as the study would store them.
std::vector<std::pair<int, json>> Sequence(const SweepPlan& plan) {
  const OptimizeOutcome outcome = RunOptimization(
      *plan.optimize,
      [&](std::size_t first, const std::vector<json>& p) { return RunPoints(plan, first, p); });
  std::vector<std::pair<int, json>> points;
  for (const OptimizeEvaluation& e : outcome.evaluations) points.emplace_back(e.start, e.params);
  return points;
}

TEST(Optimizer, TheSameSeedAndAlgorithmGiveTheSamePointsInTheSameOrder) {
  for (const char* algorithm : {"cobyla", "isres", "neldermead"}) {
    json definition = kFig6Study;
    definition["optimize"]["algorithm"] = algorithm;
    definition["optimize"]["budget"] = 9;
    definition["optimize"]["starts"] = 3;
    definition["scenario"] = Fig6Short();
    definition["scenario"]["sim"]["t_end"] = 20;
    const SweepPlan plan = Plan(definition);
    const auto first = Sequence(plan);
    EXPECT_EQ(first.size(), 9u) << algorithm;
    EXPECT_EQ(Sequence(plan), first) << algorithm;
    // Round by round in start order: 0, 1, 2, 0, 1, 2, …
    for (std::size_t k = 0; k < first.size(); ++k) {
      EXPECT_EQ(first[k].first, static_cast<int>(k % 3)) << algorithm << " point " << k;
    }
    definition["optimize"]["seed"] = 2;
    EXPECT_NE(Sequence(Plan(definition)), first) << algorithm;
  }
}

TEST(Optimizer, AStudyWithNoFeasiblePointSaysSo) {
  json definition = kFig6Study;
  definition["optimize"]["constraints"] = {"min_boundary_distance >= 100"};
  definition["optimize"]["budget"] = 4;
  definition["optimize"]["starts"] = 1;
  definition["scenario"] = Fig6Short();
  definition["scenario"]["sim"]["t_end"] = 10;
  const SweepPlan plan = Plan(definition);
  const OptimizeOutcome outcome = RunOptimization(
      *plan.optimize,
      [&](std::size_t first, const std::vector<json>& p) { return RunPoints(plan, first, p); });
  EXPECT_FALSE(outcome.best);
  EXPECT_EQ(outcome.stop, "no_feasible_point");
  EXPECT_EQ(OptimizeOutcomeJson(*plan.optimize, outcome)["best"], nullptr);
}

}  // namespace
}  // namespace guk::sweeps
