// A stored run keeps its scenario document as it was given (generators included);
// GET /api/runs/ID?expanded=true returns the explicit form the engine ran.

#include "tests/api/api_fixture.h"

namespace guk::apitest {
namespace {

using nlohmann::json;

constexpr const char* kGenerated = R"({
  "version": 1, "name": "generated",
  "robots": {"initial": {"generator": {"kind": "circle", "followers": 6, "radius": 2}}},
  "topology": {"generator": {"kind": "ring", "leader": [1]}},
  "formation": {"h": {"generator": {"kind": "circle", "radius": 2}}},
  "gains": {"alpha": 2, "beta": 1},
  "sim": {"t_end": 0.5}
})";

TEST_F(ApiTest, AStoredRunKeepsItsGeneratorsAndExpandsOnRequest) {
  Start();
  const std::int64_t id = CreateRun(json{{"scenario", json::parse(kGenerated)}}.dump());
  const json run = WaitFinished(id);
  EXPECT_EQ(run["status"], "completed");
  EXPECT_EQ(run["scenario"], json::parse(kGenerated));  // as given

  const std::string url = "/api/runs/" + std::to_string(id);
  const HttpResult expanded = Get(port(), url + "?expanded=true");
  ASSERT_EQ(expanded.status, 200) << expanded.body;
  const json explicit_form = expanded.json()["scenario"];
  ASSERT_TRUE(explicit_form["robots"]["initial"].is_array()) << explicit_form.dump();
  EXPECT_EQ(explicit_form["robots"]["initial"].size(), 7u);
  ASSERT_TRUE(explicit_form["topology"]["edges"].is_array());
  EXPECT_EQ(explicit_form["topology"]["edges"].size(), 6u);  // the ring over 6 followers
  EXPECT_EQ(explicit_form["formation"]["h"].size(), 6u);
  EXPECT_EQ(expanded.json()["id"], id);

  EXPECT_EQ(Get(port(), url + "?expanded=false").json()["scenario"], json::parse(kGenerated));
  const HttpResult bad = Get(port(), url + "?expanded=yes");
  EXPECT_EQ(bad.status, 400);
  EXPECT_EQ(bad.json()["error"]["code"], "invalid_parameter");
  EXPECT_EQ(bad.json()["error"]["path"], "?expanded");
  EXPECT_EQ(bad.json()["error"]["message"], "must be true or false, got \"yes\"");
}

}  // namespace
}  // namespace guk::apitest
