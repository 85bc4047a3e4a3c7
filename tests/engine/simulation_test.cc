// Simulation as a library user drives it (no CLI, no HTTP): frame times, the one breach
// detector, the tan-wrap guard's warning, the held region flag, SetControls' verdict, the
// closest pair and the stall guard.

#include "engine/simulation.h"

#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <string>
#include <vector>

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include "engine/diagnostics.h"
#include "engine/region_geometry.h"
#include "engine/scenario/diagnostics_json.h"
#include "engine/scenario/scenario_json.h"
#include "engine/scenario/summary.h"
#include "tests/support/small_scenario.h"

namespace guk {
namespace {

Scenario Parse(const std::string& text) {
  ParseResult parsed = ParseScenario(nlohmann::json::parse(text));
  EXPECT_TRUE(parsed.errors.empty())
      << parsed.errors.front().path << ": " << parsed.errors.front().message;
  return *parsed.scenario;
}

// A leader on a straight path and two followers in a line behind it; `extra` goes into the
// root object (region, sim overrides).
Scenario Line(const std::string& spacing, const std::string& extra, const std::string& t_end) {
  return Parse(R"({"version": 1, "name": "line",
    "robots": {"initial": [{}, {"x": -1, "y": 0.5}, {"x": -2}]},
    "topology": {"edges": [{"from": 1, "to": 2, "weight": 1}], "leader": [{"to": 1, "weight": 1}]},
    "leader": {"q": ["0.2*t", "0", "0"]},
    "formation": {"h": [["-)" +
               spacing + R"(", "0", "0"], ["-2*)" + spacing + R"(", "0", "0"]]},
    "gains": {"alpha": 2, "beta": 1})" +
               extra + R"(,
    "sim": {"t_end": )" +
               t_end + "}}");
}

TEST(SimulationTest, FrameTimesAreTheDecimals) {
  Simulation sim(Line("1", "", "130"));
  while (sim.Advance()) {
    char decimal[32];
    std::snprintf(decimal, sizeof decimal, "%ld.%ld", sim.frame().index / 10,
                  sim.frame().index % 10);
    ASSERT_EQ(sim.frame().t, std::strtod(decimal, nullptr)) << decimal;
  }
  EXPECT_EQ(sim.status(), RunStatus::kCompleted);
  EXPECT_EQ(sim.frame().index, 1300);
  EXPECT_EQ(sim.frame().t, 130.0);
}

// Two followers behind a leader on a line, with the formation section given.
Scenario WithFormation(const std::string& formation) {
  return Parse(R"json({"version": 1, "name": "formation",
    "robots": {"initial": [{}, {"x": -1, "y": 0.5}, {"x": -2}]},
    "topology": {"edges": [{"from": 1, "to": 2, "weight": 1}], "leader": [{"to": 1, "weight": 1}]},
    "leader": {"q": ["0.2*t", "0", "0"]},
    "gains": {"alpha": 2, "beta": 1}, "sim": {"t_end": 1},
    "formation": )json" +
               formation + "}");
}

TEST(SimulationTest, AFailureFromAReferenceNamesTheLetAndTheDerivativeThatIsNotFinite) {
  // R = sqrt(t): its value is 0 at t = 0 but its d/dt = 1/(2√t) is +∞ there, and so are ḣ of
  // both followers, which use R.
  Simulation sim(WithFormation(
      R"json({"let": {"R": "sqrt(t)"}, "h": [["-R", "0", "0"], ["0", "-2*R", "0"]]})json"));
  while (sim.Advance()) {
  }
  ASSERT_EQ(sim.status(), RunStatus::kFailed);
  EXPECT_NE(
      sim.failure().find("the d/dt of /formation/let/R (used by /formation/h/0/0) is inf at t = 0"),
      std::string::npos)
      << sim.failure();

  // An h entry that is not finite by itself is named with its own path: ḧ of t^1.5 is
  // 0.75/√t, +∞ at t = 0.
  Simulation h_entry(WithFormation(R"json({"h": [["-1", "0", "0"], ["-2", "t^1.5", "0"]]})json"));
  while (h_entry.Advance()) {
  }
  ASSERT_EQ(h_entry.status(), RunStatus::kFailed);
  EXPECT_NE(h_entry.failure().find("of /formation/h/1/1 is "), std::string::npos)
      << h_entry.failure();
  EXPECT_NE(h_entry.failure().find(" at t = 0"), std::string::npos) << h_entry.failure();
}

