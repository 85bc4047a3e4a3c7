// The presets of constraints given as data (engine/presets/{obstacle-course, circle-arena,
// crossing, rigid-bar, closing-walls}.json), each with the claim its description makes.

#include <cmath>
#include <cstdio>
#include <fstream>
#include <functional>
#include <numbers>
#include <sstream>
#include <vector>

#include <gtest/gtest.h>

#include "engine/scenario/scenario_json.h"
#include "engine/simulation.h"
#include "engine/user_constraints.h"

namespace guk {
namespace {

nlohmann::json LoadPreset(const std::string& name) {
  std::ifstream in(GUK_SOURCE_DIR "/engine/presets/" + name + ".json");
  std::stringstream text;
  text << in.rdbuf();
  return nlohmann::json::parse(text.str());
}

Scenario Parse(const nlohmann::json& doc) {
  ParseResult result = ParseScenario(doc);
  EXPECT_TRUE(result.errors.empty())
      << result.errors.front().path << ": " << result.errors.front().message;
  return result.scenario.value_or(Scenario{});
}

// Runs to the end, calling on_frame for every frame; returns the simulation's status.
RunStatus RunAll(const Scenario& scenario, const std::function<void(const Simulation&)>& on_frame,
                 const ConstraintSolver** solver_out = nullptr) {
  static std::unique_ptr<Simulation> keep;  // the last run, for its figures
  keep = std::make_unique<Simulation>(scenario);
  on_frame(*keep);
  while (keep->Advance()) on_frame(*keep);
  if (solver_out != nullptr) *solver_out = keep->constraints();
  return keep->status();
}

double Hypot(const RobotSample& r, double x, double y) { return std::hypot(r.x - x, r.y - y); }

TEST(ConstraintPresetsTest, ObstacleCourseShiftsTheFormationAsAWholeAtRegionAndSafety) {
  const nlohmann::json doc = LoadPreset("obstacle-course");
  double min_g[2] = {1e9, 1e9};
  double max_error[2] = {0, 0};
  std::vector<double> positions[2];
  for (int level = 0; level < 2; ++level) {
    nlohmann::json d = doc;
    d["constraints"][0]["level"] = level == 0 ? "region" : "safety";
    const RunStatus status = RunAll(Parse(d), [&](const Simulation& sim) {
      const Frame& f = sim.frame();
      for (const RobotSample& r : f.robots) {
        min_g[level] = std::min(min_g[level], Hypot(r, 20 - 0.3 * f.t, 2.6));
        positions[level].push_back(r.x);
        positions[level].push_back(r.y);
      }
      if (f.t > 10) max_error[level] = std::max(max_error[level], f.e_norm_total);
    });
    EXPECT_EQ(status, RunStatus::kCompleted) << "level " << level;
  }
  // No robot's g below its outer bound 1.5 in any frame, and the rock came within the inner band
  // (the force acted).
  EXPECT_GT(min_g[0], 1.5);
  EXPECT_GT(min_g[1], 1.5);
  EXPECT_LT(min_g[0], 2.2);
  // A common motion leaves e unchanged: the formation shifts as a whole.
  EXPECT_LT(max_error[0], 1e-6);
  // At safety the two pressed robots move first and the formation follows with the common motion
  // that satisfies both rows, the motion level region finds: the same frames.
  ASSERT_EQ(positions[0].size(), positions[1].size());
  double worst = 0;
  for (std::size_t k = 0; k < positions[0].size(); ++k) {
    worst = std::max(worst, std::abs(positions[0][k] - positions[1][k]));
  }
  EXPECT_LT(worst, 1e-5);
  std::printf("obstacle-course: min g %.4f (region) %.4f (safety), levels differ by %.3g m\n",
              min_g[0], min_g[1], worst);
}

TEST(ConstraintPresetsTest, CircleArenaKeepsEveryRobotInsideTheDisc) {
  const ConstraintSolver* solver = nullptr;
  double max_radius = 0;
  const RunStatus status = RunAll(
      Parse(LoadPreset("circle-arena")),
      [&](const Simulation& sim) {
        for (const RobotSample& r : sim.frame().robots) {
          max_radius = std::max(max_radius, Hypot(r, 10, 0));
        }
      },
      &solver);
  EXPECT_EQ(status, RunStatus::kCompleted);
  EXPECT_LT(max_radius, 16.0);
  EXPECT_GT(max_radius, 15.5);  // the disc did push back
  ASSERT_NE(solver, nullptr);
  EXPECT_GT(solver->figures()[0].frames_active, 0);
  EXPECT_NEAR(solver->figures()[0].min_margin, 16.0 - max_radius, 1e-12);
}

double MinFollowerDistance(const Frame& f) {
  double d = 1e9;
  for (std::size_t i = 1; i < f.robots.size(); ++i) {
    for (std::size_t j = i + 1; j < f.robots.size(); ++j) {
      d = std::min(d, std::hypot(f.robots[i].x - f.robots[j].x, f.robots[i].y - f.robots[j].y));
    }
  }
  return d;
}

TEST(ConstraintPresetsTest, CrossingKeepsPairsApartOnlyWithTheSeparation) {
  const nlohmann::json doc = LoadPreset("crossing");
  double with = 1e9, without = 1e9;
  EXPECT_EQ(RunAll(Parse(doc),
                   [&](const Simulation& sim) {
                     with = std::min(with, MinFollowerDistance(sim.frame()));
                   }),
            RunStatus::kCompleted);
  nlohmann::json free = doc;
  free.erase("constraints");
  EXPECT_EQ(RunAll(Parse(free),
                   [&](const Simulation& sim) {
                     without = std::min(without, MinFollowerDistance(sim.frame()));
                   }),
            RunStatus::kCompleted);
  EXPECT_GT(with, 0.4);
  EXPECT_LT(without, 0.4);
}

TEST(ConstraintPresetsTest, RigidBarHoldsAtSafetyAndConflictsAtFormation) {
  const nlohmann::json doc = LoadPreset("rigid-bar");
  double max_phi_late = 0, e_at_35 = 0, e_at_40 = 0;
  const ConstraintSolver* solver = nullptr;
  EXPECT_EQ(RunAll(
                Parse(doc),
                [&](const Simulation& sim) {
                  const Frame& f = sim.frame();
                  const double phi =
                      std::hypot(f.robots[2].x - f.robots[1].x, f.robots[2].y - f.robots[1].y) -
                      2.5;
                  if (f.t >= 20) max_phi_late = std::max(max_phi_late, std::abs(phi));
                  if (std::abs(f.t - 35) < 1e-9) e_at_35 = f.e_norm_total;
                  e_at_40 = f.e_norm_total;
                },
                &solver),
            RunStatus::kCompleted);
  EXPECT_LT(max_phi_late, 1e-6);
  // The formation settles in what the bar leaves: ‖e‖ no longer changes, and it is not zero (the
  // square cannot hold with the bar).
  EXPECT_LT(std::abs(e_at_40 - e_at_35), 1e-4 * e_at_40);
  EXPECT_GT(e_at_40, 0.1);
  ASSERT_NE(solver, nullptr);

  nlohmann::json at_formation = doc;
  at_formation["constraints"][0]["level"] = "formation";
  double max_phi_formation = 0;
  EXPECT_EQ(RunAll(
                Parse(at_formation),
                [&](const Simulation& sim) {
                  const Frame& f = sim.frame();
                  const double phi =
                      std::hypot(f.robots[2].x - f.robots[1].x, f.robots[2].y - f.robots[1].y) -
                      2.5;
                  if (f.t >= 20) max_phi_formation = std::max(max_phi_formation, std::abs(phi));
                },
                &solver),
            RunStatus::kCompleted);
  // Neither the bar nor the square holds: the least-squares answer, reported with the names.
  EXPECT_GT(max_phi_formation, 1e-3);
  ASSERT_NE(solver, nullptr);
  ASSERT_FALSE(solver->conflicts().empty());
  EXPECT_EQ(solver->conflicts()[0].level, "formation");
  EXPECT_EQ(solver->conflicts()[0].names, (std::vector<std::string>{"bar", "formation"}));
  EXPECT_GT(solver->conflicts()[0].max_residual, 1e-3);
}

TEST(ConstraintPresetsTest, ClosingWallsDeformTheFormationAtSafetyAndBreachAtRegion) {
  // g = y/w(t), w = 3 − 2s(t): 3 before t = 5, 1 from t = 15 to 30, 3 again after t = 40. Every
  // robot's g is recomputed here from its position; the squeeze is t in [15, 30].
  const nlohmann::json doc = LoadPreset("closing-walls");
  const auto w = [](double t) {
    const auto ramp = [](double u) {
      return (1 - std::cos(std::numbers::pi * std::min(std::max(u, 0.0), 10.0) / 10)) / 2;
    };
    return 3 - 2 * (ramp(t - 5) - ramp(t - 30));
  };
  double max_abs_g = 0, min_error_squeezed = 1e9, final_error = 0;
  EXPECT_EQ(RunAll(Parse(doc),
                   [&](const Simulation& sim) {
                     const Frame& f = sim.frame();
                     for (const RobotSample& r : f.robots) {
                       max_abs_g = std::max(max_abs_g, std::abs(r.y / w(f.t)));
                     }
                     if (f.t >= 15 && f.t <= 30) {
                       min_error_squeezed = std::min(min_error_squeezed, f.e_norm_total);
                     }
                     final_error = f.e_norm_total;
                   }),
            RunStatus::kCompleted);
  // Inside the corridor in every frame, with the robots pressed to within the inner band's edge.
  EXPECT_LT(max_abs_g, 1.0);
  EXPECT_GT(max_abs_g, 0.8);
  // The robots left the formation: the square's ±1.5 m do not fit between walls ±1 m.
  EXPECT_GT(min_error_squeezed, 2.0);
  EXPECT_LT(final_error, 1e-2);  // and came back once the walls opened

  nlohmann::json at_region = doc;
  at_region["constraints"][0]["level"] = "region";
  Simulation region(Parse(at_region));
  double max_error_region = region.frame().e_norm_total;
  while (region.Advance()) {
    max_error_region = std::max(max_error_region, region.frame().e_norm_total);
  }
  const RunStatus status = region.status();
  ASSERT_TRUE(region.breach().has_value());
  EXPECT_EQ(region.breach()->constraint, "walls");
  const double breach_t = region.breach()->t;
  // Level region moves the formation only as a whole, which no squeeze from both sides permits:
  // the formation keeps its shape and a robot leaves the corridor.
  EXPECT_EQ(status, RunStatus::kBreached);
  EXPECT_LT(max_error_region, 1e-9);
  EXPECT_GT(breach_t, 10);
  EXPECT_LT(breach_t, 15);
}

}  // namespace
}  // namespace guk
