// The integrator announces each step's stage times before it tries the step
// (Dynamics::ExpectStep), so that the references compute them in one pass of the expression
// graph. An announced time that odeint does not ask for costs a lane; a time it asks for that
// was not announced is computed alone. Here every stage time of Fig. 3 is an announced one, and
// so is every frame's instant.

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

}  // namespace
}  // namespace guk
