#pragma once

// The generic dense Udwadia–Kalaba path: any A, b, explicit pseudo-inverses. It is the
// independent route the structured closed forms of constraint_stack.h are tested against; nothing
// runs it in a simulation (it costs O(dof³) per evaluation).

#include <Eigen/Dense>

#include "engine/model.h"
#include "engine/workspace.h"

namespace guk {

// Moore–Penrose pseudo-inverse by SVD; singular values below relative_tolerance · σ_max are
// taken as zero. Near the region boundary sec² reaches 10⁶ and more, so the tolerance must be
// explicit: noise taken as a real singular value leaks garbage into the formation.
Eigen::MatrixXd PseudoInverse(const Eigen::MatrixXd& matrix, double relative_tolerance);

// M ⊗ I₃: a matrix over robots as one over their coordinates (x, y, θ each).
Eigen::MatrixXd KroneckerI3(const Eigen::MatrixXd& m);

// One equality level: the correction A⁺(b − A·base) that makes A(base + correction) = b
// in the least-squares sense.
Eigen::VectorXd ConstraintCorrection(const Eigen::MatrixXd& jacobian, const Eigen::VectorXd& b,
                                     const Eigen::VectorXd& base, double relative_tolerance);

struct DenseStack {
  Eigen::VectorXd formation;  // aᶜᵉ = A⁺(b − A a), A = L̄⊗I₃, b = Aḧ + ĀAζ ((25)–(27))
  Eigen::VectorXd region;  // aᶜⁱ = N₁r*, N₁ = I − A⁺A, r* = −p₂⁺(p₁ + γ₁ξ̇ + γ₂ξ)
  Eigen::VectorXd leader;    // aᴸ = N₁₂(E₀N₁₂)⁺(b₃ − E₀q̈₁₂)
  Eigen::MatrixXd jacobian;  // A
  Eigen::VectorXd b;         // b of level 1
  Eigen::MatrixXd p2;        // J N₁ (2(n+1) × dof), empty when the region is not active
};

// The stack of DESIGN §2 with dense matrices. Uses ws for the references and a (it calls
// EvalReferences and CalcFreeAcceleration), nothing else of the structured path.
DenseStack CalcDenseStack(const Model& model, const Controls& controls, bool region_active,
                          double t, const double* q, const double* q_dot, Workspace& ws,
                          double relative_tolerance = 1e-12);

}  // namespace guk
