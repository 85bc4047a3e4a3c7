// The drawn bounds of interval constraints that are regions in the plane
// (engine/constraint_level_sets.h) against the curves known in closed form.

#include "engine/constraint_level_sets.h"

#include <cmath>
#include <fstream>
#include <functional>
#include <numbers>
#include <sstream>

#include <gtest/gtest.h>

#include "engine/scenario/scenario_json.h"

namespace guk {
namespace {

Scenario Preset(const std::string& name, const std::function<void(nlohmann::json&)>& edit = {}) {
  std::ifstream in(GUK_SOURCE_DIR "/engine/presets/" + name + ".json");
  std::stringstream text;
  text << in.rdbuf();
  nlohmann::json doc = nlohmann::json::parse(text.str());
  if (edit) edit(doc);
  ParseResult parsed = ParseScenario(doc);
  EXPECT_TRUE(parsed.errors.empty()) << parsed.errors.front().message;
  return parsed.scenario.value();
}

TEST(ConstraintLevelSetsTest, CircleArenasBoundsAreItsTwoCircles) {
  // g = hypot(x − 10, y) below 16 (outer), acting past 15.5 (inner).
  const Scenario scenario = Preset("circle-arena");
  const PlaneGrid grid{-10, 30, -20, 20, 161, 161};  // 0.25 m cells
  const auto sets = SampleConstraintLevelSets(scenario, 0, grid);
  ASSERT_EQ(sets.size(), 1u);
  EXPECT_EQ(sets[0].name, "arena");
  ASSERT_EQ(sets[0].curves.size(), 2u);
  for (const LevelSetCurve& curve : sets[0].curves) {
    const double radius = curve.bound == "outer" ? 16 : 15.5;
    EXPECT_EQ(curve.level, radius);
    // Every end point on the circle, up to the chord error of linear interpolation along a cell
    // edge (h²/(8R) < 1e-3 m for h = 0.25); the segments close around it: their lengths sum to
    // the circumference within the same order.
    double length = 0, worst = 0;
    for (const auto& s : curve.segments) {
      worst = std::max(worst, std::abs(std::hypot(s[0] - 10, s[1]) - radius));
      worst = std::max(worst, std::abs(std::hypot(s[2] - 10, s[3]) - radius));
      length += std::hypot(s[2] - s[0], s[3] - s[1]);
    }
    EXPECT_LT(worst, 1e-3) << curve.bound;
    EXPECT_NEAR(length, 2 * std::numbers::pi * radius, 0.01 * radius) << curve.bound;
  }
}

TEST(ConstraintLevelSetsTest, AMovingObstacleIsDrawnWhereItIsAtT) {
  // obstacle-course: g = hypot(x − 20 + 0.3 t, y − 2.6), at t = 10 a disc around (17, 2.6).
  const Scenario scenario = Preset("obstacle-course");
  const auto sets = SampleConstraintLevelSets(scenario, 10, {10, 25, -5, 10, 121, 121});
  ASSERT_EQ(sets.size(), 1u);
  ASSERT_EQ(sets[0].curves.size(), 2u);  // lower bounds only: outer 1.5, inner 2.2
  const LevelSetCurve& outer = sets[0].curves[0];
  EXPECT_EQ(outer.level, 1.5);
  ASSERT_GT(outer.segments.size(), 20u);
  for (const auto& s : outer.segments) {
    // 0.125 m cells: the chord error h²/(8R) is about 1.3e-3 m.
    EXPECT_NEAR(std::hypot(s[0] - 17, s[1] - 2.6), 1.5, 2e-3);
    EXPECT_NEAR(std::hypot(s[2] - 17, s[3] - 2.6), 1.5, 2e-3);
  }
  // At t = 0 the same disc is around (20, 2.6): no point of it near (17, 2.6).
  const auto at_zero = SampleConstraintLevelSets(scenario, 0, {10, 25, -5, 10, 121, 121});
  for (const auto& s : at_zero[0].curves[0].segments) {
    EXPECT_NEAR(std::hypot(s[0] - 20, s[1] - 2.6), 1.5, 2e-3);
  }
}

TEST(ConstraintLevelSetsTest, ABoundMovesWhenItsGNamesTimeOrALet) {
  EXPECT_FALSE(LevelSetsMove(Preset("circle-arena")));
  EXPECT_TRUE(LevelSetsMove(Preset("obstacle-course")));  // hypot(x − 20 + 0.3 t, y − 2.6)
  EXPECT_TRUE(LevelSetsMove(Preset("circle-arena", [](nlohmann::json& doc) {
    doc["constraints"][0]["g"] = "hypot(x - 10, y) - R/10";  // R, a let of t
  })));
  EXPECT_FALSE(LevelSetsMove(Preset("circle-arena", [](nlohmann::json& doc) {
    doc["formation"]["params"]["tw"] = 1;
    doc["constraints"][0]["g"] = "hypot(x - 10, y) + 0*tw";  // a name containing t is not t
  })));
}

TEST(ConstraintLevelSetsTest, OnlyIntervalsOfTheirRobotsPositionAreRegions) {
  const Scenario scenario = Preset("rigid-bar", [](nlohmann::json& doc) {
    doc["constraints"].push_back({{"name", "heading"},
                                  {"kind", "interval"},
                                  {"robots", "followers"},
                                  {"g", "theta"},
                                  {"outer", {-3, 3}},
                                  {"inner", {-2, 2}}});
    doc["constraints"].push_back({{"name", "near1"},
                                  {"kind", "interval"},
                                  {"robots", {2}},
                                  {"g", "hypot(x - x[1], y - y[1])"},
                                  {"outer", {nullptr, 9}},
                                  {"inner", {nullptr, 8}}});
    doc["constraints"].push_back({{"name", "wall"},
                                  {"kind", "interval"},
                                  {"robots", "all"},
                                  {"g", "x + 0*t"},
                                  {"outer", {nullptr, 40}},
                                  {"inner", {nullptr, 39}}});
  });
  EXPECT_FALSE(IsPlaneRegion(scenario, scenario.constraints[0]));  // the bar: an equality
  EXPECT_FALSE(IsPlaneRegion(scenario, scenario.constraints[1]));  // θ
  EXPECT_FALSE(IsPlaneRegion(scenario, scenario.constraints[2]));  // another robot's x
  EXPECT_TRUE(IsPlaneRegion(scenario, scenario.constraints[3]));
  const auto sets = SampleConstraintLevelSets(scenario, 0, {0, 50, -5, 5, 11, 3});
  ASSERT_EQ(sets.size(), 1u);
  EXPECT_EQ(sets[0].constraint, 3);
  // x = 40 across the grid: one vertical segment per cell row, at x = 40 exactly.
  ASSERT_EQ(sets[0].curves[0].segments.size(), 2u);
  for (const auto& s : sets[0].curves[0].segments) {
    EXPECT_NEAR(s[0], 40, 1e-12);
    EXPECT_NEAR(s[2], 40, 1e-12);
  }
}

}  // namespace
}  // namespace guk
