#pragma once

// An expression of robot coordinates and time, φ(q, t), for constraints given as data: compiled
// once, evaluated with the jets of engine/expr/state_jet.h (value, φ̇, φ̈ at q̈ = 0 and ∂φ/∂q,
// all exact).
//
// Names, besides those of engine/expr/expr.h: the scenario's formation params and lets; `x`,
// `y`, `theta` of the robot the expression is evaluated for (per-robot expressions only); and
// `x[i]`, `y[i]`, `theta[i]` of robot i anywhere (i a literal id). `vx`, `vy`, `omega` are
// known names but a constraint may not depend on them: the rows of a constraint are built
// from a function of positions (an error says so rather than "unknown name").

#include <string>
#include <string_view>
#include <vector>

#include "engine/expr/expr.h"
#include "engine/expr/program.h"
#include "engine/expr/state_jet.h"

namespace guk {

class StateExpression {
 public:
  // A coordinate the expression depends on: robot (−1: the robot it is evaluated for) and
  // coordinate 0, 1, 2 for x, y, θ.
  struct Variable {
    int robot = -1;
    int coordinate = 0;
  };

  // Throws ExprError (path and column) on a syntax error, an unknown name, a robot id not below
  // `nodes`, a velocity, or more than kMaxStateVariables coordinates. `let_names` are the
  // formation's lets in the order their jets are passed to Evaluate.
  StateExpression(std::string_view source, const std::string& path,
                  const std::vector<NamedValue>& params, const std::vector<std::string>& let_names,
                  bool per_robot, int nodes, const ExprLimits& limits);

  const std::vector<Variable>& variables() const { return variables_; }
  int variable_count() const { return static_cast<int>(variables_.size()); }
  // The dof index of variable k when evaluated for robot `own`.
  int DofOf(int k, int own) const {
    const Variable& v = variables_[static_cast<std::size_t>(k)];
    return 3 * (v.robot < 0 ? own : v.robot) + v.coordinate;
  }
  // Whether some variable is the evaluated robot's own (x, y, theta without an index).
  bool uses_own_robot() const;

  // φ and its jets at (t, q, q̇) for robot `own` (ignored when no variable is the own robot's);
  // lets holds the formation lets' time jets at t. stack must hold stack_size() jets; never
  // allocates.
  StateJet Evaluate(double t, const double* q, const double* q_dot, int own, const Jet* lets,
                    StateJet* stack) const;
  int stack_size() const { return program_.max_stack; }

 private:
  expr::Program program_;
  int let_count_ = 0;  // kLet arguments below it are formation lets, the rest variables
  std::vector<Variable> variables_;
};

}  // namespace guk
