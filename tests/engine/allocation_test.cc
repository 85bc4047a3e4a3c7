// The structured stack allocates nothing per evaluation (DESIGN §2, STYLE "no allocation inside
// the step"): every call of the right-hand side, and every accepted integration step once the
// stepper's buffers exist, is counted through a replaced global operator new.

#include <random>

#include <gtest/gtest.h>

#include "engine/constraint_stack.h"
#include "engine/integrator.h"
#include "engine/scenario/presets.h"
#include "engine/scenario/scenario_json.h"
#include "tests/engine/test_scenarios.h"
#include "tests/support/counting_operator_new.h"
#include "tests/support/driven_dynamics.h"

namespace guk {
namespace {

TEST(Allocation, TheStructuredStackAllocatesNothing) {
  std::mt19937_64 rng(7);
  for (const bool region : {false, true}) {
    Scenario scenario = testing::RandomScenario(40, rng, true);
    if (region) scenario.region = testing::TestRegion();
    const Model model = BuildModel(scenario);
    const Controls controls = InitialControls(scenario);
    Workspace ws(model);
    std::vector<double> q(model.dof, 1.0), q_dot(model.dof, 0.5);
    const long before = testing::allocations.load();
    for (int k = 0; k < 100; ++k) {
      CalcAcceleration(model, controls, region, 0.01 * k, q.data(), q_dot.data(), ws);
    }
    EXPECT_EQ(testing::allocations.load() - before, 0) << (region ? "region active" : "region off");
  }
}

TEST(Allocation, AGeneratedFormationAllocatesNothing) {
  // The closed form of a formation generator (formation_reference.h), for each shape.
  std::mt19937_64 rng(9);
  for (const FormationShape shape :
       {FormationShape::kCircle, FormationShape::kLine, FormationShape::kGrid}) {
    Scenario scenario = testing::RandomScenario(40, rng, true);
    scenario.formation.h.clear();
    scenario.formation.generator = FormationGenerator{.shape = shape,
                                                      .followers = 40,
                                                      .radius = "3 + sin(t)",
                                                      .angular_velocity = "0.5",
                                                      .phase = "0.1*t",
                                                      .spacing = "1 + 0.1*t",
                                                      .theta = "0.2",
                                                      .direction = {-1, 0},
                                                      .columns = 7,
                                                      .path = "/formation/h/generator"};
    const Model model = BuildModel(scenario);
    const Controls controls = InitialControls(scenario);
    Workspace ws(model);
    std::vector<double> q(model.dof, 1.0), q_dot(model.dof, 0.5);
    const long before = testing::allocations.load();
    for (int k = 0; k < 100; ++k) {
      CalcAcceleration(model, controls, false, 0.01 * k, q.data(), q_dot.data(), ws);
    }
    EXPECT_EQ(testing::allocations.load() - before, 0) << static_cast<int>(shape);
  }
}

TEST(Allocation, IntegrationStepsAllocateNothingAfterTheFirst) {
  std::mt19937_64 rng(11);
  // The guard's warning list is written in place, never grown.
  test_support::DrivenDynamics driven(testing::RandomScenario(40, rng, true));
  Dynamics& dynamics = driven.dynamics;
  Integrator integrator(1e-8, 1e-10);
  State x(2 * driven.model.dof, 0.0);
  for (int k = 0; k < driven.model.dof; ++k) x[k] = 0.1 * k;
  integrator.Restart(dynamics, 0.0, x);
  ASSERT_EQ(integrator.Step(dynamics), StepOutcome::kAccepted);
  State out;
  out.reserve(x.size());
  const long before = testing::allocations.load();
  for (int k = 0; k < 50; ++k) ASSERT_EQ(integrator.Step(dynamics), StepOutcome::kAccepted);
  integrator.StateAt(0.5 * (integrator.t_old() + integrator.t_new()), out);
  EXPECT_EQ(testing::allocations.load() - before, 0);
}

// Fig. 3's R switches at t = 300: the steps that find the switching time, end on it and leave
// it compare the references' pieces in buffers sized at the restart.
TEST(Allocation, StepsAcrossASwitchingTimeAllocateNothing) {
  const ParseResult parsed = ParseScenario(*FindPreset("paper-fig3"));
  ASSERT_TRUE(parsed.scenario);
  test_support::DrivenDynamics fig3(*parsed.scenario);
  Dynamics& dynamics = fig3.dynamics;
  Integrator integrator(1e-8, 1e-10);
  State x(2 * fig3.model.dof, 0.0);
  integrator.Restart(dynamics, 299.0, x);
  ASSERT_EQ(integrator.Step(dynamics), StepOutcome::kAccepted);
  const long before = testing::allocations.load();
  bool crossed = false;
  while (integrator.t_new() < 301) {
    ASSERT_EQ(integrator.Step(dynamics), StepOutcome::kAccepted);
    crossed = crossed || integrator.t_new() == 300.0;
  }
  const long allocated = testing::allocations.load() - before;  // before gtest's messages
  EXPECT_TRUE(crossed);
  EXPECT_EQ(allocated, 0);
}

}  // namespace
}  // namespace guk
