// Errors of time expressions (engine/expr.h): the path, the column and the message are part of
// the interface, so every text is checked exactly.

#include "engine/expr/expr.h"

#include <string>
#include <vector>

#include <gtest/gtest.h>

namespace guk {
namespace {

const std::string kPath = "/formation/h/1/0";

double Value(std::string_view source, double t = 0.0) { return EvaluateExpression(source, t).v; }

ExprError ErrorOf(std::string_view source, std::vector<NamedValue> params = {},
                  std::vector<NamedSource> lets = {}, ExprLimits limits = {}) {
  try {
    ExpressionSet set(std::move(params), std::move(lets), limits);
    set.Add(source, kPath);
  } catch (const ExprError& error) {
    return error;
  }
  ADD_FAILURE() << "no error for: " << source;
  return ExprError("", 0, "");
}

void ExpectError(const ExprError& error, const std::string& path, int column,
                 const std::string& message) {
  const std::string located = "col " + std::to_string(column) + ": " + message;
  EXPECT_EQ(error.path(), path);
  EXPECT_EQ(error.column(), column);
  EXPECT_EQ(error.message(), located);
  EXPECT_EQ(std::string(error.what()), path + " " + located);
}

struct ErrorCase {
  std::string source;
  int column;
  std::string message;
};

TEST(ExprErrorTest, SyntaxErrorsSayWhatWasFoundAndWhatWasExpected) {
  const std::string functions =
      "sin cos tan asin acos atan atan2 hypot sinh cosh tanh exp log sqrt abs min max pow";
  const std::string malformed = "', expected a decimal number such as 12, 0.5, .5, 2. or 1.5e-3";
  const std::vector<ErrorCase> cases = {
      {"2*t + q", 7, "unknown name 'q'"},
      {"1 + foo(t)", 5, "unknown function 'foo', expected one of: " + functions},
      {"t(2)", 1, "'t' is not a function, expected an operator such as '*' before '('"},
      {"sin(t, 2)", 1, "sin takes 1 argument, got 2"},
      {"cos()", 1, "cos takes 1 argument, got 0"},
      {"atan2(t)", 1, "atan2 takes 2 arguments, got 1"},
      {"2*pow(t, 2, 3)", 3, "pow takes 2 arguments, got 3"},
      {"min(t)", 1, "min takes at least 2 arguments, got 1"},
      {"max()", 1, "max takes at least 2 arguments, got 0"},
      {"t $ 2", 3, "unexpected character '$'"},
      {"t = 2", 3, "unexpected character '=', expected '=='"},
      {"t & 1", 3, "unexpected character '&', expected '&&'"},
      {"t | 1", 3, "unexpected character '|', expected '||'"},
      {"t \xC3\xA9", 3, "unexpected character '\xC3\xA9'"},
      {"t\x01", 2, "unexpected control character U+0001"},
      {"\xFFt", 1, "unexpected byte 0xFF, not UTF-8 text"},
      {"1 +", 4, "unexpected end of the expression, expected a number, a name or '('"},
      {"-", 2, "unexpected end of the expression, expected a number, a name or '('"},
      {"2 * )", 5, "unexpected ')', expected a number, a name or '('"},
      {"(1 + t", 7, "unexpected end of the expression, expected ')' to close the '(' at col 1"},
      {"(1 2)", 4, "unexpected number '2', expected ')' to close the '(' at col 1"},
      {"sin(t", 6,
       "unexpected end of the expression, expected ',' or ')' in the call of sin at col 1"},
      {"1 2", 3, "unexpected number '2', expected an operator or the end of the expression"},
      {"t)", 2, "unexpected ')', expected an operator or the end of the expression"},
      {"t t", 3, "unexpected name 't', expected an operator or the end of the expression"},
      {"t > 1 ? 2", 10, "unexpected end of the expression, expected ':' for the '?' at col 7"},
      {"sin + 1", 5, "unexpected '+', expected '(' after the function 'sin'"},
      {"2*cos", 6, "unexpected end of the expression, expected '(' after the function 'cos'"},
      {"", 1, "empty expression"},
      {" \t ", 1, "empty expression"},
      {"1e", 1, "malformed number '1e" + malformed},
      {"3*1e+", 3, "malformed number '1e+" + malformed},
      {"t*2pi", 3, "malformed number '2pi" + malformed},
      {"1.2.3", 1, "malformed number '1.2.3" + malformed},
      {"t + .", 5, "malformed number '." + malformed},
      {"1e999", 1, "number '1e999' is out of the range of a double (about 2.2e-308 to 1.8e308)"},
  };
  for (const ErrorCase& c : cases) {
    SCOPED_TRACE("source: " + c.source);
    ExpectError(ErrorOf(c.source), kPath, c.column, c.message);
  }
}

TEST(ExprErrorTest, ParamsThatAreNotFunctions) {
  ExpectError(ErrorOf("w(t + 1)", {{"w", 1.0}}), kPath, 1,
              "'w' is not a function, expected an operator such as '*' before '('");
}

TEST(ExprErrorTest, StandaloneExpressionsHaveNoPath) {
  try {
    EvaluateExpression("2*t + q", 0.0);
    FAIL() << "no error";
  } catch (const ExprError& error) {
    EXPECT_EQ(error.path(), "");
    EXPECT_EQ(std::string(error.what()), "col 7: unknown name 'q'");
  }
}

TEST(ExprErrorTest, LengthLimit) {
  const std::string too_long = std::string(4999, ' ') + "t";
  ExpectError(ErrorOf(too_long), kPath, 4097, "expression is 5000 characters, the limit is 4096");
  EXPECT_EQ(Value(std::string(4095, ' ') + "t", 2.0), 2.0);  // exactly 4096 is fine
  // Characters, not bytes: 'é' is two bytes and one character (and one column).
  std::string accents;
  for (int i = 0; i < 4097; ++i) accents += "\xC3\xA9";
  ExpectError(ErrorOf(accents), kPath, 4097, "expression is 4097 characters, the limit is 4096");
  ExpectError(ErrorOf(accents.substr(0, 2 * 4096)), kPath, 1, "unexpected character '\xC3\xA9'");
  ExprLimits limits;
  limits.max_length = 10;
  ExpectError(ErrorOf("1+2+3+4+5+6", {}, {}, limits), kPath, 11,
              "expression is 11 characters, the limit is 10");
}

TEST(ExprErrorTest, NestingLimitIsACleanErrorEvenForHugeInputs) {
  const std::string message = "nesting deeper than the limit of 64 levels";
  ExprLimits roomy;
  roomy.max_length = 1'000'000;
  const std::string parentheses = std::string(100000, '(') + "t" + std::string(100000, ')');
  ExpectError(ErrorOf(parentheses, {}, {}, roomy), kPath, 65, message);
  ExpectError(ErrorOf(std::string(100000, '-') + "t", {}, {}, roomy), kPath, 65, message);
  ExpectError(ErrorOf(std::string(100000, '!') + "t", {}, {}, roomy), kPath, 65, message);
  std::string calls;
  for (int i = 0; i < 20000; ++i) calls += "sin(";
  ExpectError(ErrorOf(calls + "t" + std::string(20000, ')'), {}, {}, roomy), kPath, 260,
              message);  // the 65th '('
  std::string powers = "t";
  for (int i = 0; i < 30000; ++i) powers += "^t";
  ExpectError(ErrorOf(powers, {}, {}, roomy), kPath, 130, message);  // the 65th '^'
  std::string ternaries;
  for (int i = 0; i < 30000; ++i) ternaries += "t?t:";
  ExpectError(ErrorOf(ternaries + "t", {}, {}, roomy), kPath, 258, message);  // the 65th '?'
  // With the default limits the length check comes first.
  ExpectError(ErrorOf(parentheses), kPath, 4097,
              "expression is 200001 characters, the limit is 4096");
}

TEST(ExprErrorTest, NestingUpToTheLimitIsFine) {
  EXPECT_EQ(Value(std::string(64, '(') + "t" + std::string(64, ')'), 3.0), 3.0);
  EXPECT_EQ(Value(std::string(64, '-') + "t", 3.0), 3.0);
  ExpectError(ErrorOf(std::string(65, '(') + "t" + std::string(65, ')')), kPath, 65,
              "nesting deeper than the limit of 64 levels");
  ExprLimits shallow;
  shallow.max_depth = 2;
  ExpectError(ErrorOf("sin(((t)))", {}, {}, shallow), kPath, 6,
              "nesting deeper than the limit of 2 levels");
}

TEST(ExprErrorTest, ErrorsInsideALetCarryTheLetsPath) {
  ExpectError(ErrorOf("R", {}, {{"R", "4 + q", "/formation/let/R"}}), "/formation/let/R", 5,
              "unknown name 'q'");
}

TEST(ExprErrorTest, CyclesNameTheLetsInvolved) {
  ExpectError(ErrorOf("a", {},
                      {{"a", "1 + b", "/formation/let/a"},
                       {"b", "2 * c", "/formation/let/b"},
                       {"c", "a - t", "/formation/let/c"}}),
              "/formation/let/a", 5, "let 'a' is part of a cycle: a -> b -> c -> a");
  ExpectError(ErrorOf("x", {}, {{"x", "x + 1", "/formation/let/x"}}), "/formation/let/x", 1,
              "let 'x' is part of a cycle: x -> x");
  // The cycle need not contain the let the search started from.
  ExpectError(ErrorOf("t", {},
                      {{"u", "v", "/formation/let/u"},
                       {"v", "t + w", "/formation/let/v"},
                       {"w", "2*v", "/formation/let/w"}}),
              "/formation/let/v", 5, "let 'v' is part of a cycle: v -> w -> v");
}

TEST(ExprErrorTest, NamesMayNotShadowAnything) {
  const auto expect_name_error = [](const ExprError& error, const std::string& path,
                                    const std::string& message) {
    EXPECT_EQ(error.path(), path);
    EXPECT_EQ(error.column(), 0);
    EXPECT_EQ(error.message(), message);
    EXPECT_EQ(std::string(error.what()), path + ": " + message);
  };
  expect_name_error(ErrorOf("t", {{"sin", 1.0, "/formation/params/sin"}}), "/formation/params/sin",
                    "param 'sin' shadows the function sin");
  expect_name_error(ErrorOf("t", {}, {{"pi", "3", "/formation/let/pi"}}), "/formation/let/pi",
                    "let 'pi' shadows the constant pi");
  expect_name_error(ErrorOf("t", {{"e", 1.0, "/formation/params/e"}}), "/formation/params/e",
                    "param 'e' shadows the constant e");
  expect_name_error(ErrorOf("t", {}, {{"t", "3", "/formation/let/t"}}), "/formation/let/t",
                    "let 't' shadows the time t");
  expect_name_error(ErrorOf("t", {{"w", 1.0}}, {{"w", "3", "/formation/let/w"}}),
                    "/formation/let/w", "let 'w' has the same name as a param");
  expect_name_error(ErrorOf("t", {}, {{"R", "1", "/formation/let/R"}, {"R", "2", "/x"}}), "/x",
                    "let 'R' has the same name as another let");
  expect_name_error(ErrorOf("t", {{"2x", 1.0, "/formation/params/2x"}}), "/formation/params/2x",
                    "param '2x' is not a valid name, expected a letter or '_' followed by "
                    "letters, digits or '_'");
}

}  // namespace
}  // namespace guk
