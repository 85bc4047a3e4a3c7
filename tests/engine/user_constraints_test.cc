// Constraints given as data (engine/user_constraints.*): exact jets in several variables, the
// structured stack against the dense generic one, and the paper's box written as constraints.

#include "engine/user_constraints.h"

#include <cmath>
#include <cstdio>
#include <fstream>
#include <random>
#include <sstream>
#include <string>
#include <utility>

#include <gtest/gtest.h>

#include "engine/constraint_stack.h"
#include "engine/scenario/scenario_json.h"
#include "engine/simulation.h"
#include "engine/user_constraints_dense.h"
#include "tests/engine/test_scenarios.h"

namespace guk {
namespace {

using Eigen::VectorXd;

double RelativeError(const VectorXd& a, const VectorXd& b) {
  return (a - b).norm() / std::max(1.0, b.norm());
}

StateJet Evaluate(const StateExpression& e, double t, const std::vector<double>& q,
                  const std::vector<double>& q_dot, int own) {
  std::vector<StateJet> stack(static_cast<std::size_t>(e.stack_size()) + 1);
  return e.Evaluate(t, q.data(), q_dot.data(), own, nullptr, stack.data());
}

TEST(StateJetTest, PairDistanceHasTheExactGradientRateAndCurvature) {
  // φ = ‖p₂ − p₁‖ − 2.5: ∇φ = ±Δ/d, φ̇ = Δ·Δ̇/d, φ̈|_{q̈=0} = (‖Δ̇‖² − φ̇²)/d by hand.
  const StateExpression phi("hypot(x[2] - x[1], y[2] - y[1]) - 2.5", "/c", {}, {}, false, 3, {});
  std::mt19937_64 rng(7);
  std::uniform_real_distribution<double> unit(-1.0, 1.0);
  for (int trial = 0; trial < 50; ++trial) {
    std::vector<double> q(9), q_dot(9);
    for (int k = 0; k < 9; ++k) {
      q[k] = 3 * unit(rng);
      q_dot[k] = unit(rng);
    }
    const StateJet j = Evaluate(phi, 0.0, q, q_dot, -1);
    const double dx = q[6] - q[3], dy = q[7] - q[4];
    const double vx = q_dot[6] - q_dot[3], vy = q_dot[7] - q_dot[4];
    const double d = std::hypot(dx, dy);
    const double rate = (dx * vx + dy * vy) / d;
    EXPECT_NEAR(j.along.v, d - 2.5, 1e-14);
    EXPECT_NEAR(j.along.d, rate, 1e-13);
    EXPECT_NEAR(j.along.dd, (vx * vx + vy * vy - rate * rate) / d, 1e-12);
    ASSERT_EQ(phi.variable_count(), 4);
    for (int k = 0; k < 4; ++k) {
      const int dof = phi.DofOf(k, 0);
      const double expected = dof == 6 ? dx / d : dof == 7 ? dy / d : dof == 3 ? -dx / d : -dy / d;
      EXPECT_NEAR(j.grad[k], expected, 1e-14) << "dof " << dof;
    }
  }
}

TEST(StateJetTest, MovingObstacleRateIncludesTheTimeDerivative) {
  // g = ‖(x − 10 − 0.2t, y − 2)‖ of robot 1: ġ = (u(ẋ − 0.2) + w ẏ)/g, g̈ = (‖(ẋ−0.2, ẏ)‖² − ġ²)/g.
  const StateExpression g("hypot(x - 10 - 0.2*t, y - 2)", "/c", {}, {}, true, 2, {});
  const std::vector<double> q = {0, 0, 0, 7.5, 3.1, 0.4}, q_dot = {0, 0, 0, 0.9, -0.3, 1.1};
  const double t = 2.5;
  const StateJet j = Evaluate(g, t, q, q_dot, 1);
  const double u = 7.5 - 10 - 0.2 * t, w = 3.1 - 2;
  const double d = std::hypot(u, w);
  const double rate = (u * (0.9 - 0.2) + w * -0.3) / d;
  EXPECT_NEAR(j.along.v, d, 1e-14);
  EXPECT_NEAR(j.along.d, rate, 1e-14);
  EXPECT_NEAR(j.along.dd, ((0.7 * 0.7 + 0.09) - rate * rate) / d, 1e-13);
  EXPECT_EQ(g.DofOf(0, 1), 3);
  EXPECT_NEAR(j.grad[0], u / d, 1e-15);
  EXPECT_NEAR(j.grad[1], w / d, 1e-15);
}

TEST(StateJetTest, AnIndexThatIsNoRobotIdIsAnErrorAtItsColumn) {
  // 1e54 is past long long's range: the check must refuse it before any integer cast.
  const std::string expected = "expected a robot id (0, 1, 2, …) after 'x['";
  const std::pair<std::string, std::string> cases[] = {
      {"1e54", "col 3: unexpected number '1e54', " + expected},
      {"11111111111111111111111",
       "col 3: unexpected number '11111111111111111111111', " + expected},
      {"2.5", "col 3: unexpected number '2.5', " + expected},
      {"-1", "col 3: unexpected '-', " + expected},
  };
  for (const auto& [index, message] : cases) {
    const std::string phi = "x[" + index + "] - 1";
    try {
      StateExpression(phi, "/constraints/0/phi", {}, {}, false, 3, {});
      ADD_FAILURE() << phi;
    } catch (const ExprError& e) {
      EXPECT_EQ(e.message(), message) << phi;
    }
  }
}

TEST(StateJetTest, VelocitiesAndUnknownRobotsAreErrorsWithColumns) {
  EXPECT_THROW(StateExpression("x + vx", "/c/g", {}, {}, true, 3, {}), ExprError);
  try {
    StateExpression("x[7] - 1", "/constraints/0/phi", {}, {}, false, 3, {});
    FAIL();
  } catch (const ExprError& e) {
    EXPECT_EQ(std::string(e.what()),
              "/constraints/0/phi col 1: robot id 7 in 'x[7]' is out of range, the robots are 0 "
              "to 2");
  }
  try {
    StateExpression("omega * 2", "/constraints/1/g", {}, {}, true, 3, {});
    FAIL();
  } catch (const ExprError& e) {
    EXPECT_EQ(e.message(),
              "col 1: a constraint is a function of positions and t; 'omega' is a "
              "velocity");
  }
}

ConstraintConfig Interval(std::string name, std::string g, std::optional<double> outer_lo,
                          std::optional<double> outer_hi, std::optional<double> inner_lo,
                          std::optional<double> inner_hi, std::string group = "") {
  ConstraintConfig c;
  c.name = std::move(name);
  c.kind = ConstraintKind::kInterval;
  c.expression = std::move(g);
  c.outer_lo = outer_lo;
  c.outer_hi = outer_hi;
  c.inner_lo = inner_lo;
  c.inner_hi = inner_hi;
  c.group = std::move(group);
  return c;
}

// The paper's box of testing::TestRegion as two intervals of one group.
std::vector<ConstraintConfig> BoxAsConstraints() {
  return {Interval("box-x", "x", -10, 50, -9.5, 49.5, "box"),
          Interval("box-y", "y", -15, 15, -14.5, 14.5, "box")};
}

struct Case {
  Scenario scenario;
  Model model;
  Controls controls;
  std::vector<double> q, q_dot;
  double t = 0;
};

Case MakeCase(int followers, std::mt19937_64& rng, std::vector<ConstraintConfig> constraints) {
  Scenario scenario = testing::RandomScenario(followers, rng, true);
  scenario.constraints = std::move(constraints);
  Case c{scenario, BuildModel(scenario), InitialControls(scenario), {}, {}, 0.0};
  std::uniform_real_distribution<double> unit(-1.0, 1.0);
  for (int k = 0; k < c.model.dof; ++k) {
    const bool x_axis = k % 3 == 0, y_axis = k % 3 == 1;
    c.q.push_back(x_axis ? 20 + 29.9 * unit(rng) : y_axis ? 14.9 * unit(rng) : 3 * unit(rng));
    c.q_dot.push_back(2 * unit(rng));
  }
  c.q[0] = 49.8;  // the leader past the inner box: the region's rows act
  c.t = 10 * (1 + unit(rng));
  return c;
}

VectorXd Structured(Case& c, ConstraintSolver& solver, bool region_active) {
  Workspace ws(c.model);
  solver.SampleActivity(c.model, c.t, c.q.data(), c.q_dot.data());
  solver.CalcAcceleration(c.model, c.controls, region_active, c.t, c.q.data(), c.q_dot.data(), ws,
                          nullptr, nullptr);
  return Eigen::Map<const VectorXd>(ws.qddot.data(), c.model.dof);
}

TEST(UserConstraintsTest, BoxAsTwoGroupedIntervalsEqualsTheBuiltInRegion) {
  std::mt19937_64 rng(11);
  for (int trial = 0; trial < 20; ++trial) {
    Case c = MakeCase(1 + trial % 7, rng, BoxAsConstraints());
    ConstraintSolver solver(c.scenario, c.model);
    const VectorXd general = Structured(c, solver, false);
    ASSERT_EQ(solver.rows(ConstraintLevel::kRegion).size(), 2u * c.model.nodes);

    Controls with_region = c.controls;
    with_region.region = testing::TestRegion();
    Workspace ws(c.model);
    CalcAcceleration(c.model, with_region, true, c.t, c.q.data(), c.q_dot.data(), ws);
    const VectorXd built_in = Eigen::Map<const VectorXd>(ws.qddot.data(), c.model.dof);
    EXPECT_LT(RelativeError(general, built_in), 1e-10) << "trial " << trial;
  }
}

TEST(UserConstraintsTest, StructuredRegionLevelEqualsTheDensePseudoInverses) {
  std::mt19937_64 rng(12);
  for (int trial = 0; trial < 20; ++trial) {
    std::vector<ConstraintConfig> constraints = BoxAsConstraints();
    // A disc around (20, 0) that every robot is outside of, and a moving one-sided bound.
    constraints.push_back(Interval("arena", "hypot(x - 20, y)", std::nullopt, 40, std::nullopt, 1));
    constraints.push_back(
        Interval("rock", "hypot(x - 10 - 0.2*t, y - 2)", 0.01, std::nullopt, 100, std::nullopt));
    Case c = MakeCase(1 + trial % 7, rng, constraints);
    ConstraintSolver solver(c.scenario, c.model);
    const VectorXd structured = Structured(c, solver, trial % 2 == 0);
    Workspace ws(c.model);
    Controls controls = c.controls;
    controls.region = testing::TestRegion();
    const DenseConstrainedStack dense = CalcDenseConstrainedStack(
        c.model, controls, false, solver, c.t, c.q.data(), c.q_dot.data(), ws);
    EXPECT_GT(solver.rows(ConstraintLevel::kRegion).size(), 2u * c.model.nodes);
    EXPECT_LT(RelativeError(structured, dense.qddot()), 1e-9) << "trial " << trial;
  }
}

TEST(UserConstraintsTest, SafetyRowsHoldExactlyAndTheFormationTakesWhatTheyLeave) {
  std::mt19937_64 rng(13);
  for (int trial = 0; trial < 10; ++trial) {
    ConstraintConfig bar;
    bar.name = "bar";
    bar.kind = ConstraintKind::kEquality;
    bar.expression = "hypot(x[2] - x[1], y[2] - y[1]) - 2.5";
    bar.alpha = 3;
    bar.beta = 2;
    bar.level = ConstraintLevel::kSafety;
    Case c = MakeCase(3, rng, {bar});
    ConstraintSolver solver(c.scenario, c.model);
    const VectorXd qddot = Structured(c, solver, false);
    // φ̈ = −α_c φ̇ − β_c φ, by hand from the pair distance.
    const double dx = c.q[6] - c.q[3], dy = c.q[7] - c.q[4];
    const double d = std::hypot(dx, dy);
    const double vx = c.q_dot[6] - c.q_dot[3], vy = c.q_dot[7] - c.q_dot[4];
    const double rate = (dx * vx + dy * vy) / d;
    const double ax = qddot(6) - qddot(3), ay = qddot(7) - qddot(4);
    const double phi_ddot = (dx * ax + dy * ay) / d + (vx * vx + vy * vy - rate * rate) / d;
    EXPECT_NEAR(phi_ddot, -3 * rate - 2 * (d - 2.5), 1e-9);
  }
}

nlohmann::json LoadPreset(const std::string& name) {
  std::ifstream in(GUK_SOURCE_DIR "/engine/presets/" + name + ".json");
  std::stringstream text;
  text << in.rdbuf();
  return nlohmann::json::parse(text.str());
}

TEST(UserConstraintsTest, PaperFig6BoxAsConstraintsReproducesTheBuiltInRegion) {
  nlohmann::json doc = LoadPreset("paper-fig6");
  doc["sim"]["t_end"] = 200;
  nlohmann::json general = doc;
  general.erase("region");
  general["constraints"] = nlohmann::json::parse(R"json([
    {"name": "x", "kind": "interval", "robots": "all", "g": "x", "outer": [-10, 50],
     "inner": [-9.5, 49.5], "group": "box"},
    {"name": "y", "kind": "interval", "robots": "all", "g": "y", "outer": [-15, 15],
     "inner": [-14.5, 14.5], "group": "box"}])json");
  const ParseResult a = ParseScenario(doc);
  const ParseResult b = ParseScenario(general);
  ASSERT_TRUE(a.scenario && b.scenario);
  Simulation built_in(*a.scenario);
  Simulation as_data(*b.scenario);
  double worst = 0;
  long active_frames = 0;
  while (!built_in.done()) {
    ASSERT_TRUE(built_in.Advance());
    ASSERT_TRUE(as_data.Advance());
    const Frame& f = built_in.frame();
    const Frame& g = as_data.frame();
    ASSERT_EQ(f.t, g.t);
    if (f.region_active) ++active_frames;
    for (std::size_t i = 0; i < f.robots.size(); ++i) {
      const RobotSample& r = f.robots[i];
      const RobotSample& s = g.robots[i];
      for (const auto& [u, v] : {std::pair{r.x, s.x},
                                 {r.y, s.y},
                                 {r.theta, s.theta},
                                 {r.vx, s.vx},
                                 {r.vy, s.vy},
                                 {r.omega, s.omega},
                                 {r.e_norm, s.e_norm},
                                 {r.uci_r, s.uci_r},
                                 {r.uce_l, s.uce_l}}) {
        worst = std::max(worst, std::abs(u - v));
      }
    }
  }
  EXPECT_EQ(as_data.status(), RunStatus::kCompleted);
  EXPECT_GT(active_frames, 0);  // the region did act
  std::printf("fig6 to t = 200: %ld frames with the region acting, worst difference %.3g\n",
              active_frames, worst);
  EXPECT_LT(worst, 1e-6);
}

}  // namespace
}  // namespace guk
