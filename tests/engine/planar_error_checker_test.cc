// The integrator's error measure (engine/planar_error_checker.h) against its definition: a
// robot's position and velocity errors are planar vectors measured against their own length, a
// rotation of the scene leaves the measure as it was, and a ring ten times larger (with ten times
// the robots, 1 m apart) takes the steps the smaller one takes.

#include "engine/planar_error_checker.h"

#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <numbers>
#include <random>
#include <vector>

#include <gtest/gtest.h>

#include "engine/scenario/scenario_json.h"
#include "engine/simulation.h"
#include "tests/support/ring_scenario.h"

namespace guk {
namespace {

TEST(PlanarErrorChecker, APlanarErrorIsMeasuredAgainstTheVectorsLength) {
  const PlanarErrorChecker checker(/*atol=*/0.0, /*rtol=*/1e-9);
  // Position (3, 4), length 5; error (3e-9, 4e-9), length 5e-9: exactly at the tolerance.
  const double x[] = {3.0, 4.0, 0.5};
  const double err[] = {3e-9, 4e-9, 0.0};
  EXPECT_DOUBLE_EQ(checker.Measure(x, err, 3), 1.0);
}

TEST(PlanarErrorChecker, AVelocityComponentCrossingZeroIsNotHeldToAtol) {
  // A robot moving along x at 1 m/s with an error of 1e-9 m/s across its path: measured per
  // component, ẏ = 0 would be held to atol alone (ratio 10); as a vector, to atol + rtol·1.
  const double atol = 1e-10, rtol = 1e-8;
  const PlanarErrorChecker checker(atol, rtol);
  const double x[] = {1.0, 0.0, 0.0};
  const double err[] = {0.0, 1e-9, 0.0};
  EXPECT_DOUBLE_EQ(checker.Measure(x, err, 3), 1e-9 / (atol + rtol * 1.0));
}

TEST(PlanarErrorChecker, HeadingsAreMeasuredAlone) {
  const double atol = 1e-10, rtol = 1e-8;
  const PlanarErrorChecker checker(atol, rtol);
  const double x[] = {100.0, 0.0, 2.0};
  const double err[] = {0.0, 0.0, 5e-8};
  EXPECT_DOUBLE_EQ(checker.Measure(x, err, 3), 5e-8 / (atol + rtol * 2.0));
}

TEST(PlanarErrorChecker, TheWorstTripleSetsTheMeasure) {
  const PlanarErrorChecker checker(1e-10, 1e-8);
  std::vector<double> x(3 * 40), err(3 * 40);
  std::mt19937_64 rng(3);
  std::uniform_real_distribution<double> unit(-1.0, 1.0);
  for (double& v : x) v = 10 * unit(rng);
  for (double& v : err) v = 1e-9 * unit(rng);
  double worst = 0.0;
  for (int k = 0; k < 40; ++k) {
    const double* xk = &x[3 * k];
    const double* ek = &err[3 * k];
    worst = std::max(worst, checker.Measure(xk, ek, 3));
  }
  EXPECT_EQ(checker.Measure(x.data(), err.data(), x.size()), worst);
  // Odeint calls it with the whole state, the derivative and the step (ignored here).
  struct NoAlgebra {
  } algebra;
  EXPECT_EQ(checker.error(algebra, x, x, err, 0.1), worst);
}

TEST(PlanarErrorChecker, ARotationOfTheSceneLeavesTheMeasure) {
  const PlanarErrorChecker checker(1e-10, 1e-8);
  std::mt19937_64 rng(11);
  std::uniform_real_distribution<double> unit(-1.0, 1.0);
  const int triples = 200;
  std::vector<double> x(3 * triples), err(3 * triples);
  for (double& v : x) v = 50 * unit(rng);
  for (double& v : err) v = 1e-7 * unit(rng);
  const double measured = checker.Measure(x.data(), err.data(), x.size());
  for (double angle : {0.3, std::numbers::pi / 2, 2.0, -1.1}) {
    const double c = std::cos(angle), s = std::sin(angle);
    std::vector<double> rx = x, rerr = err;
    for (int k = 0; k < triples; ++k) {
      rx[3 * k] = c * x[3 * k] - s * x[3 * k + 1];
      rx[3 * k + 1] = s * x[3 * k] + c * x[3 * k + 1];
      rerr[3 * k] = c * err[3 * k] - s * err[3 * k + 1];
      rerr[3 * k + 1] = s * err[3 * k] + c * err[3 * k + 1];
    }
    EXPECT_NEAR(checker.Measure(rx.data(), rerr.data(), rx.size()), measured, 1e-12 * measured)
        << "rotated by " << angle;
  }
}

// The ring of BM_RingRun (tests/bench/guk_bench.cc): robots 1 m apart.
long RingSteps(int followers) {
  const double radius = test_support::OneMetreSpacing(followers + 1);
  const ParseResult parsed = ParseScenario(test_support::RingScenario(followers, radius));
  EXPECT_TRUE(parsed.scenario);
  if (!parsed.scenario) return -1;
  Simulation simulation(*parsed.scenario);
  while (simulation.Advance()) {
  }
  EXPECT_EQ(simulation.status(), RunStatus::kCompleted);
  return simulation.steps();
}

TEST(PlanarErrorChecker, ARingTenTimesLargerTakesTheSameSteps) {
  // Measured per component, the 1 591 m ring took 147 steps where the 159 m one took 101: its
  // velocities crossing zero were held to atol while their error grew with w²R. The same motion
  // asked to the same relative accuracy takes the same steps.
  const long small = RingSteps(999);
  const long large = RingSteps(9999);
  EXPECT_LE(std::labs(large - small), 2) << small << " steps at 10³ robots, " << large << " at 10⁴";
}

}  // namespace
}  // namespace guk
