// The merged graph of a set's expressions computes, bit for bit, what running each postfix
// program alone computes (the interpreter, the independent route), while evaluating shared
// subexpressions once and folding constants. The one exception is sin and cos of u + c, which
// the graph takes by angle addition: within a stated tolerance of the interpreter, and closer
// than it to the sine of the exact sum (checked in long double).

#include "engine/expr/graph.h"

#include <bit>
#include <cmath>
#include <initializer_list>
#include <string>
#include <utility>
#include <vector>

#include <gtest/gtest.h>

#include "engine/expr/parser.h"

namespace guk::expr {
namespace {

bool SameBits(double a, double b) {
  return std::bit_cast<std::uint64_t>(a) == std::bit_cast<std::uint64_t>(b);
}

// Concatenation by append (GCC 12's -Wrestrict misfires on string + literal at -O3).
std::string Join(std::initializer_list<std::string> parts) {
  std::string out;
  for (const std::string& part : parts) out.append(part);
  return out;
}

struct Case {
  std::vector<std::string> lets;  // let i is named L<i>; each may use the earlier ones
  std::vector<std::string> expressions;
};

// tolerance 0: the same bits; else |graph − interpreter| ≤ tolerance·(1 + |interpreter|) for the
// value and both derivatives (a NaN fails either way).
bool Agree(double got, double want, double tolerance) {
  if (tolerance == 0) return SameBits(got, want);
  return std::abs(got - want) <= tolerance * (1 + std::abs(want));
}

void ExpectSameAsInterpreter(const Case& c, double tolerance = 0) {
  Scope scope{{"w", Binding{Binding::Kind::kParam, 0.6, 0}}};
  for (std::size_t i = 0; i < c.lets.size(); ++i) {
    scope.emplace(Join({"L", std::to_string(i)}),
                  Binding{Binding::Kind::kLet, 0.0, static_cast<int>(i)});
  }
  ExpressionGraph graph;
  std::vector<ExpressionGraph::Operand> let_operands(c.lets.size(), 0);
  std::vector<Program> lets, expressions;
  int max_stack = 1;
  for (std::size_t i = 0; i < c.lets.size(); ++i) {
    lets.push_back(Compile(c.lets[i], "/let", scope, {}).program);
    let_operands[i] = graph.Add(lets.back(), let_operands);
    max_stack = std::max(max_stack, lets.back().max_stack);
  }
  std::vector<ExpressionGraph::Operand> operands;
  for (const std::string& source : c.expressions) {
    expressions.push_back(Compile(source, "/h", scope, {}).program);
    operands.push_back(graph.Add(expressions.back(), let_operands));
    max_stack = std::max(max_stack, expressions.back().max_stack);
  }
  std::vector<Jet> values(static_cast<std::size_t>(graph.value_count()));
  std::vector<Jet> let_values(c.lets.size()), run_stack(static_cast<std::size_t>(max_stack));
  const std::vector<double> times = {0.0, 0.37, 1.0, 2.5, 299.9, 300.0, 310.0, -4.0};
  for (double t : times) {
    // A skipped branch leaves its nodes as they were: NaN here, so that reading one shows.
    const double nan = std::nan("");
    values.assign(values.size(), Jet{nan, nan, nan});
    graph.PrepareValues(values.data());
    graph.Evaluate(t, values.data());
    for (std::size_t i = 0; i < lets.size(); ++i) {
      let_values[i] = Run(lets[i], t, let_values.data(), run_stack.data());
    }
    for (std::size_t i = 0; i < expressions.size(); ++i) {
      const Jet want = Run(expressions[i], t, let_values.data(), run_stack.data());
      const Jet got = graph.Value(operands[i], values.data());
      EXPECT_TRUE(Agree(got.v, want.v, tolerance) && Agree(got.d, want.d, tolerance) &&
                  Agree(got.dd, want.dd, tolerance))
          << c.expressions[i] << " at t = " << t << ": got (" << got.v << ", " << got.d << ", "
          << got.dd << "), want (" << want.v << ", " << want.d << ", " << want.dd << ")";
    }
  }

  // Several times in one pass: each lane has the bits of the graph at its time alone, for all
  // six lanes and for three, with lanes on both sides of t <= 300 (both branches run) and all
  // on one side (the other is skipped).
  std::vector<JetLanes> lanes(static_cast<std::size_t>(graph.value_count()));
  for (const auto& [first, count] : {std::pair{0, 6}, std::pair{5, 3}, std::pair{0, 4}}) {
    const double nan = std::nan("");
    for (JetLanes& lane_values : lanes) {
      for (int l = 0; l < JetLanes::kCount; ++l) lane_values.Set(l, Jet{nan, nan, nan});
    }
    graph.PrepareValues(lanes.data());
    graph.Evaluate(&times[first], count, lanes.data());
    for (int l = 0; l < count; ++l) {
      const double t = times[first + l];
      graph.PrepareValues(values.data());
      graph.Evaluate(t, values.data());
      for (std::size_t i = 0; i < operands.size(); ++i) {
        const Jet want = graph.Value(operands[i], values.data());
        const Jet got = graph.Value(operands[i], lanes.data(), l);
        EXPECT_TRUE(SameBits(got.v, want.v) && SameBits(got.d, want.d) && SameBits(got.dd, want.dd))
            << c.expressions[i] << " at t = " << t << " in lane " << l << " of " << count
            << ": got (" << got.v << ", " << got.d << ", " << got.dd << "), want (" << want.v
            << ", " << want.d << ", " << want.dd << ")";
      }
    }
  }
}

TEST(ExpressionGraphTest, TheFig3FormationIsTheInterpreters) {
  // The phases are angle additions on the pair of w*t: they differ from the interpreter's sin
  // of the rounded sum by the rounding of w*t + pi/2 (half an ulp of 186 is 1.4e-14, times R
  // and w in the derivatives); the rest, R and the angles, bit for bit.
  Case fig3{{"t <= 300 ? 4 + 2*cos(2*pi*t/500) : 4 + 2*cos(6*pi/5) + 2*sin(pi*(t-300)/300)"}, {}};
  Case angles = fig3;
  for (const std::string phase : {"", " + pi/2", " + pi", " + 3*pi/2"}) {
    fig3.expressions.push_back(Join({"L0*sin(w*t", phase, ")"}));
    fig3.expressions.push_back(Join({"L0*cos(w*t", phase, ")"}));
    angles.expressions.push_back(Join({"w*t", phase}));
  }
  angles.expressions.push_back("L0");
  ExpectSameAsInterpreter(fig3, 1e-13);
  ExpectSameAsInterpreter(angles);
}

TEST(ExpressionGraphTest, AChainOfShiftsIsBuiltInLinearTime) {
  // sin(w*t + 1 - 2 + 3 - …) and its cos over 300 constants: every level is a shift of the one
  // below, so the graph makes each level's sin/cos pair once, 2 nodes a level. Interning the
  // pair below first, per level and per function, made 2³⁰⁰ calls (a fuzzed input hung). The
  // values are 300 angle additions deep: within 1e-12 of the interpreter's sin of the sum.
  std::string sum = "w*t";
  for (int k = 1; k <= 300; ++k) sum += (k % 2 ? " + " : " - ") + std::to_string(k);
  const Case chain{{}, {Join({"sin(", sum, ")"}), Join({"cos(", sum, ")"})}};
  ExpectSameAsInterpreter(chain, 1e-12);
  Scope scope{{"w", Binding{Binding::Kind::kParam, 0.6, 0}}};
  ExpressionGraph graph;
  for (const std::string& source : chain.expressions) {
    graph.Add(Compile(source, "/h", scope, {}).program, {});
  }
  EXPECT_LE(graph.node_count(), 3 * 300 + 8);
}

TEST(ExpressionGraphTest, AShiftedSineIsTheSineOfTheExactSum) {
  // sin(u + c) by angle addition against sinl of the exact sum of the doubles u and c: within
  // a few ulps of 1, where the interpreter's sin(fl(u + c)) is off by up to half an ulp of u.
  // Sums written c + u and u − c are shifts too; the derivatives follow the chain rule.
  Scope scope{{"w", Binding{Binding::Kind::kParam, 0.6, 0}}};
  struct Shift {
    std::string source;
    bool cosine;
    double c;  // the constant added to u = w*t
  };
  const double pi = 3.141592653589793;
  const std::vector<Shift> shifts = {{"sin(w*t + pi/2)", false, pi / 2},
                                     {"cos(w*t + 3*pi/2)", true, 3 * pi / 2},
                                     {"sin(2.5 + w*t)", false, 2.5},
                                     {"cos(w*t - 1)", true, -1.0}};
  ExpressionGraph graph;
  std::vector<ExpressionGraph::Operand> operands;
  for (const Shift& shift : shifts) {
    operands.push_back(graph.Add(Compile(shift.source, "/h", scope, {}).program, {}));
  }
  std::vector<Jet> values(static_cast<std::size_t>(graph.value_count()));
  graph.PrepareValues(values.data());
  for (double t : {0.0, 1.0, 123.4, 310.0, 4700.0}) {
    graph.Evaluate(t, values.data());
    const long double u = static_cast<long double>(0.6 * t);
    for (std::size_t i = 0; i < shifts.size(); ++i) {
      const long double sum = u + static_cast<long double>(shifts[i].c);
      const long double f = shifts[i].cosine ? std::cos(sum) : std::sin(sum);
      const long double f1 = shifts[i].cosine ? -std::sin(sum) : std::cos(sum);
      const Jet got = graph.Value(operands[i], values.data());
      EXPECT_NEAR(got.v, static_cast<double>(f), 1e-15) << shifts[i].source << " at t = " << t;
      EXPECT_NEAR(got.d, static_cast<double>(0.6L * f1), 1e-15) << shifts[i].source;
      EXPECT_NEAR(got.dd, static_cast<double>(-0.36L * f), 1e-15) << shifts[i].source;
    }
  }
}

TEST(ExpressionGraphTest, ShiftedSinesInsideBranchesReadOnlyComputedNodes) {
  // A shift made in a branch uses the pair of u, which may be made there too or shared with
  // the rest of the graph; a skipped branch's nodes are NaN, so reading one shows.
  ExpectSameAsInterpreter(
      {{"t < 1 ? sin(t + 1) : cos(t - 2)"},
       {"L0", "sin(t)", "t > 2 ? cos(t + 0.5) : 0", "t > 0.2 ? sin(w*t + pi) : sin(w*t)",
        "t > 0 ? (t > 1 ? sin(3*t + 1) : 1) : cos(3*t + 1)"}},
      1e-13);
}

TEST(ExpressionGraphTest, SharingFoldingPairsAndTernariesAgreeWithTheInterpreter) {
  ExpectSameAsInterpreter(
      {{"2*pi", "L0*t", "t > 1 ? L1 : -L1", "cos(L1) + sin(L1)"},
       {"cos(t) * sin(t)",  // cos first, then sin of the same argument
        "sin(t) - cos(t)", "sin(2*t) + sin(2*t)", "sqrt(-1) + t", "L0 + L3", "L2 ^ 2", "-2^2 + t",
        "t < 2 && t > 0 ? t^3 : exp(-t)", "atan2(sin(w*t), cos(w*t))", "min(t, 1, L1) + max(L0, t)",
        "abs(t - 1) + log(1 + t*t) + tanh(t) + pow(t*t + 1, 0.5)", "3", "pi", "L0", "w", "!t",
        "tan(t/3) + asin(0.1*sin(t)) + acos(0.5)"}});
}

TEST(ExpressionGraphTest, TernariesAsSelectNodesAreTheInterpretersBitForBit) {
  // Both branches are computed and one is picked: a NaN or an Inf in the branch not taken must
  // not reach the value, nested and embedded ternaries must pick as the jumps would, and a
  // branch's nodes may be shared with the rest of the graph.
  ExpectSameAsInterpreter(
      {{"t <= 1 ? 2*cos(t) : 3*sin(t)", "t < 0 ? sqrt(t) : log(t)"},
       {"1 + (t < 1 ? sqrt(-1) : t)", "t > 2 ? (t > 300 ? t^2 : -t) : (t > 0.5 ? 1/t : 1/0)",
        "2*cos(t) + L0", "(t < 1 ? t : 2*t) * (t < 2 ? 3 : 4*t)", "1 > 0 ? t : log(-1)",
        "0 ? t : 5", "L1 + (L0 > 0 ? L0 : -L0)", "t == 300 ? 1 : 0", "w > 0.5 ? w*t : t"}});
}

TEST(ExpressionGraphTest, ABranchIsSkippedOnlyWhereNothingElseUsesItsNodes) {
  // Branch nodes shared afterwards (by a later expression, the other branch, an enclosing
  // ternary's other branch, or as the partner of a sin/cos pair) must be computed whichever
  // branch is picked; a branch used by its select alone may be skipped.
  ExpectSameAsInterpreter(
      {{"t < 1 ? sin(3*t) : cos(5*t)", "t < 2 ? (t < 0.5 ? exp(t) : sqrt(t)) : log(t + 1)"},
       {"sin(3*t) + L0", "cos(5*t) * 2", "sqrt(t) + L1", "t > 1 ? cos(7*t) : sin(7*t)",
        "t > 1 ? 1 : 2*t", "2*t", "t > 0.3 ? (t > 2 ? t^2 : t^3) : t^3 + 1",
        "t < 300 ? 0 : exp(t/100)", "cos(w*t) + (t < 1 ? sin(w*t) : 0)",
        "t > 0 ? (t > 1 ? tan(t/9) : atan(t)) : (t < -1 ? tan(t/9) : 1)"}});
}

TEST(ExpressionGraphTest, SharedSubexpressionsAreOneNode) {
  Scope scope{{"w", Binding{Binding::Kind::kParam, 0.6, 0}}};
  ExpressionGraph graph;
  for (int i = 0; i < 100; ++i) {
    const std::string phase = Join({std::to_string(i), "*2*pi/100"});
    for (const std::string f : {"5*sin(w*t + ", "5*cos(w*t + ", "(w*t + "}) {
      graph.Add(Compile(Join({f, phase, ")"}), "/h", scope, {}).program, {});
    }
  }
  // t, w*t and its sin/cos pair once; per robot one sum, its sin and cos (angle additions on
  // that pair) and two products; the phases are folded constants, not nodes.
  EXPECT_EQ(graph.node_count(), 4 + 100 * 5);
}

}  // namespace
}  // namespace guk::expr
