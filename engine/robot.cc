#include "engine/robot.h"

#include <cmath>

#include "engine/expr/jet_math.h"  // SinCos

namespace guk {

Eigen::Matrix3d MassMatrix(const RobotParams& p, double theta) {
  const double c = std::cos(theta);
  const double s = std::sin(theta);
  Eigen::Matrix3d mass;
  mass << p.m * p.d * c, p.m * p.d * s, 0.0,  //
      0.0, 0.0, p.inertia * p.d / p.l,        //
      s, -c, 0.0;
  return mass;
}

Eigen::Matrix<double, 3, 2> InputMatrix() {
  Eigen::Matrix<double, 3, 2> input;
  input << 1.0, 1.0, 1.0, -1.0, 0.0, 0.0;
  return input;
}

Vec3 NaturalForce(const RobotParams& p, double theta, const Vec3& v) {
  const double c = std::cos(theta);
  const double s = std::sin(theta);
  const double omega = v[2];
  return {p.m * p.d * omega * (s * v[0] - c * v[1]), 0.0, -omega * (c * v[0] + s * v[1])};
}

Heading Heading::Of(double theta) {
  Heading heading;
  SinCos(theta, heading.sin, heading.cos);
  return heading;
}

Vec3 ControlForce(const RobotParams& p, const Heading& heading, const Vec3& a) {
  const double c = heading.cos;
  const double s = heading.sin;
  return {p.m * p.d * (c * a[0] + s * a[1]), p.inertia * p.d / p.l * a[2], s * a[0] - c * a[1]};
}

WheelTorques TorquesFromForce(const Vec3& force) {
  return {0.5 * (force[0] + force[1]), 0.5 * (force[0] - force[1])};
}

Vec3 RealizableCorrection(double theta, const Vec3& a) {
  // M Δ = (F₁, F₂, 0): the lateral row forces Δ along the heading.
  const double c = std::cos(theta);
  const double s = std::sin(theta);
  const double along = c * a[0] + s * a[1];
  return {c * along, s * along, a[2]};
}

double UnrealizableForce(const Heading& heading, const Vec3& a) {
  return heading.sin * a[0] - heading.cos * a[1];
}

}  // namespace guk
