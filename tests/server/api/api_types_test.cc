// Targets: percent-decoding and query parameters; the error object of DESIGN §4.

#include "server/api/api_types.h"

#include "server/api/query.h"

#include <gtest/gtest.h>

namespace guk::api {
namespace {

TEST(ApiTypes, PercentDecode) {
  EXPECT_EQ(PercentDecode("a%20b"), "a b");
  EXPECT_EQ(PercentDecode("%2e%2E"), "..");
  EXPECT_EQ(PercentDecode("a+b"), "a+b");
  EXPECT_EQ(PercentDecode("%00"), std::string(1, '\0'));
  EXPECT_FALSE(PercentDecode("%"));
  EXPECT_FALSE(PercentDecode("%2"));
  EXPECT_FALSE(PercentDecode("%zz"));
}

TEST(ApiTypes, ParseTarget) {
  const Target t = ParseTarget("/api/runs/3/samples?format=csv&from=0.5&stride=2&flag");
  ASSERT_TRUE(t.valid);
  EXPECT_EQ(t.path, "/api/runs/3/samples");
  EXPECT_EQ(t.query.at("format"), "csv");
  EXPECT_EQ(t.query.at("from"), "0.5");
  EXPECT_EQ(t.query.at("stride"), "2");
  EXPECT_EQ(t.query.at("flag"), "");
  EXPECT_EQ(ParseTarget("/a%2Fb?x=%41").path, "/a/b");
  EXPECT_EQ(ParseTarget("/a?x=%41").query.at("x"), "A");
  EXPECT_FALSE(ParseTarget("/a?x=%4").valid);
}

TEST(ApiTypes, ErrorObject) {
  const ApiResponse answer = Error(400, "invalid_scenario", "bad", "/gains/alpha", {{"errors", 1}});
  ASSERT_TRUE(std::holds_alternative<Ready>(answer));
  const Ready& r = std::get<Ready>(answer);
  EXPECT_EQ(r.status, 400);
  EXPECT_EQ(r.content_type, "application/json");
  const auto body = nlohmann::json::parse(r.body);
  EXPECT_EQ(body["error"]["code"], "invalid_scenario");
  EXPECT_EQ(body["error"]["message"], "bad");
  EXPECT_EQ(body["error"]["path"], "/gains/alpha");
  EXPECT_EQ(body["error"]["errors"], 1);
}

TEST(ApiTypes, QueryFormatIsJsonByDefaultOrCsvAndNamesItsParameterOtherwise) {
  const auto format = [](const std::string& target) { return QueryFormat(ParseTarget(target)); };
  EXPECT_EQ(std::get<TableFormat>(format("/s")), TableFormat::kJson);
  EXPECT_EQ(std::get<TableFormat>(format("/s?format=json")), TableFormat::kJson);
  EXPECT_EQ(std::get<TableFormat>(format("/s?format=csv")), TableFormat::kCsv);
  for (const std::string bad : {"/s?format=xml", "/s?format=", "/s?format=CSV"}) {
    const auto answer = format(bad);
    ASSERT_TRUE(std::holds_alternative<ApiResponse>(answer)) << bad;
    const Ready& ready = std::get<Ready>(std::get<ApiResponse>(answer));
    const auto error = nlohmann::json::parse(ready.body)["error"];
    EXPECT_EQ(ready.status, 400);
    EXPECT_EQ(error["code"], "invalid_parameter");
    EXPECT_EQ(error["path"], "?format");
    EXPECT_EQ(error["message"],
              "format must be json or csv, got '" + ParseTarget(bad).query.at("format") + "'");
  }
}

}  // namespace
}  // namespace guk::api
