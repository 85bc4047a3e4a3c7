#pragma once

// The right-hand side d/dt (q, q̇) = (q̇, q̈) that the integrator sees, with the region flag held
// over the current control interval.

#include <vector>

#include "engine/model.h"
#include "engine/workspace.h"

namespace guk {

using State = std::vector<double>;  // (q, q̇), 2·dof

struct Dynamics {
  const Model* model;
  const Controls* controls;
  Workspace* ws;
  bool region_active = false;  // held from the last control instant

  void operator()(const State& x, State& dxdt, double t) const;
};

}  // namespace guk
