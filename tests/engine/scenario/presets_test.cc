// The paper's presets run end to end: the facts of §5 and DESIGN §3's independent checkpoints.

#include <cmath>
#include <fstream>
#include <map>
#include <sstream>

#include <gtest/gtest.h>

#include "engine/region_geometry.h"
#include "engine/scenario/presets.h"
#include "engine/scenario/scenario_json.h"
#include "engine/scenario/sweep.h"
#include "engine/simulation.h"

namespace guk {
namespace {

Scenario LoadPreset(const std::string& name) {
  const std::optional<nlohmann::json> doc = FindPreset(name);
  EXPECT_TRUE(doc.has_value()) << name;
  ParseResult parsed = ParseScenario(*doc);
  EXPECT_TRUE(parsed.errors.empty())
      << parsed.errors.front().path << ": " << parsed.errors.front().message;
  return *parsed.scenario;
}

// The frames at the given times, from one full run.
struct Recorded {
  std::map<long, Frame> frames;  // by index
  std::vector<Frame> all;
  RunStatus status;
  std::optional<Breach> breach;
};

Recorded RunRecorded(const Scenario& scenario, const std::vector<double>& times,
                     bool keep_all = false) {
  Simulation sim(scenario);
  Recorded out;
  std::vector<long> wanted;
  for (double t : times) wanted.push_back(std::lround(t / scenario.sim.dt_out));
  auto keep = [&](const Frame& f) {
    for (long k : wanted) {
      if (k == f.index) out.frames[k] = f;
    }
    if (keep_all) out.all.push_back(f);
  };
  keep(sim.frame());
  while (!sim.done()) {
    if (sim.Advance()) keep(sim.frame());
  }
  out.status = sim.status();
  out.breach = sim.breach();
  return out;
}

class Fig3Test : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    recorded_ = new Recorded(RunRecorded(LoadPreset("paper-fig3"), {3.8, 3.9, 10, 50, 470}, true));
  }
  static void TearDownTestSuite() { delete recorded_; }
  static const Frame& At(double t) { return recorded_->frames.at(std::lround(t / 0.1)); }
  static Recorded* recorded_;
};
Recorded* Fig3Test::recorded_ = nullptr;

// DESIGN §3 checkpoints, computed independently; tolerance 1e-5 of the quantity's scale.
TEST_F(Fig3Test, MatchesTheIndependentCheckpoints) {
  EXPECT_EQ(recorded_->status, RunStatus::kCompleted);
  const Frame& f10 = At(10);
  const double e10[] = {1.837867, 1.689382, 0.542010, 1.831134};
  for (int i = 1; i <= 4; ++i) EXPECT_NEAR(f10.robots[i].e_norm, e10[i - 1], 2e-6) << i;
  EXPECT_NEAR(f10.robots[0].x, 0.992656, 2e-6);
  EXPECT_NEAR(f10.robots[0].y, 0.619120, 2e-6);
  EXPECT_NEAR(f10.robots[1].x, -1.873955, 2e-6);
  EXPECT_NEAR(f10.robots[1].y, 5.724959, 2e-6);
  EXPECT_NEAR(f10.robots[1].uce_r, 0.060165, 2e-6);
  EXPECT_NEAR(f10.robots[1].uce_l, 0.060137, 2e-6);

  const Frame& f50 = At(50);
  const double e50[] = {0.011678, 0.010300, 0.003430, 0.011381};
  for (int i = 1; i <= 4; ++i) EXPECT_NEAR(f50.robots[i].e_norm, e50[i - 1], 2e-6) << i;
  EXPECT_NEAR(f50.robots[0].x, 4.999958, 2e-6);
  EXPECT_NEAR(f50.robots[0].y, 2.598050, 2e-6);
  EXPECT_NEAR(f50.robots[1].x, -0.558333, 2e-6);
  EXPECT_NEAR(f50.robots[1].y, 3.460791, 2e-6);
  EXPECT_NEAR(f50.robots[1].uce_r, 0.033059, 2e-6);
  EXPECT_NEAR(f50.robots[1].uce_l, 0.033059, 2e-6);

  const Frame& f470 = At(470);
  for (int i = 1; i <= 4; ++i) EXPECT_LT(f470.robots[i].e_norm, 1e-9) << i;
  EXPECT_NEAR(f470.robots[0].x, 47.0, 2e-6);
  EXPECT_NEAR(f470.robots[0].y, -1.220210, 2e-6);
  EXPECT_NEAR(f470.robots[1].x, 44.064083, 2e-6);
  EXPECT_NEAR(f470.robots[1].y, 1.973675, 2e-6);
  EXPECT_NEAR(f470.robots[1].uce_r, 0.078174, 2e-6);
  EXPECT_NEAR(f470.robots[1].uce_l, 0.078174, 2e-6);
}

