// The closed forms of robot.cc against the dense matrices of (1).

#include "engine/robot.h"

#include <random>

#include <gtest/gtest.h>

#include "engine/constraint_stack_dense.h"

namespace guk {
namespace {

constexpr double kTol = 1e-12;

struct RandomRobot {
  RobotParams params;
  double theta;
  Vec3 velocity;
  Vec3 correction;
};

RandomRobot Draw(std::mt19937_64& rng) {
  std::uniform_real_distribution<double> unit(-1.0, 1.0);
  return {{1.0 + 0.9 * unit(rng), 1.0 + 0.9 * unit(rng), 0.05 + 0.04 * unit(rng),
           0.1 + 0.09 * unit(rng)},
          10 * unit(rng),
          {3 * unit(rng), 3 * unit(rng), 3 * unit(rng)},
          {unit(rng), unit(rng), unit(rng)}};
}

Eigen::Vector3d AsEigen(const Vec3& v) { return {v[0], v[1], v[2]}; }

TEST(RobotTest, FreeAccelerationSolvesTheModel) {
  std::mt19937_64 rng(7);
  for (int trial = 0; trial < 200; ++trial) {
    const RandomRobot r = Draw(rng);
    const Eigen::Matrix3d mass = MassMatrix(r.params, r.theta);
    const Eigen::Vector3d dense =
        mass.lu().solve(AsEigen(NaturalForce(r.params, r.theta, r.velocity)));
    EXPECT_LT((AsEigen(FreeAcceleration(r.theta, r.velocity)) - dense).norm(), kTol);
  }
}

TEST(RobotTest, MassMatrixDeterminantIsMJDSquaredOverL) {
  const RobotParams p{1.3, 0.7, 0.05, 0.1};
  for (double theta : {0.0, 0.4, 2.0, -3.0}) {
    EXPECT_NEAR(MassMatrix(p, theta).determinant(), p.m * p.inertia * p.d * p.d / p.l, 1e-15);
  }
}

TEST(RobotTest, TorquesArePseudoInverseOfInputMatrix) {
  std::mt19937_64 rng(8);
  const Eigen::MatrixXd p_pinv = PseudoInverse(InputMatrix(), 1e-12);
  for (int trial = 0; trial < 100; ++trial) {
    const RandomRobot r = Draw(rng);
    const Vec3 force = ControlForce(r.params, Heading::Of(r.theta), r.correction);
    EXPECT_LT((AsEigen(force) - MassMatrix(r.params, r.theta) * AsEigen(r.correction)).norm(),
              kTol);
    const WheelTorques u = TorquesFromForce(force);
    const Eigen::VectorXd dense = p_pinv * AsEigen(force);
    EXPECT_NEAR(u.right, dense(0), kTol);
    EXPECT_NEAR(u.left, dense(1), kTol);
  }
}

TEST(RobotTest, WheelsRealizeOnlyPPPlusOfTheForce) {
  std::mt19937_64 rng(9);
  const Eigen::Matrix<double, 3, 2> p = InputMatrix();
  const Eigen::Matrix3d projector = p * PseudoInverse(p, 1e-12);
  for (int trial = 0; trial < 100; ++trial) {
    const RandomRobot r = Draw(rng);
    const Eigen::Matrix3d mass = MassMatrix(r.params, r.theta);
    const Eigen::Vector3d force = mass * AsEigen(r.correction);
    const Eigen::Vector3d dense = mass.lu().solve(projector * force);
    EXPECT_LT((AsEigen(RealizableCorrection(r.theta, r.correction)) - dense).norm(), 1e-10);
    EXPECT_NEAR(std::abs(UnrealizableForce(Heading::Of(r.theta), r.correction)),
                ((Eigen::Matrix3d::Identity() - projector) * force).norm(), 1e-12);
  }
}

}  // namespace
}  // namespace guk
