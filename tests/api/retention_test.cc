// Retention through the real server: with --retain-runs the server deletes, when it starts, the
// finished runs beyond the newest N (that active runs are never deleted:
// tests/server/retention_test.cc).

#include "tests/api/api_fixture.h"

namespace guk::apitest {
namespace {

using nlohmann::json;

TEST_F(ApiTest, RetainRunsDeletesAllButTheNewestFinishedRunAtStart) {
  Start();
  std::vector<std::int64_t> ids;
  for (int k = 0; k < 3; ++k) {
    ids.push_back(CreateRun(json({{"scenario", json::parse(SmallScenario())}}).dump()));
    WaitFinished(ids.back());
  }
  server_.reset();
  // The restart marks nothing interrupted (all finished); retention runs right after the start.
  Start({"--retain-runs", "1"});
  json runs;
  for (int k = 0; k < 3000; ++k) {
    runs = Get(port(), "/api/runs").json();
    if (runs["total"] == 1) break;
    std::this_thread::sleep_for(10ms);
  }
  ASSERT_EQ(runs["total"], 1) << runs.dump();
  EXPECT_EQ(runs["runs"][0]["id"], ids.back());
  EXPECT_EQ(Get(port(), "/api/runs/" + std::to_string(ids[0])).status, 404);
  EXPECT_EQ(Get(port(), "/api/runs/" + std::to_string(ids.back()) + "/samples?format=csv").status,
            200);
}

}  // namespace
}  // namespace guk::apitest
