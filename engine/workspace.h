#pragma once

// Everything a step writes (MuJoCo's mjData): preallocated once, so the right-hand side
// allocates nothing. Shapes in the comments: dof = 3(n + 1), robot-major (x, y, θ) triples.

#include <array>
#include <optional>
#include <vector>

#include "engine/formation_reference.h"
#include "engine/model.h"
#include "engine/plant.h"
#include "engine/sensing.h"

namespace guk {

struct Workspace {
  explicit Workspace(const Model& model);

  // References at the current t.
  std::vector<double> h, h_dot, h_ddot;  // desired formation and its derivatives (dof), h₀ = 0
  double leader_ref[3] = {}, leader_ref_dot[3] = {}, leader_ref_ddot[3] = {};  // q₀ʳ and rates

  // The constraint stack of DESIGN §2.
  std::vector<double> zeta;     // Baumgarte vector ζ = −α(q̇ − ḣ) − β(q − h) (dof)
  std::vector<double> scratch;  // ḧ + ζ − a, then L̄ζ (dof)
  std::vector<double> accel_formation;  // aᶜᵉ, level 1 (dof)
  // Levels 2 and 3 are common motions, the same 3-vector for every robot (aᶜⁱ = N₁ r* with
  // N₁ = Q⊗I₃, aᴸ along N₁₂): kept once, not n + 1 times, so the step does not fill 2·dof.
  std::array<double, 3> accel_region = {};  // aᶜⁱ of each robot, level 2
  std::array<double, 3> accel_leader = {};  // aᴸ of each robot, level 3
  std::vector<double> qddot;                // the acceleration integrated (dof)

  References::Scratch reference_scratch;
  // The t the references above are of: they depend on t alone, and the integrator asks for
  // one t more than once (dopri5's last two stages share it), so a repeat is not recomputed.
  std::optional<double> references_t;

  PlantWorkspace plant;      // what the plant writes (engine/plant.h); empty without one
  SensingWorkspace sensing;  // the held measurements (engine/sensing.h); empty without
};

}  // namespace guk