TEST(SimulationTest, ABreachBetweenFramesIsTheFirstFrameOutsideInAnUnenforcedRegion) {
  // The leader drives out of the drawn box at x = 3 (0.2 t = 3 at t = 15): not enforced, the
  // run completes, the breach is the first frame with a robot at or past the boundary.
  Simulation sim(Line("1", R"(, "region": {"enforce": false, "outer": {"x": [-5, 3], "y": [-5, 5]},
    "inner": {"x": [-4, 2], "y": [-4, 4]}})",
                      "20"));
  double first_outside = -1;
  while (sim.Advance()) {
    const RobotSample& leader = sim.frame().robots[0];
    if (first_outside < 0 && !InsideOuterBox({-5, 3, -5, 5}, leader.x, leader.y)) {
      first_outside = sim.frame().t;
    }
  }
  EXPECT_EQ(sim.status(), RunStatus::kCompleted);
  ASSERT_TRUE(sim.breach());
  EXPECT_EQ(sim.breach()->robot, 0);
  EXPECT_EQ(sim.breach()->t, first_outside);
  EXPECT_NEAR(first_outside, 15.0, 0.15);
  EXPECT_FALSE(sim.region_active());  // not enforced: never active
}

TEST(SimulationTest, AnEnforcedRegionRefusesStepsNearTheBoundaryAndRecordsTheGuard) {
  // 30 m between two robots in a 20 m box: the region only moves the formation as a whole, so
  // it cannot keep both inside. Steps whose stages leave the box are refused (the tan-wrap
  // guard, recorded as a warning) until none of 1e-12 s stays inside: breached.
  Simulation sim(Line("15", R"(, "region": {"outer": {"x": [-10, 10], "y": [-10, 10]},
    "inner": {"x": [-9, 9], "y": [-9, 9]}})",
                      "20"));
  bool was_active = false;
  while (sim.Advance()) {
    was_active = was_active || sim.frame().region_active;
    ASSERT_EQ(sim.frame().region_active, sim.region_active());  // one flag, copied out
  }
  EXPECT_TRUE(was_active);
  EXPECT_EQ(sim.status(), RunStatus::kBreached);
  ASSERT_TRUE(sim.breach());
  const WarningRecord& wraps = sim.warnings()[WarningKind::kTanWrap];
  EXPECT_GT(wraps.count, 0);
  EXPECT_EQ(sim.breach()->robot, wraps.last_robot);
  EXPECT_NE(sim.failure().find("no step of at least 1e-12 s stays inside"), std::string::npos);
  // Every frame that was computed had all robots strictly inside.
  for (const RobotSample& r : sim.frame().robots)
    EXPECT_TRUE(InsideOuterBox({-10, 10, -10, 10}, r.x, r.y));

  const nlohmann::json summary = SummaryJson(sim, Diagnose(sim.scenario()));
  ASSERT_EQ(summary["warnings"].size(), 1u);
  EXPECT_EQ(summary["warnings"][0]["kind"], "tan_wrap");
  EXPECT_EQ(summary["warnings"][0]["count"], wraps.count);
}

TEST(SimulationTest, StepsThatStallShortOfWhereAStageLeftTheBoxAreABreach) {
  // A follower asked to be 30 m from its leader in a 20 m box: the leader is pressed into the
  // wall. Stages that reach past it are refused, and the steps short of it shrink below any
  // step as the region force diverges there (the error test, not the guard, refuses the last
  // ones): no step of at least 1e-12 s stays inside, so the run is breached, not failed.
  nlohmann::json doc = test_support::SmallScenarioDocument();
  doc["formation"]["h"][0][0] = "30";
  doc["sim"]["t_end"] = 20;
  doc["region"] = nlohmann::json::parse(R"({"outer": {"x": [-10, 10], "y": [-10, 10]},
    "inner": {"x": [-9, 9], "y": [-9, 9]}})");
  Simulation sim(Parse(doc.dump()));
  while (sim.Advance()) {
  }
  EXPECT_EQ(sim.status(), RunStatus::kBreached) << sim.failure();
  ASSERT_TRUE(sim.breach());
  const WarningRecord& wraps = sim.warnings()[WarningKind::kTanWrap];
  ASSERT_GT(wraps.count, 0);
  EXPECT_EQ(sim.breach()->robot, wraps.last_robot);
  EXPECT_EQ(sim.breach()->robot, 0);
  EXPECT_LE(sim.breach()->t, wraps.last_t);  // it stalled short of the stage that left
  EXPECT_NE(sim.failure().find("no step of at least 1e-12 s stays inside"), std::string::npos);
}

