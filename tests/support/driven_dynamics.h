#pragma once

// What a test needs to drive the integrator by hand on a scenario: its model, initial controls,
// a workspace and the right-hand side over them (region off, guard warnings recorded).

#include "engine/dynamics.h"
#include "engine/model.h"
#include "engine/scenario_config.h"
#include "engine/workspace.h"

namespace guk::test_support {

struct DrivenDynamics {
  explicit DrivenDynamics(const Scenario& scenario)
      : model(BuildModel(scenario)), controls(InitialControls(scenario)), ws(model) {}
  DrivenDynamics(const DrivenDynamics&) = delete;  // dynamics points at the members
  DrivenDynamics& operator=(const DrivenDynamics&) = delete;

  Model model;
  Controls controls;
  Workspace ws;
  SimWarnings warnings;
  Dynamics dynamics{&model, &controls, &ws, false, &warnings};
};

}  // namespace guk::test_support
