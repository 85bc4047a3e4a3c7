// A Monte Carlo sweep's distributions (engine/scenario/sweep.cc): every draw must be a finite
// number, so a distribution that could draw ±∞ is refused where it is written.

#include "engine/scenario/sweep.h"

#include <optional>
#include <string>

#include <gmock/gmock.h>
#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include "tests/engine/scenario/scenario_test_util.h"

namespace guk {
namespace {

using nlohmann::json;
using ::testing::HasSubstr;

SweepExpansion ExpandRandom(const std::string& parameter, const json& distribution) {
  json sweep = {{"kind", "sweep"}, {"scenario", scenario_test::Minimal()}};
  sweep["random"] = {{"count", 4}, {"seed", 1u}, {parameter, distribution}};
  return ExpandSweep(sweep, [](const std::string&) { return std::nullopt; });
}

TEST(SweepRandom, ASigmaWhoseDrawsOverflowIsRefusedAtTheSigma) {
  for (const char* parameter : {"alpha", "initial.position", "initial.speed"}) {
    const SweepExpansion out = ExpandRandom(parameter, {{"normal", {0, 1e308}}});
    ASSERT_EQ(out.errors.size(), 1u)
        << parameter << ": " << out.errors.front().path << ": " << out.errors.front().message;
    EXPECT_EQ(out.errors[0].path, std::string("/random/") + parameter + "/normal/1");
    EXPECT_THAT(out.errors[0].message,
                HasSubstr("sigma 1e+308 is so large that draws mean + sigma·z"));
    EXPECT_THAT(out.errors[0].message, HasSubstr("overflow to ±inf"));
    EXPECT_THAT(out.errors[0].message, HasSubstr("sigma must be at most 2.09"));
    EXPECT_TRUE(out.points.empty());
  }
  // The largest σ it names draws finite numbers (here the scenario then refuses their sign).
  const SweepExpansion out = ExpandRandom("initial.theta", {{"normal", {0, 2e307}}});
  for (const ValidationError& error : out.errors) {
    EXPECT_THAT(error.message, ::testing::Not(HasSubstr("inf"))) << error.path;
  }
}

TEST(SweepRandom, AUniformRangeWiderThanTheLargestDoubleIsRefused) {
  const SweepExpansion out = ExpandRandom("initial.theta", {{"uniform", {-1e308, 1e308}}});
  ASSERT_EQ(out.errors.size(), 1u) << out.errors.front().path;
  EXPECT_EQ(out.errors[0].path, "/random/initial.theta/uniform");
  EXPECT_THAT(out.errors[0].message, HasSubstr("b - a = 1e+308 - -1e+308 overflows to +inf"));
  EXPECT_THAT(out.errors[0].message, HasSubstr("not finite"));
}

}  // namespace
}  // namespace guk
