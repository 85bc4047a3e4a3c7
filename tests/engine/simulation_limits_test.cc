// Simulation::Advance cut short by a stop flag or a deadline (issue 8 item 2): a frame of 10¹⁵
// control instants still ends when asked, a cut frame resumes exactly where it was, and
// validation bounds the control instants of a run.

#include <atomic>
#include <chrono>
#include <cstring>

#include <gtest/gtest.h>

#include "engine/scenario/presets.h"
#include "engine/scenario/scenario_json.h"
#include "engine/simulation.h"

namespace guk {
namespace {

using Clock = std::chrono::steady_clock;

nlohmann::json Fig6(double t_end, double dt_out, double control_dt) {
  nlohmann::json doc = *FindPreset("paper-fig6");
  doc["sim"]["t_end"] = t_end;
  doc["sim"]["dt_out"] = dt_out;
  doc["sim"]["control_dt"] = control_dt;
  return doc;
}

Scenario Parse(const nlohmann::json& doc, const ScenarioLimits& limits = {}) {
  ParseResult parsed = ParseScenario(doc, limits);
  EXPECT_TRUE(parsed.errors.empty())
      << parsed.errors.front().path << ": " << parsed.errors.front().message;
  return *parsed.scenario;
}

bool SameBits(const Frame& a, const Frame& b) {
  if (a.index != b.index || a.t != b.t || a.region_active != b.region_active ||
      a.robots.size() != b.robots.size()) {
    return false;
  }
  return std::memcmp(a.robots.data(), b.robots.data(), a.robots.size() * sizeof(RobotSample)) == 0;
}

TEST(SimulationLimitsTest, ARunOfTenToTheFifteenControlInstantsIsRefusedAtControlDt) {
  for (const auto& [dt_out, control_dt] : {std::pair{1e9, 1e-6}, std::pair{1e4, 1e-5}}) {
    const ParseResult parsed = ParseScenario(Fig6(1e9, dt_out, control_dt));
    ASSERT_FALSE(parsed.errors.empty());
    EXPECT_EQ(parsed.errors.front().path, "/sim/control_dt");
    EXPECT_NE(parsed.errors.front().message.find("control instants, the limit is 100000000"),
              std::string::npos)
        << parsed.errors.front().message;
  }
  // The paper's own runs are far below the limit.
  EXPECT_TRUE(ParseScenario(*FindPreset("paper-fig6")).errors.empty());
}

TEST(SimulationLimitsTest, AStopFlagEndsAFrameThatWouldNeverEnd) {
  ScenarioLimits limits;
  limits.max_control_instants = 1e30;
  Simulation sim(Parse(Fig6(1e9, 1e9, 1e-6), limits));
  std::atomic<bool> stop{true};
  EXPECT_EQ(sim.Advance(AdvanceLimits{std::nullopt, &stop}), AdvanceResult::kStopped);
  EXPECT_TRUE(sim.within_frame());
  EXPECT_EQ(sim.frame().index, 0);
  EXPECT_FALSE(sim.done());
}

TEST(SimulationLimitsTest, ADeadlineEndsAFrameThatWouldNeverEnd) {
  ScenarioLimits limits;
  limits.max_control_instants = 1e30;
  Simulation sim(Parse(Fig6(1e9, 1e4, 1e-5), limits));
  const auto deadline = Clock::now() + std::chrono::milliseconds(20);
  EXPECT_EQ(sim.Advance(AdvanceLimits{deadline, nullptr}), AdvanceResult::kOutOfBudget);
  EXPECT_TRUE(sim.within_frame());
  EXPECT_EQ(sim.frame().index, 0);
}

TEST(SimulationLimitsTest, AFrameCutShortAnywhereGivesTheSameFramesBitForBit) {
  // 10 000 control instants per frame with the region acting: cuts fall inside frames.
  const Scenario scenario = Parse(Fig6(300, 100, 0.01));
  Simulation whole(scenario);
  Simulation cut(scenario);
  int cuts = 0;
  for (int frame = 0; frame < 3; ++frame) {
    ASSERT_TRUE(whole.Advance());
    for (;;) {
      // An expired deadline: every call goes as far as one check and stops there.
      const AdvanceResult result = cut.Advance(AdvanceLimits{Clock::now(), nullptr});
      if (result == AdvanceResult::kFrame) break;
      ASSERT_EQ(result, AdvanceResult::kOutOfBudget);
      ++cuts;
    }
    EXPECT_TRUE(SameBits(whole.frame(), cut.frame())) << "frame " << whole.frame().index;
    EXPECT_EQ(whole.steps(), cut.steps());
  }
  EXPECT_GT(cuts, 20);
  EXPECT_EQ(whole.status(), cut.status());
}

TEST(SimulationLimitsTest, NoLimitsIsThePlainAdvance) {
  const Scenario scenario = Parse(Fig6(1, 0.1, 0.01));
  Simulation plain(scenario);
  Simulation limited(scenario);
  std::atomic<bool> stop{false};
  while (plain.Advance()) {
    ASSERT_EQ(limited.Advance(AdvanceLimits{Clock::now() + std::chrono::hours(1), &stop}),
              AdvanceResult::kFrame);
    ASSERT_TRUE(SameBits(plain.frame(), limited.frame()));
  }
  EXPECT_EQ(limited.Advance(AdvanceLimits{}), AdvanceResult::kNoFrame);
  EXPECT_EQ(plain.status(), RunStatus::kCompleted);
}

}  // namespace
}  // namespace guk
