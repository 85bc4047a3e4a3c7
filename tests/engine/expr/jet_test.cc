// Jet arithmetic (engine/expr/jet_math.h): every operator and function carries exact first and
// second time derivatives. The reference is a central finite difference of the value alone.

#include "engine/expr/jet_math.h"

#include <cmath>
#include <functional>
#include <numbers>
#include <string>
#include <vector>

#include <gtest/gtest.h>

namespace guk {
namespace {

using JetOfTime = std::function<Jet(const Jet& t)>;

// Step and tolerances of the finite-difference reference. With h = 1e-4 the central first
// difference has a truncation error of h²/6·|f'''| ≈ 2e-9 and a rounding error of ε|f|/h ≈ 2e-12;
// the second difference h²/12·|f''''| ≈ 1e-9 and 4ε|f|/h² ≈ 1e-7. Both tolerances are relative
// to max(1, |reference|).
constexpr double kStep = 1e-4;
constexpr double kFirstTolerance = 1e-6;
constexpr double kSecondTolerance = 1e-4;
const std::vector<double> kTimes = {0.3, 1.1, 2.7};

void ExpectMatchesFiniteDifferences(const std::string& name, const JetOfTime& f, double t) {
  const Jet jet = f(Jet::Time(t));
  const double before = f(Jet::Time(t - kStep)).v;
  const double after = f(Jet::Time(t + kStep)).v;
  const double first = (after - before) / (2.0 * kStep);
  const double second = (after - 2.0 * jet.v + before) / (kStep * kStep);
  ASSERT_TRUE(std::isfinite(jet.v) && std::isfinite(jet.d) && std::isfinite(jet.dd))
      << name << " at t = " << t;
  EXPECT_NEAR(jet.d, first, kFirstTolerance * std::max(1.0, std::abs(first)))
      << name << " at t = " << t;
  EXPECT_NEAR(jet.dd, second, kSecondTolerance * std::max(1.0, std::abs(second)))
      << name << " at t = " << t;
}

// Inner functions with non-zero first and second derivatives, so that both terms of the chain
// rule are exercised. Their ranges over t in [0.3, 2.7] suit the domains below.
Jet Quadratic(const Jet& t, double c0, double c1, double c2) {
  return Jet::Constant(c0) + Jet::Constant(c1) * t + Jet::Constant(c2) * t * t;
}
Jet Mixed(const Jet& t) { return Quadratic(t, 0.3, 0.4, -0.1); }       // 0.41 … 0.65
Jet Unit(const Jet& t) { return Quadratic(t, 0.2, 0.1, 0.05); }        // 0.24 … 0.83, |u| < 1
Jet Positive(const Jet& t) { return Quadratic(t, 0.5, 0.3, 0.1); }     // 0.60 … 2.04
Jet Negative(const Jet& t) { return Quadratic(t, -1.5, -0.3, 0.1); }   // −1.71 … −1.58
Jet Oscillating(const Jet& t) { return Sin(Jet::Constant(2.0) * t); }  // both signs

struct Case {
  std::string name;
  JetOfTime f;
};

std::vector<Case> Cases() {
  return {
      {"a + b", [](const Jet& t) { return Mixed(t) + Positive(t); }},
      {"a - b", [](const Jet& t) { return Mixed(t) - Positive(t); }},
      {"a * b", [](const Jet& t) { return Mixed(t) * Positive(t); }},
      {"a / b", [](const Jet& t) { return Mixed(t) / Positive(t); }},
      {"-a", [](const Jet& t) { return -Mixed(t); }},
      {"sin", [](const Jet& t) { return Sin(Positive(t)); }},
      {"cos", [](const Jet& t) { return Cos(Positive(t)); }},
      {"tan", [](const Jet& t) { return Tan(Mixed(t)); }},
      {"asin", [](const Jet& t) { return Asin(Unit(t)); }},
      {"acos", [](const Jet& t) { return Acos(Unit(t)); }},
      {"atan", [](const Jet& t) { return Atan(Negative(t)); }},
      {"atan2", [](const Jet& t) { return Atan2(Oscillating(t), Negative(t)); }},
      {"sinh", [](const Jet& t) { return Sinh(Negative(t)); }},
      {"cosh", [](const Jet& t) { return Cosh(Negative(t)); }},
      {"tanh", [](const Jet& t) { return Tanh(Mixed(t)); }},
      {"exp", [](const Jet& t) { return Exp(Positive(t)); }},
      {"log", [](const Jet& t) { return Log(Positive(t)); }},
      {"sqrt", [](const Jet& t) { return Sqrt(Positive(t)); }},
      {"abs of a negative", [](const Jet& t) { return Abs(Negative(t)); }},
      {"abs of a positive", [](const Jet& t) { return Abs(Positive(t)); }},
      {"min", [](const Jet& t) { return Min(Mixed(t), Oscillating(t)); }},
      {"max", [](const Jet& t) { return Max(Mixed(t), Oscillating(t)); }},
      {"pow, varying base and exponent", [](const Jet& t) { return Pow(Positive(t), Mixed(t)); }},
      {"pow, constant base", [](const Jet& t) { return Pow(Jet::Constant(2.0), Mixed(t)); }},
      {"pow, fractional exponent",
       [](const Jet& t) { return Pow(Positive(t), Jet::Constant(2.5)); }},
      {"pow, negative base, odd exponent",
       [](const Jet& t) { return Pow(Negative(t), Jet::Constant(3.0)); }},
      {"pow, negative base, negative exponent",
       [](const Jet& t) { return Pow(Negative(t), Jet::Constant(-2.0)); }},
  };
}

TEST(JetTest, EveryFunctionMatchesFiniteDifferences) {
  for (const Case& c : Cases()) {
    for (const double t : kTimes) ExpectMatchesFiniteDifferences(c.name, c.f, t);
  }
}

// min and max take both branches over [0.3, 2.7]: check the times really cover both.
TEST(JetTest, MinAndMaxAreTestedOnBothBranches) {
  int mixed_smaller = 0;
  for (const double t : kTimes) {
    if (Mixed(Jet::Time(t)).v < Oscillating(Jet::Time(t)).v) ++mixed_smaller;
  }
  EXPECT_GT(mixed_smaller, 0);
  EXPECT_LT(mixed_smaller, static_cast<int>(kTimes.size()));
}

TEST(JetTest, TimeAndConstant) {
  const Jet t = Jet::Time(2.5);
  EXPECT_EQ(t.v, 2.5);
  EXPECT_EQ(t.d, 1.0);
  EXPECT_EQ(t.dd, 0.0);
  const Jet c = Jet::Constant(-3.0);
  EXPECT_EQ(c.v, -3.0);
  EXPECT_EQ(c.d, 0.0);
  EXPECT_EQ(c.dd, 0.0);
}

TEST(JetTest, PolynomialDerivativesAreExact) {
  // t³ − 2t at t = 2: value 4, first 3t² − 2 = 10, second 6t = 12.
  const Jet t = Jet::Time(2.0);
  const Jet p = t * t * t - Jet::Constant(2.0) * t;
  EXPECT_DOUBLE_EQ(p.v, 4.0);
  EXPECT_DOUBLE_EQ(p.d, 10.0);
  EXPECT_DOUBLE_EQ(p.dd, 12.0);
}

TEST(JetTest, PowerRuleWorksForNegativeBasesWithIntegerExponents) {
  // (−t)³ at t = 2: −8, derivative −3t² = −12, second −6t = −12.
  const Jet cube = Pow(-Jet::Time(2.0), Jet::Constant(3.0));
  EXPECT_DOUBLE_EQ(cube.v, -8.0);
  EXPECT_DOUBLE_EQ(cube.d, -12.0);
  EXPECT_DOUBLE_EQ(cube.dd, -12.0);
  EXPECT_EQ(Pow(Jet::Constant(2.0), Jet::Constant(3.0)).v, 8.0);
  EXPECT_EQ(Pow(Jet::Constant(-2.0), Jet::Constant(2.0)).v, 4.0);
  EXPECT_TRUE(std::isnan(Pow(Jet::Constant(-2.0), Jet::Constant(0.5)).v));
}

TEST(JetTest, PowAtZeroBaseHasFiniteDerivatives) {
  // t^0 = 1, t^1 = t and t^2 at t = 0: no 0·∞ from n·t^(n−1) or n(n−1)·t^(n−2).
  const Jet zero = Jet::Time(0.0);
  const Jet p0 = Pow(zero, Jet::Constant(0.0));
  EXPECT_EQ(p0.v, 1.0);
  EXPECT_EQ(p0.d, 0.0);
  EXPECT_EQ(p0.dd, 0.0);
  const Jet p1 = Pow(zero, Jet::Constant(1.0));
  EXPECT_EQ(p1.v, 0.0);
  EXPECT_EQ(p1.d, 1.0);
  EXPECT_EQ(p1.dd, 0.0);
  const Jet p2 = Pow(zero, Jet::Constant(2.0));
  EXPECT_EQ(p2.v, 0.0);
  EXPECT_EQ(p2.d, 0.0);
  EXPECT_EQ(p2.dd, 2.0);
  // A constant zero base under a varying exponent stays 0.
  const Jet zero_to_t = Pow(Jet::Constant(0.0), Jet::Time(1.5));
  EXPECT_EQ(zero_to_t.v, 0.0);
  EXPECT_EQ(zero_to_t.d, 0.0);
  EXPECT_EQ(zero_to_t.dd, 0.0);
}

TEST(JetTest, ConstantArgumentsStayConstantWhereTheDerivativeIsInfinite) {
  for (const Jet& jet : {Sqrt(Jet::Constant(0.0)), Asin(Jet::Constant(1.0)),
                         Acos(Jet::Constant(-1.0)), Log(Jet::Constant(0.0))}) {
    EXPECT_EQ(jet.d, 0.0);
    EXPECT_EQ(jet.dd, 0.0);
  }
  EXPECT_EQ(Sqrt(Jet::Constant(0.0)).v, 0.0);
  EXPECT_DOUBLE_EQ(Asin(Jet::Constant(1.0)).v, std::numbers::pi / 2);
}

TEST(JetTest, PiecewiseFunctionsTakeTheChosenBranchsDerivatives) {
  const Jet t = Jet::Time(-2.0);
  const Jet abs = Abs(t * t * t);  // −t³ for t < 0: derivative −3t² = −12, second −6t = 12
  EXPECT_DOUBLE_EQ(abs.v, 8.0);
  EXPECT_DOUBLE_EQ(abs.d, -12.0);
  EXPECT_DOUBLE_EQ(abs.dd, 12.0);
  const Jet a = {1.0, 2.0, 3.0};
  const Jet b = {4.0, 5.0, 6.0};
  EXPECT_EQ(Min(a, b).d, 2.0);
  EXPECT_EQ(Min(b, a).d, 2.0);
  EXPECT_EQ(Max(a, b).dd, 6.0);
  EXPECT_EQ(Max(b, a).dd, 6.0);
}

TEST(JetTest, ComparisonsAndLogicAreConstantZeroOrOne) {
  const Jet small = {1.0, 7.0, 8.0};
  const Jet large = {2.0, -7.0, 9.0};
  const auto expect_truth = [](const Jet& jet, double value) {
    EXPECT_EQ(jet.v, value);
    EXPECT_EQ(jet.d, 0.0);
    EXPECT_EQ(jet.dd, 0.0);
  };
  expect_truth(Less(small, large), 1.0);
  expect_truth(Less(large, small), 0.0);
  expect_truth(LessEqual(small, small), 1.0);
  expect_truth(Greater(small, large), 0.0);
  expect_truth(GreaterEqual(large, small), 1.0);
  expect_truth(Equal(small, small), 1.0);
  expect_truth(Equal(small, large), 0.0);
  expect_truth(NotEqual(small, large), 1.0);
  expect_truth(And(small, Jet::Constant(0.0)), 0.0);
  expect_truth(And(small, large), 1.0);
  expect_truth(Or(Jet::Constant(0.0), large), 1.0);
  expect_truth(Or(Jet::Constant(0.0), Jet::Constant(0.0)), 0.0);
  expect_truth(Not(Jet::Constant(0.0)), 1.0);
  expect_truth(Not(small), 0.0);
}

}  // namespace
}  // namespace guk
