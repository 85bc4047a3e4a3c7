#pragma once

// The generic dense path of the whole stack with constraints given as data: plain
// pseudo-inverses (explicit rank tolerance), each level in the null space left by those above:
// aₗ = N(JₗN)⁺(targetₗ − Jₗ q̈), N ← N(I − (JₗN)⁺JₗN). The independent route the structured
// closed forms of engine/user_constraints.h are tested against, and what a simulation takes
// while safety or formation rows act. O(dof³) per evaluation.

#include <string>
#include <vector>

#include <Eigen/Dense>

#include "engine/model.h"
#include "engine/user_constraints.h"
#include "engine/workspace.h"

namespace guk {

struct DenseConstrainedStack {
  Eigen::VectorXd free_accel;     // a = M⁻¹F
  Eigen::VectorXd safety;         // the safety level's correction (dof)
  Eigen::VectorXd formation;      // level 1: A = L̄⊗I₃ and the formation-level rows
  Eigen::VectorXd region;         // level 2: the built-in region's rows and the region-level rows
  Eigen::VectorXd leader;         // level 3
  double safety_residual = 0;     // ‖J q̈ − target‖ of the safety rows after their level
  double formation_residual = 0;  // the same of level 1
  Eigen::VectorXd qddot() const { return free_accel + safety + formation + region + leader; }
};

// Uses ws for the references (EvalReferences) and the solver's rows (BuildRows at the same
// state first).
DenseConstrainedStack CalcDenseConstrainedStack(const Model& model, const Controls& controls,
                                                bool region_active, const ConstraintSolver& solver,
                                                double t, const double* q, const double* q_dot,
                                                Workspace& ws, double relative_tolerance = 1e-12);

// Warnings for `guk validate`: a level whose null space is empty at t = 0 with every row of the
// constraints counted as acting (each interval's robots, the separation's pairs closer than
// inner, the built-in region's rows when enforced): "the null space left for the formation at
// t = 0 is empty (rank 15 of 15 above it: safety rows of bar, …)". Empty without constraints or
// above kMaxDiagnosedDof degrees of freedom (the ranks cost O(dof³)).
inline constexpr int kMaxDiagnosedDof = 600;
std::vector<std::string> ConstraintNullSpaceWarnings(const Scenario& scenario);

}  // namespace guk
