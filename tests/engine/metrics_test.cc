// The per-frame metrics and the run summary against independent routes: eᵢ of (34) summed over
// the scenario's own edge list, the torques by the dense pseudo-inverse P⁺M of the robot model,
// and the summary against the frames it was given, folded by hand.

#include "engine/metrics.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <random>
#include <vector>

#include <gtest/gtest.h>

#include "engine/constraint_stack_dense.h"
#include "engine/region_geometry.h"
#include "engine/robot.h"
#include "tests/engine/test_scenarios.h"

namespace guk {
namespace {

struct Case {
  Scenario scenario;
  Model model;
  Workspace ws;
  std::vector<double> q;  // (x, y, θ) per node

  explicit Case(Scenario s) : scenario(std::move(s)), model(BuildModel(scenario)), ws(model) {}
};

Case RandomCase(int followers, std::uint64_t seed) {
  std::mt19937_64 rng(seed);
  Case c(testing::RandomScenario(followers, rng, true));
  std::uniform_real_distribution<double> unit(-1.0, 1.0);
  c.q.resize(static_cast<std::size_t>(c.model.dof));
  for (double& v : c.q) v = 10 * unit(rng);
  for (std::size_t k = 3; k < c.ws.h.size(); ++k) c.ws.h[k] = 10 * unit(rng);  // h₀ = 0
  return c;
}

Frame FrameFor(const Model& model) {
  Frame frame;
  frame.robots.resize(static_cast<std::size_t>(model.nodes));
  return frame;
}

TEST(MetricsTest, FormationErrorIsEquation34OverTheScenariosEdges) {
  for (const std::uint64_t seed : {1u, 2u, 3u}) {
    Case s = RandomCase(12, seed);
    Frame frame = FrameFor(s.model);
    CalcFormationError(s.model, s.q.data(), s.ws, frame);
    // eᵢ = Σⱼ āᵢⱼ[(qᵢ − qⱼ) − (hᵢ − hⱼ)]: j → i edges and the leader's links (j = 0).
    std::vector<std::array<double, 3>> e(static_cast<std::size_t>(s.model.nodes), {0, 0, 0});
    const auto add = [&](int i, int j, double weight) {
      for (int k = 0; k < 3; ++k) {
        e[i][k] +=
            weight * ((s.q[3 * i + k] - s.q[3 * j + k]) - (s.ws.h[3 * i + k] - s.ws.h[3 * j + k]));
      }
    };
    for (const Edge& edge : s.scenario.edges) add(edge.to, edge.from, edge.weight);
    for (const LeaderLink& link : s.scenario.leader_links) add(link.to, 0, link.weight);
    double total = 0;
    for (int i = 0; i < s.model.nodes; ++i) {
      const RobotSample& r = frame.robots[i];
      const double norm = std::hypot(e[i][0], e[i][1], e[i][2]);
      EXPECT_NEAR(r.ex, e[i][0], 1e-12 * (1 + std::abs(e[i][0]))) << "robot " << i;
      EXPECT_NEAR(r.ey, e[i][1], 1e-12 * (1 + std::abs(e[i][1]))) << "robot " << i;
      EXPECT_NEAR(r.etheta, e[i][2], 1e-12 * (1 + std::abs(e[i][2]))) << "robot " << i;
      EXPECT_NEAR(r.e_norm, norm, 1e-12 * (1 + norm)) << "robot " << i;
      total += norm;
    }
    EXPECT_EQ(frame.robots[0].e_norm, 0.0);  // the leader hears no one
    EXPECT_NEAR(frame.e_norm_total, total, 1e-12 * (1 + total));
  }
}

TEST(MetricsTest, ACommonMotionOfAllRobotsLeavesTheFormationErrorBitForBit) {
  Case s = RandomCase(9, 4);
  // Positions and h on a grid of 1/8, the motion 1024: every sum and difference is exact, so
  // the error computed from differences cannot see the motion at all.
  for (double& v : s.q) v = std::round(8 * v) / 8;
  for (double& v : s.ws.h) v = std::round(8 * v) / 8;
  Frame before = FrameFor(s.model);
  CalcFormationError(s.model, s.q.data(), s.ws, before);
  for (int i = 0; i < s.model.nodes; ++i) {
    s.q[3 * i] += 1024;
    s.q[3 * i + 1] -= 1024;
  }
  Frame after = FrameFor(s.model);
  CalcFormationError(s.model, s.q.data(), s.ws, after);
  EXPECT_GT(before.e_norm_total, 1.0);  // a formation error to keep, not zeros
  for (int i = 0; i < s.model.nodes; ++i) {
    EXPECT_EQ(after.robots[i].ex, before.robots[i].ex) << i;
    EXPECT_EQ(after.robots[i].ey, before.robots[i].ey) << i;
    EXPECT_EQ(after.robots[i].etheta, before.robots[i].etheta) << i;
  }
  EXPECT_EQ(after.e_norm_total, before.e_norm_total);
}

TEST(MetricsTest, TorquesAreTheDensePseudoInverseOfTheForceAndTheLateralForceIsWhatIsLeft) {
  Case s = RandomCase(6, 5);
  std::mt19937_64 rng(6);
  std::uniform_real_distribution<double> unit(-1.0, 1.0);
  for (double& v : s.ws.accel_formation) v = 3 * unit(rng);
  for (int k = 0; k < 3; ++k) {
    s.ws.accel_region[k] = unit(rng);
    s.ws.accel_leader[k] = unit(rng);
  }
  Frame frame = FrameFor(s.model);
  CalcTorques(s.model, s.q.data(), s.ws, frame);
  const Eigen::MatrixXd p = InputMatrix();
  const Eigen::MatrixXd p_pinv = PseudoInverse(p, 1e-12);
  double lateral_sq = 0;
  for (int i = 0; i < s.model.nodes; ++i) {
    const Eigen::Matrix3d m = MassMatrix(s.model.robot_params[i], s.q[3 * i + 2]);
    Eigen::Vector3d equality, inequality;
    for (int k = 0; k < 3; ++k) {
      equality(k) = s.ws.accel_formation[3 * i + k] + s.ws.accel_leader[k];  // levels 1 and 3
      inequality(k) = s.ws.accel_region[k];                                  // level 2
    }
    const Eigen::Vector2d uce = p_pinv * m * equality;
    const Eigen::Vector2d uci = p_pinv * m * inequality;
    const RobotSample& r = frame.robots[i];
    EXPECT_NEAR(r.uce_r, uce(0), 1e-12 * (1 + uce.norm())) << i;
    EXPECT_NEAR(r.uce_l, uce(1), 1e-12 * (1 + uce.norm())) << i;
    EXPECT_NEAR(r.uci_r, uci(0), 1e-12 * (1 + uci.norm())) << i;
    EXPECT_NEAR(r.uci_l, uci(1), 1e-12 * (1 + uci.norm())) << i;
    const Eigen::Vector3d force = m * (equality + inequality);
    lateral_sq += ((Eigen::Matrix3d::Identity() - p * p_pinv) * force).squaredNorm();
  }
  EXPECT_NEAR(frame.unrealizable_force, std::sqrt(lateral_sq), 1e-12 * (1 + lateral_sq));
}

TEST(MetricsTest, TheSummaryIsTheFramesFoldedByHand) {
  Scenario scenario;
  scenario.robots.resize(4);
  scenario.edges = {{1, 2, 1.0}, {2, 3, 1.0}};
  scenario.leader_links = {{1, 1.0}};
  scenario.formation.h.assign(3, {"0", "0", "0"});
  scenario.region = RegionConfig{true, Box{-10, 10, -5, 5}, Box{-9, 9, -4, 4}};
  scenario.sim.actuation = Actuation::kWheels;
  const Model model = BuildModel(scenario);
  const Controls controls = InitialControls(scenario);
  std::mt19937_64 rng(7);
  std::uniform_real_distribution<double> unit(-1.0, 1.0);
  std::vector<Frame> frames;
  for (long k = 0; k < 200; ++k) {
    Frame f = FrameFor(model);
    f.index = k;
    f.t = 0.1 * static_cast<double>(k);
    f.region_active = k % 3 == 0;
    for (RobotSample& r : f.robots) {
      r.x = 9 * unit(rng);
      r.y = 4 * unit(rng);
      r.e_norm = std::abs(unit(rng)) * std::exp(-0.05 * static_cast<double>(k));
      r.uce_r = 5 * unit(rng);
      r.uce_l = 5 * unit(rng);
      r.uci_r = unit(rng);
      r.uci_l = unit(rng);
    }
    f.robots[0].e_norm = 0;
    for (const RobotSample& r : f.robots) f.e_norm_total += r.e_norm;
    f.unrealizable_force = std::abs(unit(rng));
    // Ties for the closest pair: 0.25 at frames 40 and 90, where the first must be named.
    f.min_robot_distance = k == 40 || k == 90 ? 0.25 : 0.5 + std::abs(unit(rng));
    f.closest_first = static_cast<int>(k % 3);
    f.closest_second = 3;
    frames.push_back(f);
  }
  SummaryAccumulator summary(model, controls);
  for (const Frame& f : frames) summary.Add(f, controls);

  double max_total = 0, max_unrealizable = 0, max_uce = 0, max_uci = 0;
  double min_boundary = std::numeric_limits<double>::infinity();
  long active = 0;
  std::vector<double> max_e(3, 0.0);
  for (const Frame& f : frames) {
    max_total = std::max(max_total, f.e_norm_total);
    max_unrealizable = std::max(max_unrealizable, f.unrealizable_force);
    active += f.region_active ? 1 : 0;
    for (int i = 0; i < 4; ++i) {
      const RobotSample& r = f.robots[i];
      if (i > 0) max_e[i - 1] = std::max(max_e[i - 1], r.e_norm);
      max_uce = std::max({max_uce, std::abs(r.uce_r), std::abs(r.uce_l)});
      max_uci = std::max({max_uci, std::abs(r.uci_r), std::abs(r.uci_l)});
      min_boundary = std::min(min_boundary, OuterBoxDistance(scenario.region->outer, r.x, r.y));
    }
  }
  for (int i = 1; i <= 3; ++i) {
    EXPECT_EQ(summary.final_e_norm[i - 1], frames.back().robots[i].e_norm);
    EXPECT_EQ(summary.max_e_norm[i - 1], max_e[i - 1]);
  }
  EXPECT_EQ(summary.final_e_norm_total, frames.back().e_norm_total);
  EXPECT_EQ(summary.max_e_norm_total, max_total);
  EXPECT_EQ(summary.region_active_frames, active);
  ASSERT_TRUE(summary.max_unrealizable_force);
  EXPECT_EQ(*summary.max_unrealizable_force, max_unrealizable);
  EXPECT_EQ(summary.max_abs_uce, max_uce);
  EXPECT_EQ(summary.max_abs_uci, max_uci);
  ASSERT_TRUE(summary.min_boundary_distance);
  EXPECT_EQ(*summary.min_boundary_distance, min_boundary);
  ASSERT_TRUE(summary.min_robot_distance);
  EXPECT_EQ(summary.min_robot_distance->distance, 0.25);
  EXPECT_EQ(summary.min_robot_distance->t, frames[40].t);
  EXPECT_EQ(summary.min_robot_distance->first, frames[40].closest_first);
  EXPECT_EQ(summary.min_robot_distance->second, 3);
}

}  // namespace
}  // namespace guk
