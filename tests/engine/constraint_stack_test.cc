// The structured closed forms (constraint_stack.cc) against the generic dense path
// (constraint_stack_dense.cc), and the facts the stack must satisfy.

#include "engine/constraint_stack.h"

#include <array>
#include <random>

#include <gtest/gtest.h>

#include "engine/constraint_stack_dense.h"
#include "engine/graph.h"
#include "tests/engine/test_scenarios.h"

namespace guk {
namespace {

using Eigen::Map;
using Eigen::VectorXd;

// ‖a − b‖ / max(1, ‖b‖).
double RelativeError(const VectorXd& a, const VectorXd& b) {
  return (a - b).norm() / std::max(1.0, b.norm());
}

VectorXd AsVector(const std::vector<double>& v) {
  return Map<const VectorXd>(v.data(), static_cast<Eigen::Index>(v.size()));
}

// A common motion (levels 2 and 3: one 3-vector for every robot) as the dof vector it stands for.
VectorXd EveryRobot(const std::array<double, 3>& common, int nodes) {
  VectorXd out(3 * nodes);
  for (int i = 0; i < nodes; ++i) out.segment<3>(3 * i) << common[0], common[1], common[2];
  return out;
}

struct Case {
  Scenario scenario;
  Model model;
  Controls controls;
  std::vector<double> q, q_dot;
  double t;
};

Case MakeCase(int followers, std::mt19937_64& rng, bool reference, bool region) {
  Scenario scenario = testing::RandomScenario(followers, rng, reference);
  if (region) scenario.region = testing::TestRegion();
  Case c{scenario, BuildModel(scenario), InitialControls(scenario), {}, {}, 0.0};
  std::uniform_real_distribution<double> unit(-1.0, 1.0);
  for (int k = 0; k < c.model.dof; ++k) {
    // Positions spread over the region, some robots past the inner box.
    const bool x_axis = k % 3 == 0;
    const bool y_axis = k % 3 == 1;
    c.q.push_back(x_axis ? 20 + 29.9 * unit(rng) : y_axis ? 14.9 * unit(rng) : 3 * unit(rng));
    c.q_dot.push_back(2 * unit(rng));
  }
  c.t = 10 * (1 + unit(rng));
  return c;
}

class GukTest : public ::testing::TestWithParam<int> {};

TEST_P(GukTest, FormationLevelEqualsDensePseudoInverse) {
  std::mt19937_64 rng(GetParam());
  for (int trial = 0; trial < 20; ++trial) {
    Case c = MakeCase(1 + trial % 9, rng, trial % 2 == 0, false);
    Workspace ws(c.model);
    CalcAcceleration(c.model, c.controls, false, c.t, c.q.data(), c.q_dot.data(), ws);
    const DenseStack dense =
        CalcDenseStack(c.model, c.controls, false, c.t, c.q.data(), c.q_dot.data(), ws);
    EXPECT_LT(RelativeError(AsVector(ws.accel_formation), dense.formation), 1e-10);
    EXPECT_LT(RelativeError(EveryRobot(ws.accel_leader, c.model.nodes), dense.leader), 1e-10);
  }
}

TEST_P(GukTest, LevelOneSatisfiesTheFormationConstraint) {
  // A(a + aᶜᵉ) = b exactly (26): the spanning tree makes b lie in the range of A.
  std::mt19937_64 rng(100 + GetParam());
  for (int trial = 0; trial < 20; ++trial) {
    Case c = MakeCase(2 + trial % 7, rng, false, false);
    Workspace ws(c.model);
    CalcAcceleration(c.model, c.controls, false, c.t, c.q.data(), c.q_dot.data(), ws);
    const DenseStack dense =
        CalcDenseStack(c.model, c.controls, false, c.t, c.q.data(), c.q_dot.data(), ws);
    VectorXd free_accel(c.model.dof);
    CalcFreeAcceleration(c.model, c.q_dot.data(), free_accel.data());
    const VectorXd accel = free_accel + AsVector(ws.accel_formation);
    EXPECT_LT((dense.jacobian * accel - dense.b).norm() / std::max(1.0, dense.b.norm()), 1e-10);
  }
}

TEST_P(GukTest, RegionLevelEqualsDenseAndIsACommonMotion) {
  std::mt19937_64 rng(200 + GetParam());
  int compared = 0;
  for (int trial = 0; trial < 30; ++trial) {
    Case c = MakeCase(1 + trial % 8, rng, trial % 2 == 0, true);
    Workspace ws(c.model);
    CalcAcceleration(c.model, c.controls, true, c.t, c.q.data(), c.q_dot.data(), ws);
    const DenseStack dense =
        CalcDenseStack(c.model, c.controls, true, c.t, c.q.data(), c.q_dot.data(), ws);
    Eigen::JacobiSVD<Eigen::MatrixXd> svd(dense.p2);
    const auto& sigma = svd.singularValues();
    ASSERT_GT(sigma(1), 0.0);
    if (sigma(1) / sigma(0) <= 1e-8) continue;  // DESIGN §2: compare where p₂ is not degenerate
    ++compared;
    EXPECT_LT(RelativeError(EveryRobot(ws.accel_region, c.model.nodes), dense.region), 1e-9);
    EXPECT_LT(RelativeError(EveryRobot(ws.accel_leader, c.model.nodes), dense.leader), 1e-9);
    // The dense N₁ r* is a common motion too: the structured path's one 3-vector loses nothing.
    for (int i = 1; i < c.model.nodes; ++i) {
      for (int k = 0; k < 3; ++k) {
        EXPECT_NEAR(dense.region(3 * i + k), dense.region(k), 1e-9 * (1 + dense.region.norm()))
            << "robot " << i;
      }
    }
    EXPECT_EQ(ws.accel_region[2], 0.0);
  }
  EXPECT_GT(compared, 20);
}

TEST_P(GukTest, LeaderPathIsTrackedExactlyWhileTheRegionIsInactive) {
  std::mt19937_64 rng(300 + GetParam());
  for (int trial = 0; trial < 20; ++trial) {
    Case c = MakeCase(1 + trial % 6, rng, true, false);
    Workspace ws(c.model);
    CalcAcceleration(c.model, c.controls, false, c.t, c.q.data(), c.q_dot.data(), ws);
    for (int k = 0; k < 3; ++k) {
      const double b3 = ws.leader_ref_ddot[k] -
                        c.controls.AlphaLeader() * (c.q_dot[k] - ws.leader_ref_dot[k]) -
                        c.controls.BetaLeader() * (c.q[k] - ws.leader_ref[k]);
      EXPECT_NEAR(ws.qddot[k], b3, 1e-10 * std::max(1.0, std::abs(b3)));
    }
    // The leader task moves everyone together, so the formation constraint still holds.
    const DenseStack dense =
        CalcDenseStack(c.model, c.controls, false, c.t, c.q.data(), c.q_dot.data(), ws);
    EXPECT_LT(
        (dense.jacobian * AsVector(ws.qddot) - dense.b).norm() / std::max(1.0, dense.b.norm()),
        1e-10);
  }
}

INSTANTIATE_TEST_SUITE_P(Seeds, GukTest, ::testing::Values(1, 2, 3));

}  // namespace
}  // namespace guk
