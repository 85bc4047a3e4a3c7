#pragma once

// The structured GUK constraint stack of DESIGN §2, O(n + edges) per evaluation, no
// allocation. Each level is a free function that reads the state and the levels above it
// from the workspace and writes its own correction; a = M⁻¹F each takes from q̇ where it needs
// it (FreeAccelerationOf). constraint_stack_dense.h is the generic reference.
//
// q and q_dot point at dof doubles each (robot-major (x, y, θ)).

#include "engine/model.h"
#include "engine/workspace.h"

namespace guk {

// h, ḣ, ḧ and q₀ʳ, q̇₀ʳ, q̈₀ʳ at t, exact from the jets of the compiled expressions.
void EvalReferences(const Model& model, double t, Workspace& ws);

// a = M⁻¹F for every robot, into dof doubles (the dense reference's; the levels below take each
// robot's a from q̇ where they use it, FreeAccelerationOf).
void CalcFreeAcceleration(const Model& model, const double* q_dot, double* free_accel);

// Level 1, (30): aᶜᵉ = [(I−Q)⊗I₃](ḧ + ζ − a) + (L̄⊗I₃)ζ − (1/(n+1))[(𝟙ηᵀ)⊗I₃]ζ,
// the exact A⁺(b − A a) for A = L̄⊗I₃ when Ḡ has a spanning tree. Needs the references.
void CalcFormationCorrection(const Model& model, const Controls& controls, const double* q,
                             const double* q_dot, Workspace& ws);

// Level 2, Theorem 2: aᶜⁱ = N₁ r* with N₁ = Q⊗I₃ and r* = −p₂⁺(p₁ + γ₁ξ̇ + γ₂ξ), zero when
// not active. p₂ = J N₁ has rank 2 (the common x and y motions), so p₂⁺ is closed form:
// r* is the same for every robot, r*_x = −Σᵢ gᵢ wᵢ / Σᵢ gᵢ² with gᵢ = ∂ξᵢₓ/∂xᵢ and wᵢ the
// x entry of p₁ + γ₁ξ̇ + γ₂ξ (likewise y), r*_θ = 0. Needs aᶜᵉ.
void CalcRegionCorrection(const Model& model, const Controls& controls, bool region_active,
                          const double* q, const double* q_dot, Workspace& ws);

// Level 3, the leader path (reference mode): aᴸ = N₁₂(E₀N₁₂)⁺(b₃ − E₀q̈₁₂). N₁₂ is the
// common motion of all robots (N₁), or only its θ part while the region acts, so aᴸ adds the
// leader's residual b₃ − q̈₁₂,₀ to every robot along those directions. Zero in network mode.
void CalcLeaderCorrection(const Model& model, const Controls& controls, bool region_active,
                          const double* q, const double* q_dot, Workspace& ws);

// The whole stack at (t, q, q̇): references, a, the three levels and q̈ under the model's
// actuation (ideal: q̈ = a + aᶜ; wheels: q̈ = a + M⁻¹PP⁺M aᶜ). q̈ goes to qddot (dof doubles) when
// given, else to ws.qddot: the integrator passes its derivative's q̈ half, so at 10⁵ robots the
// step does not write and read a dof vector more (the right-hand side is memory-bound there).
// With a plant (engine/plant.h) the robots move by it instead; `held_wheel_modes` are the
// wheel modes the integrator holds over a step, nullptr for the true clamp.
void CalcAcceleration(const Model& model, const Controls& controls, bool region_active, double t,
                      const double* q, const double* q_dot, Workspace& ws, double* qddot = nullptr,
                      const WheelMode* held_wheel_modes = nullptr);

// Whether the region force acts at this state (Theorem 2): enforced and some robot outside
// the closed inner box.
bool RegionActive(const Model& model, const Controls& controls, const double* q);

}  // namespace guk
