#include "engine/formation_reference.h"

#include <bit>
#include <cstdint>
#include <string>
#include <vector>

#include <gtest/gtest.h>

#include "engine/scenario/generators.h"
#include "tests/engine/scenario/scenario_test_util.h"

namespace guk {
namespace {

using scenario_test::json;
using scenario_test::Minimal;
using scenario_test::ParseValid;

// n followers in a chain with the given formation generator, a `let` that depends on t through
// a ternary and a leader path, so that the generator's expressions are not all constants.
json Generated(int n, json generator) {
  json doc = Minimal();
  doc["robots"]["initial"] = {{"generator", {{"kind", "line"}, {"followers", n}}}};
  doc["topology"] = {{"generator", {{"kind", "chain"}}}};
  doc["formation"]["params"] = {{"w", 0.6}};
  doc["formation"]["let"] = {{"R", "t <= 2 ? 4 + 2*cos(2*pi*t/5) : 3 + sin(t)"}};
  doc["formation"]["h"] = {{"generator", std::move(generator)}};
  doc["leader"] = {{"mode", "reference"}, {"q", {"0.1*t", "3*sin(2*pi*t/300)", "0"}}};
  return doc;
}

struct Evaluated {
  std::vector<double> h, h_dot, h_ddot;
  Jet leader[3];
};

Evaluated EvaluateAt(const References& references, double t) {
  Evaluated out;
  const auto size = 3 * static_cast<std::size_t>(references.followers());
  out.h.assign(size, 0);
  out.h_dot.assign(size, 0);
  out.h_ddot.assign(size, 0);
  References::Scratch scratch;
  references.Evaluate(t, scratch, out.h.data(), out.h_dot.data(), out.h_ddot.data(), out.leader);
  return out;
}

std::uint64_t Bits(double x) { return std::bit_cast<std::uint64_t>(x); }

// The closed form of a generated formation gives the very bits (signs of zero included) that
// compiling and running the expanded text gives: the engine's h is the h the v1 form writes.
void ExpectSameBitsAsText(const json& generator, int n) {
  SCOPED_TRACE(generator.dump());
  const Scenario generated = ParseValid(Generated(n, generator));
  ASSERT_TRUE(generated.formation.generator);
  Scenario text = generated;
  text.formation.h = detail::FormationGeneratorText(*generated.formation.generator);
  text.formation.generator.reset();
  const References native(generated), compiled(text);
  for (double t : {0.0, 0.37, 1.5, 2.0, 7.25, 123.456}) {
    const Evaluated a = EvaluateAt(native, t), b = EvaluateAt(compiled, t);
    for (std::size_t k = 0; k < a.h.size(); ++k) {
      const std::string where = "t = " + std::to_string(t) + ", follower " +
                                std::to_string(k / 3 + 1) + ", entry " + std::to_string(k % 3) +
                                ": " + text.formation.h[k / 3][k % 3];
      EXPECT_EQ(Bits(a.h[k]), Bits(b.h[k])) << where << " " << a.h[k] << " vs " << b.h[k];
      EXPECT_EQ(Bits(a.h_dot[k]), Bits(b.h_dot[k])) << where;
      EXPECT_EQ(Bits(a.h_ddot[k]), Bits(b.h_ddot[k])) << where;
    }
    for (int k = 0; k < 3; ++k) {
      EXPECT_EQ(Bits(a.leader[k].v), Bits(b.leader[k].v));
      EXPECT_EQ(Bits(a.leader[k].d), Bits(b.leader[k].d));
      EXPECT_EQ(Bits(a.leader[k].dd), Bits(b.leader[k].dd));
    }
  }
}

TEST(References, GeneratedCircleHasTheBitsOfItsText) {
  ExpectSameBitsAsText({{"kind", "circle"}, {"radius", 50}, {"angular_velocity", "w"}}, 7);
  ExpectSameBitsAsText(
      {{"kind", "circle"}, {"radius", "R"}, {"angular_velocity", "w/2"}, {"phase", "-1"}}, 5);
  ExpectSameBitsAsText({{"kind", "circle"}, {"radius", "1 + w"}}, 3);
  ExpectSameBitsAsText({{"kind", "circle"}, {"radius", "2 + sin(t)"}, {"phase", "0.3*t"}}, 12);
  ExpectSameBitsAsText({{"kind", "circle"}, {"radius", 4}, {"angular_velocity", 0}}, 1);
  ExpectSameBitsAsText({{"kind", "circle"}, {"radius", "R"}, {"angular_velocity", "w"}}, 64);
}

TEST(References, AnnouncedTimesHaveTheBitsOfEachTimeAlone) {
  // Expect's lanes against a fresh scratch per time, for a closed form and for the text: the
  // times straddle R's t <= 2, are asked for out of order, and one not announced comes between.
  const Scenario generated = ParseValid(Generated(
      5, {{"kind", "circle"}, {"radius", "R"}, {"angular_velocity", "w"}, {"phase", "0.1*t"}}));
  Scenario text = generated;
  text.formation.h = detail::FormationGeneratorText(*generated.formation.generator);
  text.formation.generator.reset();
  const double announced[] = {1.9, 1.95, 2.0, 2.05, 2.5};
  for (const Scenario* scenario : {&generated, static_cast<const Scenario*>(&text)}) {
    const References references(*scenario);
    References::Scratch scratch;
    references.PrepareScratch(scratch);
    references.Expect(announced, 5, scratch);
    for (const double t : {2.05, 1.9, 0.5, 2.5, 2.0, 1.95}) {
      Evaluated got = EvaluateAt(references, 0.0);  // sized; overwritten below
      references.Evaluate(t, scratch, got.h.data(), got.h_dot.data(), got.h_ddot.data(),
                          got.leader);
      const Evaluated want = EvaluateAt(references, t);
      for (std::size_t k = 0; k < got.h.size(); ++k) {
        EXPECT_EQ(Bits(got.h[k]), Bits(want.h[k])) << "t = " << t << ", entry " << k;
        EXPECT_EQ(Bits(got.h_dot[k]), Bits(want.h_dot[k])) << "t = " << t << ", entry " << k;
        EXPECT_EQ(Bits(got.h_ddot[k]), Bits(want.h_ddot[k])) << "t = " << t << ", entry " << k;
      }
      for (int k = 0; k < 3; ++k) {
        EXPECT_EQ(Bits(got.leader[k].v), Bits(want.leader[k].v)) << "t = " << t;
        EXPECT_EQ(Bits(got.leader[k].d), Bits(want.leader[k].d)) << "t = " << t;
        EXPECT_EQ(Bits(got.leader[k].dd), Bits(want.leader[k].dd)) << "t = " << t;
      }
    }
    EXPECT_EQ(scratch.read_from_lanes, 5);
    EXPECT_EQ(scratch.computed_alone, 1);  // t = 0.5
  }
}

TEST(References, GeneratedLineAndGridHaveTheBitsOfTheirText) {
  ExpectSameBitsAsText({{"kind", "line"}, {"spacing", "w"}, {"theta", "0.5"}}, 4);
  ExpectSameBitsAsText({{"kind", "line"}, {"direction", {0, 1}}, {"spacing", 2}}, 4);
  ExpectSameBitsAsText({{"kind", "line"}, {"direction", {1, 1}}, {"spacing", "2.5"}}, 6);
  ExpectSameBitsAsText({{"kind", "line"}, {"direction", {-3, 1}}, {"spacing", "1.5*cos(t)"}}, 5);
  ExpectSameBitsAsText({{"kind", "grid"}, {"spacing", "2*w"}, {"columns", 2}}, 5);
  ExpectSameBitsAsText({{"kind", "grid"}}, 7);
  ExpectSameBitsAsText({{"kind", "grid"}, {"spacing", "0.5"}, {"theta", "0.1*t"}}, 9);
  ExpectSameBitsAsText({{"kind", "grid"}, {"spacing", "-R"}, {"columns", 3}}, 10);
}

TEST(References, TheFiguresOfTheClosedFormAreTheCircle) {
  // h_i = (R sin φ_i, R cos φ_i, φ_i), φ_i = ω t + 2π(i−1)/n, with ḣ and ḧ of a constant R.
  const Scenario s =
      ParseValid(Generated(4, {{"kind", "circle"}, {"radius", 3}, {"angular_velocity", "w"}}));
  const References references(s);
  const double t = 1.25, w = 0.6;
  const Evaluated e = EvaluateAt(references, t);
  for (int i = 1; i <= 4; ++i) {
    const double phi = w * t + 2 * std::numbers::pi * (i - 1) / 4;
    const int k = 3 * (i - 1);
    EXPECT_NEAR(e.h[k], 3 * std::sin(phi), 1e-12);
    EXPECT_NEAR(e.h[k + 1], 3 * std::cos(phi), 1e-12);
    EXPECT_NEAR(e.h[k + 2], phi, 1e-12);
    EXPECT_NEAR(e.h_dot[k], 3 * w * std::cos(phi), 1e-12);
    EXPECT_NEAR(e.h_ddot[k + 1], -3 * w * w * std::cos(phi), 1e-12);
    EXPECT_EQ(e.h_dot[k + 2], w);
    EXPECT_EQ(e.h_ddot[k + 2], 0.0);
  }
}

TEST(References, AGeneratedFormationIsKeptAsWrittenAndExpandsOnRequest) {
  const Scenario s = ParseValid(Generated(3, {{"kind", "circle"}, {"radius", "R"}}));
  EXPECT_TRUE(s.formation.h.empty());
  const json expanded = ScenarioToJson(s);
  EXPECT_EQ(expanded["formation"]["h"][1][0], "R*sin(2*pi/3)");
  EXPECT_EQ(ParseValid(expanded), s);  // the same scenario, written out
}

TEST(References, ExpressionErrorsPointAtTheGeneratorField) {
  Scenario s = ParseValid(Generated(3, {{"kind", "line"}, {"spacing", "w"}}));
  s.formation.generator->spacing = "w +";
  try {
    References references(s);
    FAIL() << "expected an ExprError";
  } catch (const ExprError& e) {
    EXPECT_EQ(e.path(), "/formation/h/generator/spacing");
  }
}

}  // namespace
}  // namespace guk
