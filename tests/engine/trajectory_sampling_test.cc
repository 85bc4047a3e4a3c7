// SampleTrajectory against the closed forms of the expressions it samples: q₀ʳ(t) and hᵢ(t)
// written with std::sin/std::cos, at the window's sample times.

#include "engine/trajectory_sampling.h"

#include <cmath>
#include <variant>

#include <gtest/gtest.h>

#include "tests/engine/scenario/scenario_test_util.h"

namespace guk {
namespace {

using scenario_test::json;
using scenario_test::Minimal;
using scenario_test::ParseValid;

Model TwoFollowersOnACircle() {
  json doc = Minimal();
  doc["leader"] = {{"mode", "reference"}, {"q", {"0.5*t", "3*sin(t)", "0"}}};
  doc["formation"]["h"] = {{"2*cos(t)", "2*sin(t)", "t"}, {"-2*cos(t)", "-2*sin(t)", "0"}};
  return BuildModel(ParseValid(doc));
}

TEST(SampleTrajectory, SamplesTheLeaderPathAndOffsetsAtEvenlySpacedTimesEndingAtTo) {
  const Model model = TwoFollowersOnACircle();
  const TrajectoryWindow window{1, 4, 7, true};
  const auto sampled = SampleTrajectory(model, window);
  ASSERT_TRUE(std::holds_alternative<TrajectorySamples>(sampled));
  const TrajectorySamples& out = std::get<TrajectorySamples>(sampled);
  ASSERT_EQ(out.t.size(), 7u);
  ASSERT_EQ(out.leader.size(), 7u);
  ASSERT_EQ(out.h.size(), 7u * 6);
  EXPECT_EQ(out.t.front(), 1.0);
  EXPECT_EQ(out.t.back(), 4.0) << "the last sample is `to` itself";
  constexpr double kTolerance = 1e-12;  // the compiled expressions against libm
  for (std::size_t k = 0; k < out.t.size(); ++k) {
    const double t = out.t[k];
    EXPECT_NEAR(t, 1 + 0.5 * static_cast<double>(k), kTolerance);
    EXPECT_NEAR(out.leader[k][0], 0.5 * t, kTolerance);
    EXPECT_NEAR(out.leader[k][1], 3 * std::sin(t), kTolerance);
    EXPECT_EQ(out.leader[k][2], 0.0);
    const double* h = &out.h[6 * k];
    EXPECT_NEAR(h[0], 2 * std::cos(t), kTolerance);
    EXPECT_NEAR(h[1], 2 * std::sin(t), kTolerance);
    EXPECT_NEAR(h[2], t, kTolerance);
    EXPECT_NEAR(h[3], -2 * std::cos(t), kTolerance);
    EXPECT_NEAR(h[4], -2 * std::sin(t), kTolerance);
    EXPECT_EQ(h[5], 0.0);
  }
}

TEST(SampleTrajectory, OneSampleIsFromAndNoFormationLeavesTheOffsetsOut) {
  const auto sampled = SampleTrajectory(TwoFollowersOnACircle(), {2, 9, 1, false});
  const TrajectorySamples& out = std::get<TrajectorySamples>(sampled);
  EXPECT_EQ(out.t, std::vector<double>{2.0});
  EXPECT_EQ(out.leader.size(), 1u);
  EXPECT_TRUE(out.h.empty());
}

TEST(SampleTrajectory, NamesTheFirstValueThatIsNotFinite) {
  json doc = Minimal();
  doc["formation"]["h"] = {{"-1", "0", "0"}, {"-2", "0", "exp(t)"}};
  const Model model = BuildModel(ParseValid(doc));
  const auto sampled = SampleTrajectory(model, {0, 1000, 11, true});
  ASSERT_TRUE(std::holds_alternative<NonFiniteSample>(sampled));
  const NonFiniteSample& bad = std::get<NonFiniteSample>(sampled);
  EXPECT_FALSE(bad.leader);
  EXPECT_EQ(bad.row, 1u);
  EXPECT_EQ(bad.column, 2u);
  EXPECT_EQ(bad.t, 800.0) << "exp(700) is finite, exp(800) is not";
  // Without the offsets there is nothing that is not finite.
  EXPECT_TRUE(
      std::holds_alternative<TrajectorySamples>(SampleTrajectory(model, {0, 1000, 11, false})));
}

}  // namespace
}  // namespace guk