TEST_F(Fig3Test, LeaderEndsOnItsPathAndRobotsLeaveTheDrawnRegion) {
  // §5.1: q₀ = (0.1t, 3 sin(2πt/300), 0); some robots leave the region early and late.
  const Frame& end = At(470);
  EXPECT_NEAR(end.robots[0].x, 47.0, 1e-6);
  EXPECT_NEAR(end.robots[0].y, 3 * std::sin(2 * M_PI * 470 / 300), 1e-6);
  EXPECT_NEAR(end.robots[0].theta, 0.0, 1e-6);
  ASSERT_TRUE(recorded_->breach.has_value());
  EXPECT_EQ(recorded_->breach->robot, 2);  // DESIGN §3: robot 2 at t = 3.9
  EXPECT_NEAR(recorded_->breach->t, 3.9, 1e-12);
  const Box outer{-10, 50, -15, 15};
  double early_outside = 0, late_excursion = 0;
  for (const Frame& f : recorded_->all) {
    for (const RobotSample& r : f.robots) {
      if (f.t < 50 && !InsideOuterBox(outer, r.x, r.y))
        early_outside = std::max(early_outside, 1.0);
      if (f.t > 400) late_excursion = std::max(late_excursion, r.x - 50.0);
    }
  }
  EXPECT_EQ(early_outside, 1.0);
  EXPECT_NEAR(late_excursion, 1.2089, 1e-4);  // DESIGN §3: 1.2089 m past x = 50 near the end
  for (const Frame& f : recorded_->all) EXPECT_FALSE(f.region_active);  // drawn, not enforced
}

TEST(Fig6Test, StaysInsideTheRegionAndKeepsTheFormation) {
  const Scenario scenario = LoadPreset("paper-fig6");
  const Recorded r = RunRecorded(scenario, {470}, true);
  EXPECT_EQ(r.status, RunStatus::kCompleted);
  EXPECT_FALSE(r.breach.has_value());
  const Box& outer = scenario.region->outer;
  bool active_at_start = false, active_near_end = false;
  for (const Frame& f : r.all) {
    for (const RobotSample& s : f.robots) {
      ASSERT_TRUE(InsideOuterBox(outer, s.x, s.y)) << "t = " << f.t;
    }
    if (f.t < 10 && f.region_active) active_at_start = true;
    if (f.t > 400 && f.region_active) active_near_end = true;
    if (!f.region_active) {
      for (const RobotSample& s : f.robots) EXPECT_EQ(s.uci_r, 0.0);
    }
  }
  EXPECT_TRUE(active_at_start);
  EXPECT_TRUE(active_near_end);
  // The region moves the whole formation; it does not bend it (DESIGN §2).
  for (int i = 1; i <= 4; ++i) EXPECT_LT(r.frames.at(4700).robots[i].e_norm, 1e-6) << i;
}

// With `wheels` only P U acts: the lateral row of Fᶜ is dropped, so every robot keeps the
// nonholonomic constraint sinθ ẋ − cosθ ẏ = 0 it starts with, and the paper's formation, whose
// headings θ = wt do not point along the circular paths, is not reached.
TEST(WheelsTest, Fig3WithWheelsKeepsTheRobotsNonholonomicAndMissesTheFormation) {
  Scenario scenario = LoadPreset("paper-fig3");
  scenario.sim.actuation = Actuation::kWheels;
  const Recorded wheels = RunRecorded(scenario, {470}, true);
  EXPECT_EQ(wheels.status, RunStatus::kCompleted);
  double max_lateral = 0;
  for (const Frame& f : wheels.all) {
    for (const RobotSample& r : f.robots) {
      max_lateral =
          std::max(max_lateral, std::abs(std::sin(r.theta) * r.vx - std::cos(r.theta) * r.vy));
    }
  }
  EXPECT_LT(max_lateral, 1e-7);
  double final_total = wheels.frames.at(4700).e_norm_total;
  EXPECT_GT(final_total, 1.0);
  double max_unrealizable = 0;
  for (const Frame& f : wheels.all)
    max_unrealizable = std::max(max_unrealizable, f.unrealizable_force);
  EXPECT_GT(max_unrealizable, 1.0);

  // Ideal actuation applies the lateral force too: the robots slide sideways.
  const Recorded ideal = RunRecorded(LoadPreset("paper-fig3"), {10});
  const RobotSample& r = ideal.frames.at(100).robots[1];
  EXPECT_GT(std::abs(std::sin(r.theta) * r.vx - std::cos(r.theta) * r.vy), 1e-2);
}

TEST(Fig9Test, SweepPresetExpandsToThePapersThreePairs) {
  const std::optional<nlohmann::json> doc = FindPreset("paper-fig9");
  ASSERT_TRUE(doc && IsSweep(*doc));
  const SweepExpansion sweep =
      ExpandSweep(*doc, [](const std::string& n) { return FindPreset(n); });
  ASSERT_TRUE(sweep.errors.empty());
  ASSERT_EQ(sweep.points.size(), 3u);
  const double pairs[3][2] = {{2, 1}, {4, 1}, {2, 4}};
  for (int k = 0; k < 3; ++k) {
    EXPECT_EQ(sweep.points[k].scenario.gains.alpha, pairs[k][0]);
    EXPECT_EQ(sweep.points[k].scenario.gains.beta, pairs[k][1]);
    EXPECT_TRUE(sweep.points[k].scenario.region->enforce);
  }
}

}  // namespace
}  // namespace guk
