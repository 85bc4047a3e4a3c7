// The OpenAPI document (server/api/openapi/, embedded) against the server's own route table:
// every route and method the server has is documented, and nothing is documented that it lacks.
// What each documented route answers is checked against the real server by
// tests/openapi/openapi_check.py.

#include <set>
#include <string_view>

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include "server/api/api.h"

namespace guk::api {

extern const std::string_view kOpenApiDocument;

namespace {

std::string Lower(std::string text) {
  for (char& c : text) c = static_cast<char>(std::tolower(static_cast<unsigned char>(c)));
  return text;
}

TEST(OpenApiTest, EveryRouteOfTheTableIsDocumentedAndNoOther) {
  const nlohmann::json doc = nlohmann::json::parse(kOpenApiDocument);
  ASSERT_EQ(doc["openapi"], "3.1.0");
  EXPECT_EQ(doc["info"]["version"], GUK_VERSION);
  std::set<std::string> served;
  for (const RouteInfo& route : RouteTable()) {
    for (const std::string& method : route.methods) {
      served.insert(Lower(method) + " " + route.path);
      EXPECT_TRUE(doc["paths"].contains(route.path)) << route.path << " is not documented";
      if (!doc["paths"].contains(route.path)) continue;
      EXPECT_TRUE(doc["paths"][route.path].contains(Lower(method)))
          << method << " " << route.path << " is not documented";
    }
  }
  for (const auto& [path, item] : doc["paths"].items()) {
    for (const auto& [method, operation] : item.items()) {
      if (method == "parameters") continue;
      EXPECT_TRUE(served.contains(method + " " + path))
          << method << " " << path << " is documented but the server has no such route";
      EXPECT_TRUE(operation.contains("responses")) << method << " " << path;
    }
  }
}

TEST(OpenApiTest, TheScenarioAndSweepSchemasAreInTheDocument) {
  const nlohmann::json doc = nlohmann::json::parse(kOpenApiDocument);
  const nlohmann::json& scenario = doc["components"]["schemas"]["Scenario"];
  ASSERT_TRUE(scenario.is_object());
  EXPECT_EQ(scenario["properties"]["version"]["const"], 1);
  EXPECT_EQ(scenario["properties"]["robots"]["$ref"], "#/components/schemas/Scenario/$defs/robots");
  const nlohmann::json& sweep = doc["components"]["schemas"]["Sweep"];
  EXPECT_EQ(sweep["properties"]["scenario"]["oneOf"][1]["$ref"], "#/components/schemas/Scenario");
}

}  // namespace
}  // namespace guk::api
