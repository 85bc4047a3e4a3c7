// The scenario key `constraints` (engine/scenario/constraints.cc): what is read, its defaults,
// and every error under its JSON pointer.

#include "engine/scenario/constraints.h"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include "engine/diagnostics.h"
#include "tests/engine/scenario/scenario_test_util.h"

namespace guk::scenario_test {
namespace {

using ::testing::Contains;
using ::testing::Pair;

json WithConstraints(const std::string& text) {
  return With(Minimal(), "/constraints", json::parse(text));
}

TEST(ConstraintsJsonTest, ReadsTheIssuesExampleWithItsDefaults) {
  json doc = WithConstraints(R"json([
    {"name": "arena", "kind": "interval", "robots": "all", "g": "hypot(x + 1, y)",
     "outer": [null, 12], "inner": [null, 11]},
    {"name": "rock", "kind": "interval", "robots": "followers", "g": "hypot(x - 10 - 0.2*t, y - 2)",
     "outer": [0.5, null], "inner": [0.6, null], "level": "safety", "gamma1": 2},
    {"name": "spacing", "kind": "separation", "robots": "followers", "outer": 0.4, "inner": 0.8},
    {"name": "bar", "kind": "equality", "phi": "hypot(x[2] - x[1], y[2] - y[1]) - 1",
     "alpha": 3, "beta": 2, "level": "safety"}])json");
  const Scenario s = ParseValid(doc);
  ASSERT_EQ(s.constraints.size(), 4u);
  EXPECT_EQ(s.constraints[0].level, ConstraintLevel::kRegion);
  EXPECT_EQ(s.constraints[0].robot_set, ConstraintRobots::kAll);
  EXPECT_FALSE(s.constraints[0].outer_lo.has_value());
  EXPECT_EQ(s.constraints[0].outer_hi, 12.0);
  EXPECT_EQ(s.constraints[1].level, ConstraintLevel::kSafety);
  EXPECT_EQ(s.constraints[1].gamma1, 2.0);
  EXPECT_FALSE(s.constraints[1].gamma2.has_value());  // the scenario's
  EXPECT_EQ(s.constraints[2].kind, ConstraintKind::kSeparation);
  EXPECT_EQ(s.constraints[2].Robots(3), (std::vector<int>{1, 2}));
  EXPECT_EQ(s.constraints[3].kind, ConstraintKind::kEquality);
  // Written back and read again, the same constraints.
  EXPECT_EQ(ParseValid(ScenarioToJson(s)).constraints, s.constraints);
}

TEST(ConstraintsJsonTest, EqualitiesDefaultToTheFormationLevelAndTheScenarioGains) {
  const Scenario s = ParseValid(WithConstraints(
      R"json([{"name": "bar", "kind": "equality", "phi": "hypot(x[2] - x[1], y[2] - y[1]) - 1"}])json"));
  EXPECT_EQ(s.constraints[0].level, ConstraintLevel::kFormation);
  EXPECT_EQ(s.constraints[0].alpha, 4.0);
  EXPECT_EQ(s.constraints[0].beta, 0.5);
}

TEST(ConstraintsJsonTest, BadConstraintsAreErrorsUnderTheirPointers) {
  const ErrorList errors = ErrorsOf(WithConstraints(R"json([
    {"name": "a", "kind": "interval", "g": "x + q", "outer": [0, 10], "inner": [1, 9]},
    {"name": "b", "kind": "interval", "g": "x", "outer": [0, 10], "inner": [1, 11]},
    {"name": "c", "kind": "interval", "g": "x", "outer": [0, null], "inner": [1, 2]},
    {"name": "d", "kind": "interval", "g": "x", "robots": [1, 5], "outer": [-9, 9], "inner": [-8, 8]},
    {"name": "e", "kind": "separation", "outer": 1, "inner": 0.5},
    {"name": "f", "kind": "wall"},
    {"name": "g", "kind": "equality", "phi": "x[9]", "level": "top"},
    {"name": "h", "kind": "interval", "g": "x", "outer": [null, null], "inner": [0, 1], "gama1": 1}
  ])json"));
  EXPECT_THAT(errors, Contains(Pair("/constraints/0/g", "col 5: unknown name 'q'")));
  EXPECT_THAT(errors, Contains(Pair("/constraints/1/inner",
                                    "must lie strictly inside outer [0, 10] (outer lo < inner lo "
                                    "≤ inner hi < outer hi), got [1, 11]")));
  EXPECT_THAT(errors, Contains(Pair("/constraints/2/inner",
                                    "must bound the same sides as outer [0, null], got [1, 2]")));
  EXPECT_THAT(errors, Contains(Pair("/constraints/3/robots/1",
                                    "robot id 5 is out of range, the robots are 0 to 2")));
  EXPECT_THAT(errors,
              Contains(Pair("/constraints/4/inner", "must be greater than outer (1), got 0.5")));
  EXPECT_THAT(errors,
              Contains(Pair("/constraints/5/kind",
                            "unknown kind \"wall\", valid: equality, interval, separation")));
  EXPECT_THAT(errors, Contains(Pair("/constraints/6/level",
                                    "unknown level \"top\", valid: safety, formation, region")));
  EXPECT_THAT(errors, Contains(Pair("/constraints/6/phi",
                                    "col 1: robot id 9 in 'x[9]' is out of range, the robots are "
                                    "0 to 2")));
  EXPECT_THAT(errors, Contains(Pair("/constraints/7/outer",
                                    "must bound at least one side, got [null, null]")));
  EXPECT_THAT(errors, Contains(Pair("/constraints/7/gama1", ::testing::StartsWith("unknown key"))));
}

TEST(ConstraintsJsonTest, AnInitialStateOutsideAnOuterBoundIsAnError) {
  // Robot 2 starts at x = −2.
  EXPECT_THAT(ErrorsOf(WithConstraints(
                  R"json([{"name": "wall", "kind": "interval", "g": "x", "outer": [-1.5, null],
                       "inner": [-1, null]}])json")),
              Contains(Pair("/constraints/0/outer",
                            "robot 2 starts at g = -2, not strictly inside outer [-1.5, null]")));
  // Robots 0 and 1 start 1 apart (robots: "all" by default).
  EXPECT_THAT(ErrorsOf(WithConstraints(
                  R"json([{"name": "gap", "kind": "separation", "outer": 1, "inner": 2}])json")),
              Contains(Pair("/constraints/0/outer",
                            "robots 0 and 1 start 1 apart, not more than outer 1")));
}