TEST(SimulationTest, SetControlsRefusesARegionThatCannotHoldTheRobotsAndAppliesOneThatCan) {
  Simulation sim(Line("1", "", "10"));
  for (int k = 0; k < 20; ++k) ASSERT_TRUE(sim.Advance());
  const double leader_x = sim.frame().robots[0].x;  // ≈ 0.4
  Controls tight = sim.controls();
  tight.region = RegionConfig{true, {-10, leader_x, -10, 10}, {-9, leader_x - 0.5, -9, 9}};
  const ControlsVerdict refused = sim.SetControls(tight);
  EXPECT_FALSE(refused.applied);
  EXPECT_EQ(refused.path, "/region/outer");
  EXPECT_NE(refused.message.find("robot 0 is at ("), std::string::npos) << refused.message;
  EXPECT_FALSE(sim.controls().region);  // unchanged

  Controls roomy = sim.controls();
  roomy.gains.alpha = 3;
  roomy.region = RegionConfig{true, {-10, 10, -10, 10}, {-0.5, 9, -9, 9}};  // robot 2 is outside
  const ControlsVerdict applied = sim.SetControls(roomy);
  EXPECT_TRUE(applied.applied);
  EXPECT_EQ(applied.t, 2.0);
  EXPECT_EQ(sim.controls().gains.alpha, 3);
  ASSERT_TRUE(sim.Advance());
  // The flag was sampled again at t = 2 with the new region, so it holds from that frame on.
  EXPECT_TRUE(sim.region_active());
}

TEST(SimulationTest, TheClosestPairOfEveryFrameAndOfTheRun) {
  Simulation sim(Line("1", "", "10"));
  double closest = INFINITY, closest_t = -1;
  while (true) {
    const Frame& f = sim.frame();
    // Three robots: the distance of the pair named, and no pair closer.
    const auto& r = f.robots;
    auto distance = [&](int i, int j) {
      const double dx = r[j].x - r[i].x, dy = r[j].y - r[i].y;
      return std::sqrt(dx * dx + dy * dy);  // as the grid computes it, to the last bit
    };
    const double d01 = distance(0, 1), d02 = distance(0, 2), d12 = distance(1, 2);
    EXPECT_EQ(f.min_robot_distance, std::min({d01, d02, d12})) << f.t;
    if (f.min_robot_distance < closest) {
      closest = f.min_robot_distance;
      closest_t = f.t;
    }
    if (!sim.Advance()) break;
  }
  ASSERT_TRUE(sim.metrics().min_robot_distance);
  EXPECT_EQ(sim.metrics().min_robot_distance->distance, closest);
  EXPECT_EQ(sim.metrics().min_robot_distance->t, closest_t);
  const nlohmann::json summary = SummaryJson(sim, Diagnose(sim.scenario()));
  EXPECT_EQ(summary["min_robot_distance"]["distance"], closest);
  EXPECT_EQ(summary["min_robot_distance"]["t"], closest_t);
  EXPECT_EQ(summary["min_robot_distance"]["robots"].size(), 2u);
}

TEST(SimulationTest, SettlingTimeIsWhereTheErrorStaysBelowAThousandthOfItsPeak) {
  Simulation sim(Line("1", "", "40"));
  std::vector<double> times{sim.frame().t}, e_norm_totals{sim.frame().e_norm_total};
  while (sim.Advance()) {
    times.push_back(sim.frame().t);
    e_norm_totals.push_back(sim.frame().e_norm_total);
  }
  const SummaryAccumulator& m = sim.metrics();
  EXPECT_EQ(m.final_e_norm_total, e_norm_totals.back());
  const auto settling = m.settling.Value();
  ASSERT_TRUE(settling);
  const double threshold = 1e-3 * m.max_e_norm_total;
  // Every frame from the settling time on is below the threshold; the frame before is not.
  for (std::size_t k = 0; k < times.size(); ++k) {
    if (times[k] >= *settling) {
      ASSERT_LT(e_norm_totals[k], threshold) << times[k];
    } else if (times[k + 1] == *settling) {
      EXPECT_GE(e_norm_totals[k], threshold);
    }
  }
  EXPECT_GT(*settling, 0.0);
  EXPECT_LT(m.settling.kept(), times.size() / 2);  // the decay's frames, not the run's
}

}  // namespace
}  // namespace guk
