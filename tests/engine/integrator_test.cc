// The integrator driven by hand, without a Simulation around it:
// - it announces each step's stage times before it tries the step (Dynamics::ExpectStep), so
//   that the references compute them in one pass of the expression graph. An announced time
//   that odeint does not ask for costs a lane; a time it asks for that was not announced is
//   computed alone. Every stage time of Fig. 3 is an announced one, and so is every frame's;
// - a stage outside the outer box is recorded by the guard, and the step retried shorter, so
//   the accepted states stay inside;
// - AdvanceTo stops with kStalled at its step budget, where it stands.

#include "engine/integrator.h"

#include <vector>

#include <gtest/gtest.h>

#include "engine/constraint_stack.h"

#include "engine/scenario/presets.h"
#include "engine/scenario/scenario_json.h"
#include "tests/support/driven_dynamics.h"

namespace guk {
namespace {

TEST(Integrator, EveryStageTimeIsOneItAnnounced) {
  ParseResult parsed = ParseScenario(*FindPreset("paper-fig3"));
  ASSERT_TRUE(parsed.scenario);
  test_support::DrivenDynamics fig3(*parsed.scenario);
  const Model& model = fig3.model;
  Dynamics& dynamics = fig3.dynamics;
  Integrator integrator(parsed.scenario->sim.rtol, parsed.scenario->sim.atol);
  State x(2 * model.dof, 0.0);
  for (int k = 0; k < model.dof; ++k) x[k] = 0.1 * k;
  integrator.Restart(dynamics, 0.0, x);
  const References::Scratch& scratch = fig3.ws.reference_scratch;
  EXPECT_EQ(scratch.computed_alone, 1);  // the restart's t = 0
  while (integrator.t_new() < 320) {     // across R's switch at t = 300
    ASSERT_EQ(integrator.Step(dynamics), StepOutcome::kAccepted);
  }
  // Five distinct times per try (the last stage's t + dt is also the next step's first, which
  // the workspace keeps): rejected tries read lanes too, so at least five per accepted step.
  // One more time is computed alone: just after R's switch at t = 300, where the step after it
  // takes its first derivative on the new piece (engine/switching_time.h).
  EXPECT_EQ(scratch.computed_alone, 2);
  EXPECT_GE(scratch.read_from_lanes, 5 * integrator.steps());
  EXPECT_GT(integrator.steps(), 1000);

  // Frames: the step that reaches a frame's instant announces it too, so the frame's
  // evaluation there (ComputeFrame's CalcAcceleration) reads a lane as well.
  const long before = scratch.read_from_lanes;
  for (int k = 3201; k <= 3300; ++k) {
    const double t_frame = k / 10.0;
    ASSERT_EQ(integrator.AdvanceTo(dynamics, t_frame, 1L << 40, true), StepOutcome::kAccepted);
    std::vector<double> q(model.dof, 0.0), q_dot(model.dof, 0.0);
    CalcAcceleration(model, fig3.controls, false, t_frame, q.data(), q_dot.data(), fig3.ws);
  }
  EXPECT_EQ(scratch.computed_alone, 2);
  EXPECT_GE(scratch.read_from_lanes - before, 100);
}

// Fig. 6's region acting, robot 1 a millimetre inside the outer box's right wall (x = 50) and
// running at it at 10 m/s: the first step tried (1 ms) would put a stage past the wall. The guard
// records each such stage (the robot and its t), the steps are retried shorter, and no accepted
// state has a robot outside the box. (Here the error estimate would refuse those steps too;
// SimulationTest.AnEnforcedRegionRefusesStepsNearTheBoundaryAndRecordsTheGuard runs into the
// wall until no step is left.)
TEST(Integrator, StagesOutsideTheOuterBoxAreRecordedAndNoAcceptedStateLeavesIt) {
  ParseResult parsed = ParseScenario(*FindPreset("paper-fig6"));
  ASSERT_TRUE(parsed.scenario);
  test_support::DrivenDynamics fig6(*parsed.scenario);
  fig6.dynamics.region_active = true;
  const Model& model = fig6.model;
  const Box& outer = fig6.controls.region->outer;
  ASSERT_EQ(outer.x_hi, 50);
  State x(2 * model.dof, 0.0);
  for (int i = 0; i < model.nodes; ++i) {
    x[3 * i] = 10.0 + 2.0 * i;  // well inside, apart
    x[3 * i + 1] = 0.0;
  }
  x[3 * 1] = outer.x_hi - 0.001;
  x[model.dof + 3 * 1] = 10.0;  // ẋ₁ towards the wall
  Integrator integrator(parsed.scenario->sim.rtol, parsed.scenario->sim.atol);
  integrator.Restart(fig6.dynamics, 0.0, x);
  State accepted;
  for (int step = 0; step < 50; ++step) {
    ASSERT_EQ(integrator.Step(fig6.dynamics), StepOutcome::kAccepted) << step;
    integrator.StateAt(integrator.t_new(), accepted);
    for (int i = 0; i < model.nodes; ++i) {
      ASSERT_TRUE(outer.Contains(accepted[3 * i], accepted[3 * i + 1]))
          << "robot " << i << " at t = " << integrator.t_new();
    }
  }
  EXPECT_GT(fig6.warnings.count(WarningKind::kTanWrap), 0) << "no stage was refused";
  EXPECT_EQ(fig6.warnings[WarningKind::kTanWrap].first_robot, 1);
  EXPECT_LT(accepted[model.dof + 3], 10.0) << "the barrier slows robot 1 down";
}

// A step budget that runs out: kStalled where it stands, short of t; a larger budget goes on
// from there to t.
TEST(Integrator, AdvanceToStallsAtItsStepBudgetShortOfT) {
  ParseResult parsed = ParseScenario(*FindPreset("paper-fig3"));
  ASSERT_TRUE(parsed.scenario);
  test_support::DrivenDynamics fig3(*parsed.scenario);
  Integrator integrator(parsed.scenario->sim.rtol, parsed.scenario->sim.atol);
  State x(2 * fig3.model.dof, 0.0);
  for (int k = 0; k < fig3.model.dof; ++k) x[k] = 0.1 * k;
  integrator.Restart(fig3.dynamics, 0.0, x);
  EXPECT_EQ(integrator.AdvanceTo(fig3.dynamics, 100.0, 20), StepOutcome::kStalled);
  EXPECT_EQ(integrator.steps(), 20);
  EXPECT_LT(integrator.t_new(), 100.0);
  EXPECT_GT(integrator.t_new(), 0.0);
  EXPECT_EQ(integrator.AdvanceTo(fig3.dynamics, 100.0, 1L << 40), StepOutcome::kAccepted);
  EXPECT_GE(integrator.t_new(), 100.0);
  EXPECT_GT(integrator.steps(), 20);
}

}  // namespace
}  // namespace guk
