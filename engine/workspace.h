#pragma once

// Everything a step writes (MuJoCo's mjData): preallocated once, so the right-hand side
// allocates nothing. Shapes in the comments: dof = 3(n + 1), robot-major (x, y, θ) triples.

#include <vector>

#include "engine/expr/expr.h"
#include "engine/model.h"

namespace guk {

struct Workspace {
  explicit Workspace(const Model& model);

  // References at the current t.
  std::vector<double> h, h_dot, h_ddot;  // desired formation and its derivatives (dof), h₀ = 0
  double leader_ref[3] = {}, leader_ref_dot[3] = {}, leader_ref_ddot[3] = {};  // q₀ʳ and rates

  // The constraint stack of DESIGN §2.
  std::vector<double> free_accel;  // a = M⁻¹F (dof)
  std::vector<double> zeta;        // Baumgarte vector ζ = −α(q̇ − ḣ) − β(q − h) (dof)
  std::vector<double> scratch;     // ḧ + ζ − a, then L̄ζ (dof)
  std::vector<double> accel_formation;  // aᶜᵉ, level 1 (dof)
  std::vector<double> accel_region;     // aᶜⁱ, level 2 (dof)
  std::vector<double> accel_leader;     // aᴸ, level 3 (dof)
  std::vector<double> qddot;            // the acceleration integrated (dof)

  std::vector<Jet> reference_jets;
  ExpressionSet::Scratch expr_scratch;
};

}  // namespace guk
