// A restart on the same database: runs, samples and events are still there, and runs that a
// server left unfinished come back `interrupted` (a clean stop and a kill alike).

#include <signal.h>

#include "tests/api/api_fixture.h"

namespace guk::apitest {
namespace {

using nlohmann::json;

TEST_F(ApiTest, ARestartKeepsRunsAndSamplesAndMarksUnfinishedRunsInterrupted) {
  Start();
  const std::int64_t done = CreateRun(json{{"scenario", json::parse(SmallScenario(2))}}.dump());
  WaitFinished(done);
  const std::string csv =
      Get(port(), "/api/runs/" + std::to_string(done) + "/samples?format=csv").body;
  const std::int64_t live =
      CreateRun(json{{"scenario", json::parse(SmallScenario(1000))}, {"mode", "live"}}.dump());
  for (int k = 0;
       k < 500 && Get(port(), "/api/runs/" + std::to_string(live)).json()["status"] != "running";
       ++k) {
    std::this_thread::sleep_for(10ms);
  }
  Post(port(), "/api/runs/" + std::to_string(live) + "/control", R"({"cmd": "pause"})");
  std::this_thread::sleep_for(200ms);
  EXPECT_EQ(server_->Stop(SIGKILL), 128 + SIGKILL);

  Start();
  EXPECT_NE(server_->banner().find("interrupted"), std::string::npos) << server_->banner();
  const json again = Get(port(), "/api/runs/" + std::to_string(done)).json();
  EXPECT_EQ(again["status"], "completed");
  EXPECT_EQ(Get(port(), "/api/runs/" + std::to_string(done) + "/samples?format=csv").body, csv);
  const json killed = Get(port(), "/api/runs/" + std::to_string(live)).json();
  EXPECT_EQ(killed["status"], "interrupted");
  EXPECT_EQ(Get(port(), "/api/runs/" + std::to_string(live) + "/events").json()[0]["cmd"], "pause");
  EXPECT_EQ(Get(port(), "/api/runs").json()["total"], 2);

  // A clean stop (SIGTERM) while a live run goes: exit 0, the run stored as interrupted.
  const std::int64_t live2 =
      CreateRun(json{{"scenario", json::parse(SmallScenario(1000))}, {"mode", "live"}}.dump());
  std::this_thread::sleep_for(300ms);
  EXPECT_EQ(server_->Stop(SIGTERM), 0);
  Start();
  const json stopped = Get(port(), "/api/runs/" + std::to_string(live2)).json();
  EXPECT_EQ(stopped["status"], "interrupted");
  EXPECT_GT(stopped["frames"].get<long>(), 0) << "its frames were flushed";
  EXPECT_EQ(server_->Stop(SIGINT), 0) << "Ctrl-C stops it cleanly too";
}

}  // namespace
}  // namespace guk::apitest
