#pragma once

// The wheeled robot of §2.3 (1): M(q) q̈ = F(q, q̇) + P U, q = (x, y, θ).
//
// M = [[m d cosθ, m d sinθ, 0], [0, 0, J d/l], [sinθ, −cosθ, 0]] is not symmetric; with the
// paper's weighting N = M⁻² every correction is a plain pseudo-inverse in acceleration space:
// q̈ = a + aᶜ with a = M⁻¹F, and the control force is Fᶜ = M aᶜ.

#include <array>

#include <Eigen/Dense>

#include "engine/scenario_config.h"

namespace guk {

using Vec3 = std::array<double, 3>;

struct WheelTorques {
  double right = 0;  // u_r
  double left = 0;   // u_l
};

// M(θ) as a dense matrix; for the dense reference path and tests.
Eigen::Matrix3d MassMatrix(const RobotParams& params, double theta);

// The input matrix P = [[1, 1], [1, −1], [0, 0]].
Eigen::Matrix<double, 3, 2> InputMatrix();

// F(q, q̇) of (1).
Vec3 NaturalForce(const RobotParams& params, double theta, const Vec3& velocity);

// a = M⁻¹F in closed form: (−θ̇ ẏ, θ̇ ẋ, 0), the same for every m, J, d, l. Solving M a = F:
// rows 1 and 3 give c·a_x + s·a_y = θ̇(s ẋ − c ẏ) and s·a_x − c·a_y = −θ̇(c ẋ + s ẏ), row 2
// gives a_θ = 0. Inline: the right-hand side calls it for every robot.
inline Vec3 FreeAcceleration(double /*theta*/, const Vec3& v) {
  return {-v[2] * v[1], v[2] * v[0], 0.0};
}
// The same of the robot whose (ẋ, ẏ, θ̇) starts at v: the constraint stack takes it where it
// needs it instead of storing it (a few products against a dof-long array written and read).
inline Vec3 FreeAccelerationOf(const double* v) {
  return FreeAcceleration(0.0, {v[0], v[1], v[2]});
}

// cos θ and sin θ, taken once for a robot's several uses (one sincos call: the bits of
// std::cos and std::sin).
struct Heading {
  double cos = 1;
  double sin = 0;
  static Heading Of(double theta);
};

// Fᶜ = M aᶜ.
Vec3 ControlForce(const RobotParams& params, const Heading& heading, const Vec3& correction);

// U = P⁺ Fᶜ: u_r = (F₁ + F₂)/2, u_l = (F₁ − F₂)/2.
WheelTorques TorquesFromForce(const Vec3& force);

// The acceleration the wheels really produce from a requested correction aᶜ:
// M⁻¹ P P⁺ M aᶜ (the third row of Fᶜ, the lateral force, is dropped).
Vec3 RealizableCorrection(double theta, const Vec3& correction);

// (I − P P⁺) Fᶜ has one non-zero entry, the lateral force sinθ aᶜx − cosθ aᶜy.
double UnrealizableForce(const Heading& heading, const Vec3& correction);

}  // namespace guk
