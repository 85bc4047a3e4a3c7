// Reading JSON text (engine/scenario/json_text.h): an error says what kind it is by its code,
// and where it is by line and column.

#include "engine/scenario/json_text.h"

#include <string>

#include <gtest/gtest.h>

namespace guk {
namespace {

const JsonTextError& ErrorOf(const std::variant<nlohmann::json, JsonTextError>& parsed) {
  static const JsonTextError none{{"", "parsed"}, JsonTextErrorCode::kInvalid};
  const auto* error = std::get_if<JsonTextError>(&parsed);
  return error ? *error : none;
}

TEST(JsonTextTest, NestingPastTheLimitIsTooDeepAtTheBracketThatPassesIt) {
  const auto parsed = ParseJsonText(std::string(3, '[') + std::string(3, ']'), 2);
  ASSERT_TRUE(std::holds_alternative<JsonTextError>(parsed));
  EXPECT_EQ(ErrorOf(parsed).code, JsonTextErrorCode::kTooDeep);
  EXPECT_EQ(ErrorOf(parsed).path, "");
  EXPECT_EQ(ErrorOf(parsed).message, "JSON nesting deeper than 2 levels at line 1, column 3");
  EXPECT_TRUE(std::holds_alternative<nlohmann::json>(ParseJsonText("[[]]", 2)));
}

TEST(JsonTextTest, TextThatIsNotJsonIsInvalidWithItsLineAndColumn) {
  const auto parsed = ParseJsonText("{\n  \"a\": 1,,\n}");
  ASSERT_TRUE(std::holds_alternative<JsonTextError>(parsed));
  EXPECT_EQ(ErrorOf(parsed).code, JsonTextErrorCode::kInvalid);
  EXPECT_EQ(ErrorOf(parsed).message.rfind("invalid JSON at line 2, column ", 0), 0u)
      << ErrorOf(parsed).message;
}

// The code, not the message, says what kind of error it is: broken JSON whose own text quotes
// the too-deep message is still invalid.
TEST(JsonTextTest, BrokenJsonQuotingTheTooDeepMessageIsInvalidNotTooDeep) {
  const auto parsed = ParseJsonText("[\"JSON nesting deeper than 64 levels\x01\"]");
  ASSERT_TRUE(std::holds_alternative<JsonTextError>(parsed));
  EXPECT_NE(ErrorOf(parsed).message.find("nesting deeper"), std::string::npos)
      << ErrorOf(parsed).message;
  EXPECT_EQ(ErrorOf(parsed).code, JsonTextErrorCode::kInvalid);
}

}  // namespace
}  // namespace guk