TEST(ConstraintsJsonTest, NamesAreUnique) {
  EXPECT_THAT(
      ErrorsOf(WithConstraints(R"json([
    {"name": "a", "kind": "separation", "outer": 0.1, "inner": 0.2},
    {"name": "a", "kind": "separation", "outer": 0.1, "inner": 0.2}])json")),
      Contains(Pair("/constraints/1/name", "constraint \"a\" is named twice (names are unique)")));
}

}  // namespace
}  // namespace guk::scenario_test

namespace guk::scenario_test {
namespace {

TEST(ConstraintsJsonTest, ValidateWarnsWhenALevelHasNoNullSpaceLeftAtTimeZero) {
  // Safety equalities on every coordinate of both robots of a one-follower scenario: nothing is
  // left for the formation.
  json doc = json::parse(R"json({
    "version": 1,
    "robots": {"initial": [{}, {"x": -1}]},
    "topology": {"leader": [{"to": 1, "weight": 1}]},
    "formation": {"h": [["-1", "0", "0"]]},
    "gains": {"alpha": 4, "beta": 0.5},
    "sim": {"t_end": 1}
  })json");
  json all = json::array();
  for (const char* phi : {"x[0]", "y[0]", "theta[0]", "x[1] + 1", "y[1]", "theta[1]"}) {
    all.push_back({{"name", std::string("pin ") + phi},
                   {"kind", "equality"},
                   {"phi", phi},
                   {"level", "safety"}});
  }
  const Diagnostics pinned = Diagnose(ParseValid(With(doc, "/constraints", all)));
  EXPECT_THAT(pinned.warnings,
              Contains(::testing::StartsWith(
                  "the null space left for the formation at t = 0 is empty: the safety rows of "
                  "'pin x[0]', 'pin y[0]'")));
  // The leader's three coordinates fixed at the formation level take the common motions the
  // region level would act in.
  json leader = json::array();
  for (const char* phi : {"x[0]", "y[0]", "theta[0]"}) {
    leader.push_back({{"name", std::string("hold ") + phi}, {"kind", "equality"}, {"phi", phi}});
  }
  leader.push_back(
      {{"name", "wall"}, {"kind", "interval"}, {"g", "x"}, {"outer", {-5, 5}}, {"inner", {-4, 4}}});
  const Diagnostics held = Diagnose(ParseValid(With(doc, "/constraints", leader)));
  EXPECT_THAT(held.warnings,
              Contains("the null space left for the region level at t = 0 is empty: 'wall' "
                       "cannot act without breaking the levels above"));
  // Without constraints, no such warning.
  for (const std::string& w : Diagnose(ParseValid(doc)).warnings) {
    EXPECT_EQ(w.find("null space left"), std::string::npos) << w;
  }
}

}  // namespace
}  // namespace guk::scenario_test
