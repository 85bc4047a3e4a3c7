#pragma once

// The right-hand side d/dt (q, q̇) = (q̇, q̈) that the integrator sees, with the region flag held
// over the current control interval.

#include <optional>
#include <vector>

#include "engine/model.h"
#include "engine/sim_warnings.h"
#include "engine/workspace.h"

namespace guk {

class ConstraintSolver;

using State = std::vector<double>;  // (q, q̇), 2·dof

struct Dynamics {
  const Model* model;
  const Controls* controls;
  Workspace* ws;
  // The region's on/off, discrete state held from the last control instant (DESIGN §2
  // "Switching"): changed only by the owner's sampling at control instants, never here.
  bool region_active = false;
  // Where the tan-wrap guard is recorded; nullptr records nothing (a caller that checks
  // states itself).
  SimWarnings* warnings = nullptr;
  // Constraints given as data with their held activity (engine/user_constraints.h); nullptr:
  // none, the paper's stack alone.
  ConstraintSolver* constraints = nullptr;

  void operator()(const State& x, State& dxdt, double t) const;
  // A step of size dt from t is about to be tried: its stage times, and `then_at` when the
  // step reaches it, are announced to the references, which then compute them in one pass
  // (References::Expect).
  void ExpectStep(double t, double dt, std::optional<double> then_at) const;
};

}  // namespace guk
