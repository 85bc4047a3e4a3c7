// Steps end where the references change pieces (engine/switching_time.h). Fig. 3's R(t) has a
// kink at t = 300 s: a step ends there, to the double, and the frames after it agree with a run
// at tolerances 10⁴ times tighter (the independent route: the same equations, integrated so
// finely that their own error is below 1e-10) as closely as the frames before it do. Before the
// switching time was located, the frames of the next 15 s were up to 5.5e-7 m/s off.

#include "engine/switching_time.h"

#include <algorithm>
#include <cmath>
#include <string>
#include <vector>

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include "engine/integrator.h"
#include "engine/scenario/presets.h"
#include "engine/scenario/scenario_json.h"
#include "engine/simulation.h"
#include "tests/support/driven_dynamics.h"

namespace guk {
namespace {

Scenario Fig3(double t_end, double rtol = 1e-8, double atol = 1e-10) {
  nlohmann::json doc = *FindPreset("paper-fig3");
  doc["sim"]["t_end"] = t_end;
  doc["sim"]["rtol"] = rtol;
  doc["sim"]["atol"] = atol;
  ParseResult parsed = ParseScenario(doc);
  EXPECT_TRUE(parsed.scenario);
  return *parsed.scenario;
}

using test_support::DrivenDynamics;

TEST(SwitchingTime, TheFinderNamesTheLastDoubleOnTheOldPiece) {
  DrivenDynamics fig3(Fig3(470));
  SwitchingTimeFinder finder;
  finder.Reset(fig3.dynamics, 299.99);
  ASSERT_TRUE(finder.piecewise());  // R's ternary
  // The stages of a step from 299.99 to 300.03, computed in one pass as a trial computes them.
  fig3.dynamics.ExpectStep(299.99, 0.04, std::nullopt);
  State x(2 * fig3.model.dof, 0.0), dxdt(x.size());
  fig3.dynamics(x, dxdt, 299.99 + 0.04 * (1.0 / 5.0));
  // t <= 300 holds at 300: the last time on the first piece is 300 itself.
  EXPECT_EQ(finder.Find(fig3.dynamics, 299.99 + 0.04), 300.0);
  // A step that stays on one side finds nothing.
  fig3.dynamics.ExpectStep(299.95, 0.04, std::nullopt);
  fig3.dynamics(x, dxdt, 299.95 + 0.04 * (1.0 / 5.0));
  finder.Reset(fig3.dynamics, 299.95);
  EXPECT_EQ(finder.Find(fig3.dynamics, 299.95 + 0.04), std::nullopt);
}

TEST(SwitchingTime, AScenarioWithoutPiecesHasNoFinderWork) {
  nlohmann::json doc = *FindPreset("paper-fig3");
  doc["formation"].erase("let");
  for (auto& h : doc["formation"]["h"]) h = {"4*sin(w*t)", "4*cos(w*t)", "w*t"};
  DrivenDynamics smooth(*ParseScenario(doc).scenario);
  SwitchingTimeFinder finder;
  finder.Reset(smooth.dynamics, 0.0);
  EXPECT_FALSE(finder.piecewise());
  EXPECT_EQ(finder.Find(smooth.dynamics, 1.0), std::nullopt);
}

TEST(SwitchingTime, AStepOfFig3EndsOnRsSwitchAndTheNextStartsThere) {
  DrivenDynamics fig3(Fig3(470));
  Integrator integrator(1e-8, 1e-10);
  State x(2 * fig3.model.dof, 0.0);
  for (int k = 0; k < fig3.model.dof; ++k) x[k] = 0.1 * k;
  integrator.Restart(fig3.dynamics, 299.5, x);
  std::vector<double> ends;
  while (integrator.t_new() < 301) {
    ASSERT_EQ(integrator.Step(fig3.dynamics), StepOutcome::kAccepted);
    ends.push_back(integrator.t_new());
    if (ends.size() > 1 && ends[ends.size() - 2] == 300.0) {
      EXPECT_EQ(integrator.t_old(), 300.0);  // the next step starts on the switching time
    }
  }
  EXPECT_EQ(std::count(ends.begin(), ends.end(), 300.0), 1);
}

// The largest difference of x, y, θ, vx, vy, ω between two runs' frames in [from, to].
double LargestDifference(const std::vector<Frame>& a, const std::vector<Frame>& b, double from,
                         double to) {
  double largest = 0.0;
  for (std::size_t k = 0; k < std::min(a.size(), b.size()); ++k) {
    if (a[k].t < from || a[k].t > to) continue;
    for (std::size_t i = 0; i < a[k].robots.size(); ++i) {
      const RobotSample& p = a[k].robots[i];
      const RobotSample& q = b[k].robots[i];
      for (const double d :
           {p.x - q.x, p.y - q.y, p.theta - q.theta, p.vx - q.vx, p.vy - q.vy, p.omega - q.omega}) {
        largest = std::max(largest, std::abs(d));
      }
    }
  }
  return largest;
}

std::vector<Frame> Frames(const Scenario& scenario) {
  Simulation simulation(scenario);
  std::vector<Frame> frames{simulation.frame()};
  while (simulation.Advance()) frames.push_back(simulation.frame());
  return frames;
}

TEST(SwitchingTime, Fig3AfterTheSwitchIsAsCloseToATightRunAsBefore) {
  const std::vector<Frame> run = Frames(Fig3(320));
  const std::vector<Frame> tight = Frames(Fig3(320, 1e-12, 1e-14));
  ASSERT_EQ(run.size(), tight.size());
  const double before = LargestDifference(run, tight, 250, 299.95);
  const double after = LargestDifference(run, tight, 300, 320);
  EXPECT_LT(before, 1e-8);
  EXPECT_LT(after, 1e-8);  // 5.5e-7 (vx at t = 300) when the step crossed the kink
  RecordProperty("before", std::to_string(before));
  RecordProperty("after", std::to_string(after));
}

}  // namespace
}  // namespace guk
