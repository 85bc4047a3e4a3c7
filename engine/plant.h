#pragma once

// The robots as they move when they differ from the controller's model (DESIGN §2 "Non-ideal
// robots"). The constraint stack computes aᶜ and Fᶜ = M aᶜ from the model; the plant moves by
//   q̈ = M_p⁻¹(F_p + Fᶜ_applied + F_d),
// with M_p, F_p of eq. (1) at the plant's m, J, d, l, F_d the disturbance, and Fᶜ_applied the
// whole Fᶜ (ideal actuation) or P U with U = P⁺Fᶜ (wheels), each wheel's total torque clamped to
// ±torque_limit when a limit is given. M_p⁻¹F_p = (−θ̇ẏ, θ̇ẋ, 0) for any parameters
// (FreeAcceleration), so a mismatch acts through the control and disturbance forces alone.
//
// A robot whose plant equals its model, with no disturbance at t and no wheel at its limit,
// takes the model's own arithmetic (q̈ = a + aᶜ, or a + M⁻¹PP⁺M aᶜ), so a neutral plant gives
// the ideal run's bytes.

#include <memory>
#include <optional>
#include <vector>

#include "engine/expr/expr.h"
#include "engine/frame.h"
#include "engine/noise.h"
#include "engine/robot.h"
#include "engine/scenario_config.h"

namespace guk {

struct Model;

struct Plant {
  std::vector<RobotParams> params;     // the plant's m, J, d, l per robot (n + 1)
  std::vector<char> same_as_model;     // per robot: params equal the model's
  std::optional<double> torque_limit;  // per wheel, wheels actuation only
  // F_d per robot: one set of the three force expressions with i bound to the node index
  // (n + 1 sets), empty without a disturbance.
  std::vector<ExpressionSet> disturbance;
  // Held Gaussian noise added to F_d (σ not all 0), redrawn at each control instant.
  std::optional<NoiseConfig> disturbance_noise;

  bool has_disturbance() const { return !disturbance.empty(); }
};

// The plant of a scenario, or nullptr when it is the model itself: no plant key that differs,
// no disturbance expression that is not the constant 0, no torque limit. Throws ExprError for
// a disturbance expression that does not compile (the parser has reported it already).
std::shared_ptr<const Plant> BuildPlant(const Scenario& scenario, const ExprLimits& limits = {});

// The plant parameters of robot i: its model values, then plant.params, then its plant.robots
// entry.
RobotParams PlantParamsOf(const Scenario& scenario, int robot);

// A wheel's mode against the limit: +1 clamped at +L, −1 at −L, 0 free. The instants where a
// mode changes are switching times for the integrator (engine/integrator.h).
using WheelMode = signed char;
inline WheelMode ModeOf(double torque, double limit) {
  return torque > limit ? 1 : torque < -limit ? -1 : 0;
}

// What the plant writes per evaluation (part of the Workspace).
struct PlantWorkspace {
  explicit PlantWorkspace(const Model& model);

  std::vector<ExpressionSet::Scratch> disturbance_scratch;  // one per robot
  std::vector<double> disturbance_force;                    // F_d at disturbance_t (dof)
  std::optional<double> disturbance_t;
  // The disturbance's noise held over the current control interval (dof), and its stream.
  std::vector<double> disturbance_noise;
  std::optional<NormalStream> disturbance_stream;
  // With a torque limit, per robot (right, left): U = P⁺Fᶜ as commanded, the torque applied,
  // and the modes of the commanded torques (2(n + 1) each).
  std::vector<double> commanded, applied;
  std::vector<WheelMode> modes;
  // The modes the integrator holds over a step (the right-hand side is smooth in between), and
  // whether an evaluation with them saw a commanded torque on another side of the limit.
  std::vector<WheelMode> held;
  bool left_held = false;
};

// q̈ of every robot from the stack's corrections in ws (aᶜᵉ, aᶜⁱ, aᴸ) under the plant. `held`:
// the wheel modes to apply (the integrator's), or nullptr for the true clamp of each commanded
// torque (frames, sampling).
void CalcPlantAcceleration(const Model& model, const Plant& plant, double t, const double* q,
                           const double* q_dot, const WheelMode* held, PlantWorkspace& pw,
                           const double* accel_formation, const Vec3& region, const Vec3& leader,
                           double* qddot);

// Whether the plant holds noise over control intervals (the simulation then stops at every
// control instant to redraw it).
bool HoldsNoise(const Model& model);
// At a control instant: draws the noise held until the next one, in the order robot, then
// component (x, y, θ rows). False, drawing nothing, without noise.
bool DrawHeldNoise(const Model& model, PlantWorkspace& pw);

// The frame's applied torques and saturation flags from the evaluation at its state (with a
// torque limit).
void CopyAppliedTorques(const PlantWorkspace& pw, Frame& frame);

// What a torque limit did over a run: the summary's `saturation`.
struct SaturationSummary {
  double limit = 0;
  double max_abs_applied = 0;      // over frames, robots and wheels
  std::vector<long> frames_above;  // per robot: frames with a commanded |U| above the limit
  long frames = 0;

  void Add(const Frame& frame);
};

// M_p⁻¹ G for a force G in the rows of eq. (1): the driving row gives the acceleration along
// the heading, the steering row θ̈, the lateral row the acceleration across it.
Vec3 PlantAcceleration(const RobotParams& params, const Heading& heading, const Vec3& force);

}  // namespace guk
