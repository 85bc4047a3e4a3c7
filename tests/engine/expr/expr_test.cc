// Time expressions (engine/expr.h): parsing, precedence, lets, jets through the compiled form
// and the paper's R(t) and h(t). The error texts are tested in expr_error_test.cc.

#include "engine/expr/expr.h"

#include <cmath>
#include <numbers>
#include <string>
#include <vector>

#include <gtest/gtest.h>

namespace guk {
namespace {

constexpr double kPi = std::numbers::pi;

double Value(std::string_view source, double t = 0.0) { return EvaluateExpression(source, t).v; }

// ---------------------------------------------------------------------------------------------
// Derivatives through the parser and the compiled program, against finite differences.

// Same reference as jet_test.cc: h = 1e-4, central differences of the value; relative
// tolerances 1e-6 for d/dt and 1e-4 for d²/dt², relative to max(1, |reference|).
constexpr double kStep = 1e-4;
constexpr double kFirstTolerance = 1e-6;
constexpr double kSecondTolerance = 1e-4;

void ExpectMatchesFiniteDifferences(const std::string& source, double t) {
  const Jet jet = EvaluateExpression(source, t);
  const double before = Value(source, t - kStep);
  const double after = Value(source, t + kStep);
  const double first = (after - before) / (2.0 * kStep);
  const double second = (after - 2.0 * jet.v + before) / (kStep * kStep);
  ASSERT_TRUE(std::isfinite(jet.v) && std::isfinite(jet.d) && std::isfinite(jet.dd))
      << source << " at t = " << t;
  EXPECT_NEAR(jet.d, first, kFirstTolerance * std::max(1.0, std::abs(first)))
      << source << " at t = " << t;
  EXPECT_NEAR(jet.dd, second, kSecondTolerance * std::max(1.0, std::abs(second)))
      << source << " at t = " << t;
}

// Inner functions of t with non-zero first and second derivatives; over t in [0.3, 2.7] they
// stay in the domains they are used with.
const std::string kMixed = "(0.3 + 0.4*t - 0.1*t^2)";      // 0.41 … 0.65
const std::string kUnit = "(0.2 + 0.1*t + 0.05*t^2)";      // 0.24 … 0.83
const std::string kPositive = "(0.5 + 0.3*t + 0.1*t^2)";   // 0.60 … 2.04
const std::string kNegative = "(-1.5 - 0.3*t + 0.1*t^2)";  // −1.71 … −1.58
const std::string kOscillating = "sin(2*t)";               // 0.56, 0.81, −0.77

TEST(ExprTest, EveryOperatorAndFunctionMatchesFiniteDifferences) {
  const std::vector<std::string> sources = {
      kMixed + " + " + kPositive,
      kMixed + " - " + kPositive,
      kMixed + " * " + kPositive,
      kMixed + " / " + kPositive,
      "-" + kMixed,
      "+" + kMixed,
      kPositive + " ^ " + kMixed,
      "2 ^ " + kMixed,
      kPositive + " ^ 2.5",
      kNegative + " ^ 3",
      kNegative + " ^ -2",
      "pow(" + kPositive + ", " + kMixed + ")",
      "sin(" + kPositive + ")",
      "cos(" + kPositive + ")",
      "tan(" + kMixed + ")",
      "asin(" + kUnit + ")",
      "acos(" + kUnit + ")",
      "atan(" + kNegative + ")",
      "atan2(" + kOscillating + ", " + kNegative + ")",
      "sinh(" + kNegative + ")",
      "cosh(" + kNegative + ")",
      "tanh(" + kMixed + ")",
      "exp(" + kPositive + ")",
      "log(" + kPositive + ")",
      "sqrt(" + kPositive + ")",
      "abs(" + kNegative + ")",
      "abs(" + kPositive + ")",
      "min(" + kMixed + ", " + kOscillating + ")",  // kMixed below t ≈ 1.5, kOscillating after
      "max(" + kMixed + ", " + kOscillating + ")",
      "min(" + kMixed + ", " + kOscillating + ", " + kPositive + ")",
      "max(" + kMixed + ", " + kOscillating + ", " + kPositive + ")",
      "e^t * pi",
  };
  for (const std::string& source : sources) {
    for (const double t : {0.3, 1.1, 2.7}) ExpectMatchesFiniteDifferences(source, t);
  }
}

TEST(ExprTest, ComparisonsAndLogicHaveZeroDerivatives) {
  for (const std::string source : {"t < 2", "t <= 2", "t > 2", "t >= 2", "t == 1", "t != 1",
                                   "t > 0 && t < 2", "t < 0 || t > 2", "!(t > 2)"}) {
    const Jet jet = EvaluateExpression(source, 1.0);
    EXPECT_EQ(jet.d, 0.0) << source;
    EXPECT_EQ(jet.dd, 0.0) << source;
  }
  EXPECT_EQ(Value("t < 2", 1), 1);
  EXPECT_EQ(Value("t <= 1", 1), 1);
  EXPECT_EQ(Value("t > 1", 1), 0);
  EXPECT_EQ(Value("t >= 1", 1), 1);
  EXPECT_EQ(Value("t == 1", 1), 1);
  EXPECT_EQ(Value("t != 1", 1), 0);
  EXPECT_EQ(Value("t > 0 && t < 2", 1), 1);
  EXPECT_EQ(Value("t > 0 && t < 2", 3), 0);
  EXPECT_EQ(Value("t < 0 || t > 2", 3), 1);
  EXPECT_EQ(Value("t < 0 || t > 2", 1), 0);
  EXPECT_EQ(Value("!(t > 2)", 1), 1);
  EXPECT_EQ(Value("!t", 0), 1);
}

TEST(ExprTest, PiecewiseTakesTheDerivativesOfTheSideItIsOn) {
  const std::string piecewise = "t <= 1 ? sin(3*t) : t^3 - t";
  for (const double t : {0.3, 0.9, 0.99}) {
    ExpectMatchesFiniteDifferences(piecewise, t);
    EXPECT_NEAR(EvaluateExpression(piecewise, t).dd, -9 * std::sin(3 * t), 1e-12);
  }
  for (const double t : {1.01, 1.5, 2.7}) {
    ExpectMatchesFiniteDifferences(piecewise, t);
    EXPECT_NEAR(EvaluateExpression(piecewise, t).d, 3 * t * t - 1, 1e-12);
  }
  // At the switch itself t <= 1 holds: the left side's jet.
  EXPECT_NEAR(EvaluateExpression(piecewise, 1.0).d, 3 * std::cos(3.0), 1e-12);
}

TEST(ExprTest, OnlyTheChosenBranchMatters) {
  // sqrt(-t) is NaN for t > 0 but is not the branch taken.
  const Jet jet = EvaluateExpression("t > 0 ? sqrt(t) : sqrt(-t)", 4.0);
  EXPECT_DOUBLE_EQ(jet.v, 2.0);
  EXPECT_DOUBLE_EQ(jet.d, 0.25);        // 1/(2√t)
  EXPECT_DOUBLE_EQ(jet.dd, -1.0 / 32);  // −1/(4 t^{3/2})
}

// ---------------------------------------------------------------------------------------------
// The paper's time-varying formation (Fig. 3): R(t) and h_1 = R sin(w t), against closed forms.

const std::string kPaperRadius =
    "t <= 300 ? 4 + 2*cos(2*pi*t/500) : 4 + 2*cos(6*pi/5) + 2*sin(pi*(t-300)/300)";

Jet PaperRadius(double t) {
  if (t <= 300) {
    const double k = 2 * kPi / 500;
    return {4 + 2 * std::cos(k * t), -2 * k * std::sin(k * t), -2 * k * k * std::cos(k * t)};
  }
  const double k = kPi / 300;
  const double phase = k * (t - 300);
  return {4 + 2 * std::cos(6 * kPi / 5) + 2 * std::sin(phase), 2 * k * std::cos(phase),
          -2 * k * k * std::sin(phase)};
}

void ExpectJetNear(const Jet& actual, const Jet& expected, double tolerance, double t) {
  EXPECT_NEAR(actual.v, expected.v, tolerance * std::max(1.0, std::abs(expected.v))) << t;
  EXPECT_NEAR(actual.d, expected.d, tolerance * std::max(1.0, std::abs(expected.d))) << t;
  EXPECT_NEAR(actual.dd, expected.dd, tolerance * std::max(1.0, std::abs(expected.dd))) << t;
}

TEST(ExprTest, PaperFormationMatchesClosedFormDerivatives) {
  const double w = 0.6;
  ExpressionSet set({{"w", w}}, {{"R", kPaperRadius, "/formation/let/R"}});
  const int radius = set.Add("R", "/test/R");
  const int h_x = set.Add("R*sin(w*t)", "/formation/h/0/0");
  const int h_y = set.Add("R*cos(w*t)", "/formation/h/0/1");
  const int h_theta = set.Add("w*t", "/formation/h/0/2");
  ASSERT_EQ(set.size(), 4);
  ExpressionSet::Scratch scratch;
  std::vector<Jet> out(4);
  for (const double t : {0.0, 10.0, 150.0, 299.9, 300.0, 300.1, 450.0, 470.0}) {
    set.Evaluate(t, out.data(), scratch);
    const Jet r = PaperRadius(t);
    const double s = std::sin(w * t);
    const double c = std::cos(w * t);
    // (R sin wt)' = R' sin + R w cos; (R sin wt)'' = R'' sin + 2 R' w cos − R w² sin.
    const Jet expected_x = {r.v * s, r.d * s + r.v * w * c,
                            r.dd * s + 2 * r.d * w * c - r.v * w * w * s};
    const Jet expected_y = {r.v * c, r.d * c - r.v * w * s,
                            r.dd * c - 2 * r.d * w * s - r.v * w * w * c};
    ExpectJetNear(out[radius], r, 1e-12, t);
    ExpectJetNear(out[h_x], expected_x, 1e-12, t);
    ExpectJetNear(out[h_y], expected_y, 1e-12, t);
    ExpectJetNear(out[h_theta], {w * t, w, 0}, 1e-15, t);
  }
}

TEST(ExprTest, PaperRadiusIsContinuousAtTheSwitch) {
  EXPECT_NEAR(Value(kPaperRadius, 300.0), Value(kPaperRadius, 300.0 + 1e-9), 1e-9);
}

// ---------------------------------------------------------------------------------------------
// Grammar facts.

TEST(ExprTest, PowerIsRightAssociativeAndBindsTighterThanUnaryMinus) {
  EXPECT_EQ(Value("-2^2"), -4);
  EXPECT_EQ(Value("2^3^2"), 512);
  EXPECT_EQ(Value("(2^3)^2"), 64);
  EXPECT_EQ(Value("2^-1"), 0.5);
  EXPECT_EQ(Value("-2^-2"), -0.25);
  EXPECT_EQ(Value("2*3^2"), 18);
  EXPECT_EQ(Value("(-2)^2"), 4);
  EXPECT_EQ(Value("(-2)^3"), -8);
  EXPECT_EQ(Value("-t^2", 3), -9);
  EXPECT_EQ(Value("pow(2, 10)"), 1024);
}

TEST(ExprTest, ArithmeticPrecedenceAndAssociativity) {
  EXPECT_EQ(Value("1+2*3"), 7);
  EXPECT_EQ(Value("(1+2)*3"), 9);
  EXPECT_EQ(Value("10-4-3"), 3);
  EXPECT_EQ(Value("64/4/2"), 8);
  EXPECT_EQ(Value("2*3/4"), 1.5);
  EXPECT_EQ(Value("-3*-2"), 6);
  EXPECT_EQ(Value("--3"), 3);
  EXPECT_EQ(Value("+-+3"), -3);
  EXPECT_EQ(Value("1 - -1"), 2);
}

TEST(ExprTest, ComparisonAndLogicPrecedence) {
  EXPECT_EQ(Value("1 + 1 == 2"), 1);
  EXPECT_EQ(Value("1 < 2 == 1"), 1);   // (1 < 2) == 1
  EXPECT_EQ(Value("3 > 2 > 1"), 0);    // (3 > 2) > 1
  EXPECT_EQ(Value("1 || 0 && 0"), 1);  // 1 || (0 && 0)
  EXPECT_EQ(Value("(1 || 0) && 0"), 0);
  EXPECT_EQ(Value("0 < 1 && 2 < 1"), 0);
  EXPECT_EQ(Value("!0 + 1"), 2);   // (!0) + 1
  EXPECT_EQ(Value("!1 == 0"), 1);  // (!1) == 0
  EXPECT_EQ(Value("!!5"), 1);
  EXPECT_EQ(Value("-1 && 1"), 1);  // any non-zero is true
}

TEST(ExprTest, TernaryNesting) {
  EXPECT_EQ(Value("0 ? 1 : 0 ? 2 : 3"), 3);  // 0 ? 1 : (0 ? 2 : 3)
  EXPECT_EQ(Value("0 ? 1 : 1 ? 2 : 3"), 2);
  EXPECT_EQ(Value("1 ? 0 ? 4 : 5 : 6"), 5);  // 1 ? (0 ? 4 : 5) : 6
  EXPECT_EQ(Value("1 ? 2 : 3 + 10"), 2);     // the else branch is 3 + 10
  EXPECT_EQ(Value("0 ? 2 : 3 + 10"), 13);
  EXPECT_EQ(Value("(1 ? 2 : 3) + 10"), 12);
  EXPECT_EQ(Value("2 < 3 ? 10 : 20"), 10);
  EXPECT_EQ(Value("1 || 0 ? 7 : 8"), 7);
  EXPECT_EQ(Value("t < 1 ? 1 : t < 2 ? 2 : 3", 0.5), 1);
  EXPECT_EQ(Value("t < 1 ? 1 : t < 2 ? 2 : 3", 1.5), 2);
  EXPECT_EQ(Value("t < 1 ? 1 : t < 2 ? 2 : 3", 2.5), 3);
}

TEST(ExprTest, NumbersNamesAndWhitespace) {
  EXPECT_EQ(Value("1e-3"), 0.001);
  EXPECT_EQ(Value(".5"), 0.5);
  EXPECT_EQ(Value("2."), 2);
  EXPECT_EQ(Value("1.5E+2"), 150);
  EXPECT_EQ(Value("2.5e1"), 25);
  EXPECT_EQ(Value("007"), 7);
  EXPECT_EQ(Value("pi"), kPi);
  EXPECT_EQ(Value("e"), std::numbers::e);
  EXPECT_EQ(Value("t", 42.5), 42.5);
  EXPECT_EQ(Value(" \t1 +\n2\r "), 3);
  EXPECT_EQ(Value("min(3, 1, 2)"), 1);
  EXPECT_EQ(Value("max(3, 1, 2)"), 3);
  EXPECT_EQ(Value("atan2(1, 0)"), kPi / 2);
  EXPECT_EQ(Value("abs(-2)"), 2);
  const Jet time = EvaluateExpression("t", 5.0);
  EXPECT_EQ(time.d, 1.0);
  EXPECT_EQ(time.dd, 0.0);
}

// ---------------------------------------------------------------------------------------------
// Params and lets.

TEST(ExprTest, LetsMayReferToEachOtherInAnyOrder) {
  // A uses B, B uses C, C uses the param w: given in the reverse of evaluation order.
  ExpressionSet set({{"w", 3.0}}, {{"A", "B * 2", "/formation/let/A"},
                                   {"B", "C + 1", "/formation/let/B"},
                                   {"C", "w * t", "/formation/let/C"}});
  EXPECT_EQ(set.Add("A", "/a"), 0);
  EXPECT_EQ(set.Add("B", "/b"), 1);
  EXPECT_EQ(set.Add("A + B + C", "/sum"), 2);
  ExpressionSet::Scratch scratch;
  Jet out[3];
  set.Evaluate(2.0, out, scratch);
  // C = 3t = 6, B = 7, A = 14; their rates 3, 3, 6.
  EXPECT_EQ(out[0].v, 14);
  EXPECT_EQ(out[0].d, 6);
  EXPECT_EQ(out[1].v, 7);
  EXPECT_EQ(out[2].v, 27);
  EXPECT_EQ(out[2].d, 12);
  EXPECT_EQ(out[2].dd, 0);
}

TEST(ExprTest, LetsCarryDerivativesIntoEveryExpression) {
  ExpressionSet set({}, {{"s", "sin(t)", "/formation/let/s"}, {"s2", "s*s", "/formation/let/s2"}});
  set.Add("s2", "/x");
  set.Add("1 - s2", "/y");
  ExpressionSet::Scratch scratch;
  Jet out[2];
  const double t = 0.7;
  set.Evaluate(t, out, scratch);
  // sin²t: derivative sin 2t, second 2 cos 2t.
  EXPECT_NEAR(out[0].v, std::sin(t) * std::sin(t), 1e-15);
  EXPECT_NEAR(out[0].d, std::sin(2 * t), 1e-15);
  EXPECT_NEAR(out[0].dd, 2 * std::cos(2 * t), 1e-15);
  EXPECT_NEAR(out[1].d, -std::sin(2 * t), 1e-15);
}

TEST(ExprTest, EvaluateAtSeveralTimesRecomputesLets) {
  ExpressionSet set({}, {{"R", "2*t", "/formation/let/R"}});
  set.Add("R + 1", "/x");
  ExpressionSet::Scratch scratch;
  Jet out;
  set.Evaluate(1.0, &out, scratch);
  EXPECT_EQ(out.v, 3);
  set.Evaluate(5.0, &out, scratch);
  EXPECT_EQ(out.v, 11);
}

TEST(ExprTest, EvaluateDoesNotReallocateTheScratch) {
  ExpressionSet set({{"w", 0.6}}, {{"R", kPaperRadius, "/formation/let/R"}});
  for (int i = 0; i < 10; ++i) set.Add("R*sin(w*t + " + std::to_string(i) + ")", "/h");
  ExpressionSet::Scratch scratch;
  set.PrepareScratch(scratch);
  const Jet* stack = scratch.stack.data();
  const Jet* lets = scratch.lets.data();
  const std::size_t stack_capacity = scratch.stack.capacity();
  std::vector<Jet> out(set.size());
  for (int step = 0; step < 100; ++step) set.Evaluate(step * 5.0, out.data(), scratch);
  EXPECT_EQ(scratch.stack.data(), stack);
  EXPECT_EQ(scratch.lets.data(), lets);
  EXPECT_EQ(scratch.stack.capacity(), stack_capacity);
}

TEST(ExprTest, AMovedSetStillEvaluates) {
  ExpressionSet original({{"k", 2.0}}, {});
  original.Add("k*t", "/x");
  ExpressionSet moved = std::move(original);
  ExpressionSet::Scratch scratch;
  Jet out;
  moved.Evaluate(3.0, &out, scratch);
  EXPECT_EQ(out.v, 6);
  EXPECT_EQ(out.d, 2);
}

}  // namespace
}  // namespace guk
