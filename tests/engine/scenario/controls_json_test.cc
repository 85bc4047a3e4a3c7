// The public readers of a live `set` (engine/scenario/controls_json.h): the server's commands
// are checked with the parser's own rules and words.

#include "engine/scenario/controls_json.h"

#include <gtest/gtest.h>

#include "engine/scenario/error_format.h"

namespace guk {
namespace {

using nlohmann::json;

TEST(ControlsJsonTest, AGainMustBeAPositiveFiniteNumberAndTheErrorSaysWhere) {
  std::vector<ValidationError> errors;
  EXPECT_EQ(ReadGain(json(2.5), "/alpha", errors), 2.5);
  EXPECT_TRUE(errors.empty());

  EXPECT_FALSE(ReadGain(json(-1), "/beta", errors));
  EXPECT_FALSE(ReadGain(json(0), "/gamma1", errors));
  EXPECT_FALSE(ReadGain(json("fast"), "/gamma2", errors));
  ASSERT_EQ(errors.size(), 3u);
  EXPECT_EQ(errors[0].path, "/beta");
  EXPECT_EQ(errors[0].message, "must be > 0, got -1");
  EXPECT_EQ(errors[1].path, "/gamma1");
  EXPECT_EQ(errors[2].path, "/gamma2");
  EXPECT_EQ(errors[2].message, "must be a number, got string \"fast\"");
}

TEST(ControlsJsonTest, ARegionIsReadAsInAScenarioWithoutLookingAtRobots) {
  std::vector<ValidationError> errors;
  const auto region = ReadRegionBoxes(json::parse(R"({"outer": {"x": [-10, 50], "y": [-15, 15]},
                      "inner": {"x": [-9.5, 49.5], "y": [-14.5, 14.5]}})"),
                                      errors);
  ASSERT_TRUE(region) << (errors.empty() ? "" : errors[0].message);
  EXPECT_TRUE(region->enforce);
  EXPECT_EQ(region->outer, (Box{-10, 50, -15, 15}));
  EXPECT_EQ(FormatBox(region->inner), "x∈[-9.5,49.5], y∈[-14.5,14.5]");

  errors.clear();
  ReadRegionBoxes(json::parse(R"({"outer": {"x": [-10, 50], "y": [-15, 15]},
                                  "inner": {"x": [-11, 49.5], "y": [-14.5, 14.5]}})"),
                  errors);
  ASSERT_EQ(errors.size(), 1u);
  EXPECT_EQ(errors[0].path, "/region/inner/x");
  EXPECT_EQ(errors[0].message,
            "must lie strictly inside the outer box's x range [-10, 50], got [-11, 49.5]");
}

TEST(ErrorFormatTest, QuoteAndDescribeWordWhatWasFound) {
  EXPECT_EQ(Quote("abc"), "\"abc\"");
  EXPECT_EQ(Describe(json(3)), "number 3");
  EXPECT_EQ(Describe(json::array()), "an array");
  EXPECT_EQ(Describe(json()), "null");
  EXPECT_EQ(Pointer("/topology", "a/b~c"), "/topology/a~1b~0c");
}

}  // namespace
}  // namespace guk
