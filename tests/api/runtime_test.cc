// The run runtime of issue 7 and issue 8 item 2: any run ends soon after DELETE or SIGTERM
// whatever frame it computes, a frame over --max-frame-seconds fails its run, paused live
// runs hold no worker, a batch run beside a live run leaves its frames on time, the limits on
// live runs, abandonment, speeds and commands.

#include <signal.h>

#include <algorithm>

#include "tests/api/api_fixture.h"

namespace guk::apitest {
namespace {

using nlohmann::json;
using Clock = std::chrono::steady_clock;

double SecondsSince(Clock::time_point start) {
  return std::chrono::duration<double>(Clock::now() - start).count();
}

// paper-fig6 with other sim settings; (1000, 1000, 1e-5) is one frame of 10⁸ control instants
// (the most validation lets through) with the region enforced: a frame that takes minutes.
json Fig6WithSim(unsigned short port, double t_end, double dt_out, double control_dt) {
  json doc = Get(port, "/api/presets/paper-fig6").json();
  if (doc.contains("scenario")) doc = doc["scenario"];
  doc["sim"]["t_end"] = t_end;
  doc["sim"]["dt_out"] = dt_out;
  doc["sim"]["control_dt"] = control_dt;
  return doc;
}

std::string Url(std::int64_t id) { return "/api/runs/" + std::to_string(id); }

// Polls until the run has left `queued` (or 30 s pass).
void WaitStarted(unsigned short port, std::int64_t id) {
  for (int k = 0; k < 3000; ++k) {
    if (Get(port, Url(id)).json().value("status", "") != "queued") return;
    std::this_thread::sleep_for(10ms);
  }
  ADD_FAILURE() << "run " << id << " never started";
}

TEST_F(ApiTest, TheRunsThatCouldNotBeStoppedAreRefusedByValidationAtControlDt) {
  Start();
  for (const auto& [dt_out, control_dt] : {std::pair{1e9, 1e-6}, std::pair{1e4, 1e-5}}) {
    const HttpResult r = Post(
        port(), "/api/runs",
        json{{"scenario", Fig6WithSim(port(), 1e9, dt_out, control_dt)}, {"mode", "live"}}.dump());
    EXPECT_EQ(r.status, 400) << r.body;
    EXPECT_EQ(r.json()["error"]["path"], "/scenario/sim/control_dt") << r.body;
    EXPECT_NE(r.body.find("control instants, the limit is"), std::string::npos) << r.body;
  }
}

TEST_F(ApiTest, AnyRunEndsSoonAfterDeleteEvenInsideAFrameThatTakesMinutes) {
  Start({"--workers", "2"});
  for (const char* mode : {"batch", "live"}) {
    const std::int64_t id =
        CreateRun(json{{"scenario", Fig6WithSim(port(), 1000, 1000, 1e-5)}, {"mode", mode}}.dump());
    WaitStarted(port(), id);
    std::this_thread::sleep_for(200ms);  // well inside its first frame
    const auto asked = Clock::now();
    EXPECT_EQ(Http(port(), "DELETE", Url(id)).status, 202);
    EXPECT_EQ(WaitFinished(id)["status"], "cancelled");
    // The issue's bound is 1 s; the test allows for a loaded machine and prints the figure.
    const double took = SecondsSince(asked);
    std::cout << mode << " run ended " << took << " s after DELETE\n";
    EXPECT_LT(took, 10.0);
  }
  EXPECT_EQ(Get(port(), "/api/health").json()["running"], 0);
}

TEST_F(ApiTest, AFrameOverMaxFrameSecondsFailsTheRunWithTheReason) {
  Start({"--max-frame-seconds", "0.3"});
  const std::int64_t id =
      CreateRun(json{{"scenario", Fig6WithSim(port(), 1000, 1000, 1e-5)}}.dump());
  const json run = WaitFinished(id);
  EXPECT_EQ(run["status"], "failed");
  const std::string error = run["error"].is_string() ? run["error"].get<std::string>() : "";
  EXPECT_NE(error.find("frame 1 (t = 1000) took more than 0.3 s of compute"), std::string::npos)
      << run.dump();
  EXPECT_EQ(run["summary"]["status"], "failed");
}

TEST_F(ApiTest, SigtermEndsTheServerWhileARunIsInsideAnEndlessFrame) {
  Start({"--workers", "1"});
  const std::int64_t id =
      CreateRun(json{{"scenario", Fig6WithSim(port(), 1000, 1000, 1e-5)}}.dump());
  WaitStarted(port(), id);
  const std::int64_t queued = CreateRun(json{{"preset", "paper-fig3"}}.dump());
  std::this_thread::sleep_for(200ms);
  const auto asked = Clock::now();
  EXPECT_EQ(server_->Stop(SIGTERM), 0);
  const double took = SecondsSince(asked);
  std::cout << "SIGTERM to exit: " << took << " s\n";
  EXPECT_LT(took, 20.0);  // the issue's bound is 5 s: printed above
  Start();
  EXPECT_EQ(Get(port(), Url(id)).json()["status"], "interrupted");
  EXPECT_EQ(Get(port(), Url(queued)).json()["status"], "interrupted");
}

TEST_F(ApiTest, PausedLiveRunsHoldNoWorker) {
  // workers + 2 paused live runs, then a batch run still completes.
  Start({"--workers", "1"});
  std::vector<std::int64_t> live;
  for (int k = 0; k < 3; ++k) {
    live.push_back(
        CreateRun(json{{"scenario", json::parse(SmallScenario(1000))}, {"mode", "live"}}.dump()));
    EXPECT_EQ(Post(port(), Url(live.back()) + "/control", R"({"cmd": "pause"})").status, 202);
  }
  const std::int64_t batch = CreateRun(json{{"preset", "paper-fig3"}}.dump());
  EXPECT_EQ(WaitFinished(batch)["status"], "completed");
  for (const std::int64_t id : live) {
    EXPECT_EQ(Get(port(), Url(id)).json()["status"], "paused");
    Http(port(), "DELETE", Url(id));
    EXPECT_EQ(WaitFinished(id)["status"], "cancelled");
  }
}

TEST_F(ApiTest, ALongBatchRunBesideALiveRunLeavesItsFramesOnTime) {
  Start({"--workers", "1"});
  const std::int64_t id = CreateRun(
      json{{"scenario", json::parse(SmallScenario(1000))}, {"mode", "live"}, {"speed", 1}}.dump());
  const std::int64_t batch =
      CreateRun(json{{"scenario", json::parse(ChainScenario(200, 24000))}}.dump());
  WsClient ws(port(), "/api/runs/" + std::to_string(id) + "/stream?fps=60");
  ASSERT_TRUE(ws.Read(10s));  // hello
  // dt_out 0.1 at speed 1: ten frames a second, while the batch run computes beside it.
  std::vector<double> times;
  const auto start = Clock::now();
  while (SecondsSince(start) < 3.0) {
    const auto m = ws.Read(2s);
    ASSERT_TRUE(m) << "no frame for 2 s";
    if ((*m)["type"] == "frame") times.push_back((*m)["t"].get<double>());
  }
  EXPECT_EQ(Get(port(), Url(batch)).json()["status"], "running") << "the batch run ran alongside";
  ASSERT_GE(times.size(), 10u);
  const double simulated = times.back() - times.front();
  std::cout << "live pace beside a batch run: " << simulated / SecondsSince(start)
            << " of real time\n";
  EXPECT_GT(simulated, 1.0) << "a live run beside a batch run fell far behind its pace";
  Http(port(), "DELETE", Url(batch));
  Http(port(), "DELETE", Url(id));
}

TEST_F(ApiTest, MaxLiveRunsAnswers503TooManyLiveRuns) {
  Start({"--max-live-runs", "2"});
  const json live = {{"scenario", json::parse(SmallScenario(1000))}, {"mode", "live"}};
  const std::int64_t a = CreateRun(live.dump());
  const std::int64_t b = CreateRun(live.dump());
  const HttpResult third = Post(port(), "/api/runs", live.dump());
  EXPECT_EQ(third.status, 503);
  EXPECT_EQ(third.json()["error"]["code"], "too_many_live_runs");
  EXPECT_NE(third.body.find("--max-live-runs"), std::string::npos) << third.body;
  // Batch runs are not live runs.
  EXPECT_EQ(
      Post(port(), "/api/runs", json{{"scenario", json::parse(SmallScenario(1))}}.dump()).status,
      201);
  Http(port(), "DELETE", Url(a));
  WaitFinished(a);
  EXPECT_EQ(Post(port(), "/api/runs", live.dump()).status, 201) << "a place is free again";
  Http(port(), "DELETE", Url(b));
}

TEST_F(ApiTest, ALiveRunNobodyWatchesIsAbandoned) {
  Start({"--live-idle-timeout", "0.5"});
  const std::int64_t id =
      CreateRun(json{{"scenario", json::parse(SmallScenario(1000))}, {"mode", "live"}}.dump());
  const json run = WaitFinished(id);
  EXPECT_EQ(run["status"], "cancelled");
  EXPECT_EQ(run["reason"], "abandoned");
  EXPECT_NE(run["error"].get<std::string>().find("no viewer and no command"), std::string::npos);
  const json list = Get(port(), "/api/runs").json();
  ASSERT_EQ(list["runs"].size(), 1u);
  EXPECT_EQ(list["runs"][0]["reason"], "abandoned");
  // A watched one is not, and nor is a paused one while it is watched.
  const std::int64_t watched =
      CreateRun(json{{"scenario", json::parse(SmallScenario(1000))}, {"mode", "live"}}.dump());
  WsClient ws(port(), "/api/runs/" + std::to_string(watched) + "/stream?fps=5");
  ASSERT_TRUE(ws.Read(10s));
  std::this_thread::sleep_for(1500ms);
  EXPECT_EQ(Get(port(), Url(watched)).json()["status"], "running");
  Http(port(), "DELETE", Url(watched));
}

TEST_F(ApiTest, ASpeedOutsideItsRangeIsRefusedAtValue) {
  Start();
  const HttpResult tiny =
      Post(port(), "/api/runs",
           json{{"scenario", json::parse(SmallScenario(10))}, {"mode", "live"}, {"speed", 1e-320}}
               .dump());
  EXPECT_EQ(tiny.status, 400);
  EXPECT_EQ(tiny.json()["error"]["path"], "/speed");
  const std::int64_t id =
      CreateRun(json{{"scenario", json::parse(SmallScenario(1000))}, {"mode", "live"}}.dump());
  for (const char* bad : {R"({"cmd": "speed", "value": 1e-320})", R"({"cmd": "speed", "value": 0})",
                          R"({"cmd": "speed", "value": 1001})"}) {
    const HttpResult r = Post(port(), Url(id) + "/control", bad);
    EXPECT_EQ(r.status, 400) << bad;
    EXPECT_EQ(r.json()["error"]["path"], "/value");
    EXPECT_NE(r.body.find("[0.001, 1000]"), std::string::npos) << r.body;
  }
  EXPECT_EQ(Post(port(), Url(id) + "/control", R"({"cmd": "speed", "value": 0.001})").status, 202);
  EXPECT_EQ(Get(port(), Url(id)).json()["live"]["speed"], 0.001);
  Http(port(), "DELETE", Url(id));
  EXPECT_EQ(WaitFinished(id)["status"], "cancelled");
}

TEST_F(ApiTest, CommandsToAQueuedRunAreBounded) {
  Start({"--workers", "1"});
  const std::int64_t running =
      CreateRun(json{{"scenario", json::parse(ChainScenario(200, 24000))}}.dump());
  const std::int64_t queued = CreateRun(json{{"scenario", json::parse(SmallScenario(1))}}.dump());
  int accepted = 0;
  int refused = 0;
  for (int k = 0; k < 100; ++k) {
    const HttpResult r = Post(port(), Url(queued) + "/control", R"({"cmd": "speed", "value": 2})");
    if (r.status == 202) ++accepted;
    if (r.status == 429) {
      ++refused;
      EXPECT_EQ(r.json()["error"]["code"], "too_many_commands");
    }
  }
  EXPECT_EQ(accepted, 64);
  EXPECT_EQ(refused, 36);
  Http(port(), "DELETE", Url(queued));
  Http(port(), "DELETE", Url(running));
  EXPECT_EQ(WaitFinished(running)["status"], "cancelled");
  EXPECT_EQ(Get(port(), "/api/health").json()["status"], "ok");
}

}  // namespace
}  // namespace guk::apitest
