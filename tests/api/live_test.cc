// Live runs over the WebSocket stream and POST …/control: pause, set, step, resume, end;
// several viewers; a viewer that never reads; commands the server does not understand.

#include <signal.h>

#include "tests/api/api_fixture.h"

namespace guk::apitest {
namespace {

using nlohmann::json;

// Reads messages until one satisfies pred (returned) or the time is up (nullopt). Every
// message read on the way goes to seen, if given.
template <class Pred>
std::optional<json> ReadUntil(WsClient& ws, Pred pred, std::chrono::milliseconds timeout,
                              std::vector<json>* seen = nullptr) {
  const auto deadline = std::chrono::steady_clock::now() + timeout;
  while (std::chrono::steady_clock::now() < deadline) {
    auto message = ws.Read(std::chrono::duration_cast<std::chrono::milliseconds>(
        deadline - std::chrono::steady_clock::now()));
    if (!message) return std::nullopt;
    if (seen) seen->push_back(*message);
    if (pred(*message)) return message;
  }
  return std::nullopt;
}

auto Type(const std::string& type) {
  return [type](const json& m) { return m.value("type", "") == type; };
}
auto Status(const std::string& status) {
  return
      [status](const json& m) { return m.value("type", "") == "status" && m["status"] == status; };
}

std::string Stream(std::int64_t id, int fps = 60) {
  return "/api/runs/" + std::to_string(id) + "/stream?fps=" + std::to_string(fps);
}

TEST_F(ApiTest, LiveRunPauseSetStepResumeAndEnd) {
  Start();
  const std::string scenario = SmallScenario(4);
  const std::int64_t id =
      CreateRun(json{{"scenario", json::parse(scenario)}, {"mode", "live"}, {"speed", 5}}.dump());
  WsClient ws(port(), Stream(id));
  const auto hello = ws.Read(5s);
  ASSERT_TRUE(hello);
  EXPECT_EQ((*hello)["type"], "hello");
  EXPECT_EQ((*hello)["run"]["id"], id);
  EXPECT_EQ((*hello)["run"]["mode"], "live");
  EXPECT_EQ((*hello)["scenario"], json::parse(scenario));
  EXPECT_TRUE((*hello)["diagnostics"]["valid"]);
  EXPECT_TRUE((*hello)["history"].contains("samples_url"));
  EXPECT_EQ((*hello)["controls"]["alpha"], 2);
  EXPECT_EQ((*hello)["speed"], 5);

  // Frames flow; each has the DESIGN §5 shape.
  const auto frame = ReadUntil(
      ws, [](const json& m) { return m["type"] == "frame" && m["t"] >= 0.5; }, 10s);
  ASSERT_TRUE(frame);
  ASSERT_EQ((*frame)["robots"].size(), 2u);
  for (const char* key : {"x", "y", "theta", "vx", "vy", "omega", "e_norm", "uce", "uci"}) {
    EXPECT_TRUE((*frame)["robots"][1].contains(key)) << key;
  }
  EXPECT_EQ((*frame)["robots"][1]["uce"].size(), 2u);
  EXPECT_TRUE((*frame)["region_active"].is_boolean());

  // Pause: a status message, then time stands still.
  ws.Send(R"({"cmd": "pause"})");
  const auto paused = ReadUntil(ws, Status("paused"), 5s);
  ASSERT_TRUE(paused);
  const double t_pause = (*paused)["t"];
  std::vector<json> seen;
  ReadUntil(
      ws, [](const json&) { return false; }, 400ms, &seen);
  for (const json& m : seen) {
    if (m["type"] == "frame") {
      EXPECT_LE(m["t"].get<double>(), t_pause);
    }
  }
  const std::string run_url = "/api/runs/" + std::to_string(id);
  EXPECT_EQ(Get(port(), run_url).json()["status"], "paused");
  EXPECT_DOUBLE_EQ(Get(port(), run_url).json()["live"]["t"].get<double>(), t_pause);

  // Set α while paused (over HTTP, the same command object), then one step.
  const HttpResult set = Post(port(), run_url + "/control", R"({"cmd": "set", "alpha": 8})");
  EXPECT_EQ(set.status, 200) << set.body;  // the worker applied it at the paused frame
  EXPECT_EQ(set.json()["applied"], true);
  EXPECT_DOUBLE_EQ(set.json()["t"].get<double>(), t_pause);
  ws.Send(R"({"cmd": "step"})");
  const auto stepped = ReadUntil(
      ws, [&](const json& m) { return m["type"] == "frame" && m["t"] > t_pause; }, 5s);
  ASSERT_TRUE(stepped);
  EXPECT_NEAR((*stepped)["t"].get<double>(), t_pause + 0.1, 1e-9);
  EXPECT_EQ(Get(port(), run_url).json()["status"], "paused");

  // Resume and run to the end.
  ws.Send(R"({"cmd": "resume"})");
  ASSERT_TRUE(ReadUntil(ws, Status("running"), 5s));
  const auto end = ReadUntil(ws, Type("end"), 20s);
  ASSERT_TRUE(end);
  EXPECT_EQ((*end)["status"], "completed");
  EXPECT_EQ((*end)["summary"]["frames"], 41);
  WaitFinished(id);

  // The events, each at the time the engine applied it.
  const json events = Get(port(), run_url + "/events").json();
  ASSERT_EQ(events.size(), 4u) << events.dump();
  EXPECT_EQ(events[0]["cmd"], "pause");
  EXPECT_EQ(events[1]["cmd"], "set");
  EXPECT_EQ(events[1]["params"], json({{"alpha", 8}}));
  EXPECT_DOUBLE_EQ(events[1]["t"].get<double>(), t_pause);
  EXPECT_EQ(events[2]["cmd"], "step");
  EXPECT_EQ(events[3]["cmd"], "resume");
  EXPECT_NEAR(events[3]["t"].get<double>(), t_pause + 0.1, 1e-9);

  // Up to the set the live run is the batch run exactly; after it, α = 8 changes the dynamics.
  const std::int64_t batch = CreateRun(json{{"scenario", json::parse(scenario)}}.dump());
  WaitFinished(batch);
  const json live_rows = Get(port(), run_url + "/samples?format=json").json()["rows"];
  const json batch_rows =
      Get(port(), "/api/runs/" + std::to_string(batch) + "/samples?format=json").json()["rows"];
  ASSERT_EQ(live_rows.size(), batch_rows.size());
  for (std::size_t k = 0; k < live_rows.size(); ++k) {
    const double t = live_rows[k][0];
    if (t < t_pause - 1e-9) {
      EXPECT_EQ(live_rows[k], batch_rows[k]) << "t = " << t;
    }
  }
  EXPECT_NE(live_rows.back(), batch_rows.back());

  // A replay applies the stored set at its t: the same frames, byte for byte; the pause, step
  // and resume are recorded at their t too, and change nothing else.
  const std::int64_t replay = CreateRun(json{{"replay_of", id}}.dump());
  EXPECT_EQ(WaitFinished(replay)["status"], "completed");
  EXPECT_EQ(Get(port(), "/api/runs/" + std::to_string(replay) + "/samples?format=csv").body,
            Get(port(), run_url + "/samples?format=csv").body);
  const json replay_events = Get(port(), "/api/runs/" + std::to_string(replay) + "/events").json();
  EXPECT_EQ(replay_events, events);
  EXPECT_EQ(Post(port(), "/api/runs", R"({"replay_of": 9999})").status, 404);
}

TEST_F(ApiTest, SpeedAndARegionSetLive) {
  Start();
  const std::int64_t id = CreateRun(
      json{{"scenario", json::parse(SmallScenario(1000))}, {"mode", "live"}, {"speed", 5}}.dump());
  const std::string run_url = "/api/runs/" + std::to_string(id);
  WsClient ws(port(), Stream(id));
  ASSERT_TRUE(ReadUntil(ws, Status("running"), 5s));
  ws.Send(R"({"cmd": "speed", "value": 20})");
  bool fast = false;
  for (int k = 0; k < 200 && !fast; ++k) {
    fast = Get(port(), run_url).json()["live"]["speed"] == 20;
    std::this_thread::sleep_for(10ms);
  }
  EXPECT_TRUE(fast);

  // The follower circles the leader at radius 2: outside this inner box, inside the outer.
  const json region = {{"outer", {{"x", {-50, 50}}, {"y", {-50, 50}}}},
                       {"inner", {{"x", {-1, 1}}, {"y", {-1, 1}}}}};
  ws.Send(json{{"cmd", "set"}, {"region", region}}.dump());
  const auto active = ReadUntil(
      ws, [](const json& m) { return m["type"] == "frame" && m["region_active"] == true; }, 10s);
  ASSERT_TRUE(active) << "the region acts once it is set";

  // A region that would not hold the robots where they are is refused, and not stored.
  const json away = {{"outer", {{"x", {100, 200}}, {"y", {-5, 5}}}},
                     {"inner", {{"x", {101, 199}}, {"y", {-4, 4}}}}};
  ws.Send(json{{"cmd", "set"}, {"region", away}}.dump());
  const auto refused = ReadUntil(ws, Type("error"), 5s);
  ASSERT_TRUE(refused);
  EXPECT_EQ((*refused)["code"], "invalid_command");
  EXPECT_NE((*refused)["message"].get<std::string>().find("not strictly inside"),
            std::string::npos);
  // Over HTTP the refusal is the answer itself.
  const HttpResult refused_post =
      Post(port(), run_url + "/control", json{{"cmd", "set"}, {"region", away}}.dump());
  EXPECT_EQ(refused_post.status, 409) << refused_post.body;
  EXPECT_EQ(refused_post.json()["error"]["path"], "/region/outer");
  EXPECT_NE(refused_post.json()["error"]["message"].get<std::string>().find("not strictly inside"),
            std::string::npos);

  ws.Send(R"({"cmd": "stop"})");
  ASSERT_TRUE(ReadUntil(ws, Type("end"), 5s));
  EXPECT_EQ(WaitFinished(id)["status"], "cancelled");
  const json events = Get(port(), run_url + "/events").json();
  ASSERT_EQ(events.size(), 3u) << events.dump();
  EXPECT_EQ(events[0]["cmd"], "speed");
  EXPECT_EQ(events[0]["params"], json({{"value", 20}}));
  EXPECT_EQ(events[1]["cmd"], "set");
  EXPECT_EQ(events[1]["params"]["region"], region);
  EXPECT_EQ(events[2]["cmd"], "stop");
  // Frames from the set on are region_active; before it they were not.
  const double t_set = events[1]["t"];
  const json rows = Get(port(), run_url + "/samples?format=json").json()["rows"];
  bool acted = false;
  for (const json& row : rows) {
    const double t = row[0];
    if (t < t_set - 1e-9) {
      EXPECT_EQ(row[16], 0) << t;
    }
    acted = acted || row[16] == 1;
  }
  // Not necessarily at the last frame: both robots may stand inside the inner box there.
  EXPECT_TRUE(acted);
}

// A live run hands its frames to the writer in batches (at least once a second), so 500 live
// runs do not fill the writer's queue; a pause, and a pace slower than that interval, store
// every frame computed so far at once.
TEST_F(ApiTest, ALiveRunStoresEveryFrameItComputedWhenPausedAndWhenSlow) {
  Start();
  const auto stored_rows = [&](std::int64_t id) {
    return Get(port(), "/api/runs/" + std::to_string(id) + "/samples?format=json")
        .json()["rows"]
        .size();
  };
  // Paused after some frames: the samples reach the paused frame (2 robots a frame).
  const std::int64_t fast = CreateRun(
      json{{"scenario", json::parse(SmallScenario(1000))}, {"mode", "live"}, {"speed", 20}}.dump());
  const std::string fast_url = "/api/runs/" + std::to_string(fast);
  for (int k = 0; k < 2000 && Get(port(), fast_url).json()["live"]["frames"] < 12; ++k) {
    std::this_thread::sleep_for(5ms);
  }
  const HttpResult paused = Post(port(), fast_url + "/control", R"({"cmd": "pause"})");
  ASSERT_EQ(paused.status, 202) << paused.body;
  const std::size_t frames = Get(port(), fast_url).json()["live"]["frames"];
  ASSERT_GE(frames, 12u);
  std::size_t rows = 0;
  for (int k = 0; k < 1000 && rows < 2u * frames; ++k) {
    rows = stored_rows(fast);
    std::this_thread::sleep_for(10ms);
  }
  EXPECT_EQ(rows, 2u * frames) << "every frame of the paused run is stored";

  // A frame every 50 s of wall time: the first is stored at once, not when the second comes.
  const std::int64_t slow = CreateRun(json{
      {"scenario", json::parse(SmallScenario(1000))},
      {"mode", "live"},
      {"speed", 0.002}}.dump());
  rows = 0;
  for (int k = 0; k < 2000 && rows < 2u; ++k) {
    rows = stored_rows(slow);
    std::this_thread::sleep_for(10ms);
  }
  EXPECT_EQ(rows, 2u) << "frame 0 is stored long before frame 1 comes";
  EXPECT_EQ(Get(port(), "/api/runs/" + std::to_string(slow)).json()["live"]["frames"], 1);
}

TEST_F(ApiTest, TwoViewersBothFollowTheRun) {
  Start();
  const std::int64_t id = CreateRun(
      json{{"scenario", json::parse(SmallScenario(3))}, {"mode", "live"}, {"speed", 3}}.dump());
  // Paused from its first frame until both viewers are there.
  const std::string control = "/api/runs/" + std::to_string(id) + "/control";
  EXPECT_EQ(Post(port(), control, R"({"cmd": "pause"})").status, 202);
  WsClient a(port(), Stream(id, 30));
  WsClient b(port(), Stream(id, 10));
  ASSERT_TRUE(ReadUntil(a, Status("paused"), 10s));
  ASSERT_TRUE(ReadUntil(b, Status("paused"), 10s));
  // A viewer of a paused run gets the frame it stands at.
  const auto now_a = ReadUntil(a, Type("frame"), 10s);
  const auto now_b = ReadUntil(b, Type("frame"), 10s);
  ASSERT_TRUE(now_a && now_b);
  EXPECT_EQ((*now_a)["t"], (*now_b)["t"]);
  EXPECT_EQ(Post(port(), control, R"({"cmd": "resume"})").status, 202);
  for (WsClient* ws : {&a, &b}) {
    std::vector<json> seen;
    ASSERT_TRUE(ReadUntil(*ws, Type("end"), 20s, &seen));
    const auto frames = std::count_if(seen.begin(), seen.end(), Type("frame"));
    EXPECT_GE(frames, 2);
    // Frames arrive in time order and the last one before `end` is the run's last frame.
    double last = -1;
    for (const json& m : seen) {
      if (m["type"] != "frame") continue;
      EXPECT_GT(m["t"].get<double>(), last);
      last = m["t"];
    }
    EXPECT_NEAR(last, 3.0, 1e-9);
  }
}

TEST_F(ApiTest, AViewerThatNeverReadsDoesNotGrowTheServerOrStallOthers) {
  Start();
  // 301 robots at 50 × real time: frames of ~60 KB, far more than the idle viewer takes.
  const std::int64_t id = CreateRun(json{
      {"scenario", json::parse(ChainScenario(300, 600))},
      {"mode", "live"},
      {"speed", 50}}.dump());
  WsClient idle(port(), Stream(id, 120), 4096);
  WsClient reader(port(), Stream(id, 20));
  ASSERT_TRUE(ReadUntil(
      reader, [](const json& m) { return m["type"] == "frame"; }, 20s));
  const long rss_start = server_->ResidentKiB();
  int frames = 0;
  double last_t = 0;
  const auto until = std::chrono::steady_clock::now() + 3s;
  while (std::chrono::steady_clock::now() < until) {
    auto m = reader.Read(1s);
    if (m && (*m)["type"] == "frame") {
      ++frames;
      EXPECT_GT((*m)["t"].get<double>(), last_t);
      last_t = (*m)["t"];
    }
  }
  const long rss_end = server_->ResidentKiB();
  EXPECT_GE(frames, 10) << "the reading viewer keeps getting frames";
  EXPECT_LT(rss_end - rss_start, 64 * 1024) << "KiB: " << rss_start << " -> " << rss_end;
  RecordProperty("rss_start_kib", std::to_string(rss_start));
  RecordProperty("rss_end_kib", std::to_string(rss_end));
  std::printf(
      "never-reading viewer: server VmRSS %ld KiB -> %ld KiB over 3 s; reader got %d "
      "frames\n",
      rss_start, rss_end, frames);
  EXPECT_EQ(Http(port(), "DELETE", "/api/runs/" + std::to_string(id)).status, 202);
  EXPECT_EQ(WaitFinished(id)["status"], "cancelled");
}

TEST_F(ApiTest, ACommandNotUnderstoodGetsAnErrorAndTheConnectionStaysUsable) {
  Start();
  const std::int64_t id =
      CreateRun(json{{"scenario", json::parse(SmallScenario(1000))}, {"mode", "live"}}.dump());
  WsClient ws(port(), Stream(id));
  ASSERT_TRUE(ReadUntil(ws, Type("hello"), 5s));
  ws.Send("this is not json");
  auto error = ReadUntil(ws, Type("error"), 5s);
  ASSERT_TRUE(error);
  EXPECT_EQ((*error)["code"], "invalid_json");
  EXPECT_NE((*error)["message"].get<std::string>().find("line 1, column"), std::string::npos);
  // A number no double holds: an error with where it is, not the end of the server.
  for (const char* overflow : {"1e400", R"({"cmd": "speed", "value": 1e400})"}) {
    ws.Send(overflow);
    error = ReadUntil(ws, Type("error"), 5s);
    ASSERT_TRUE(error) << overflow;
    EXPECT_EQ((*error)["code"], "invalid_json");
    EXPECT_NE((*error)["message"].get<std::string>().find("number overflow"), std::string::npos);
    EXPECT_NE((*error)["message"].get<std::string>().find("line 1, column"), std::string::npos);
  }
  ws.Send(R"({"cmd": "fly"})");
  error = ReadUntil(ws, Type("error"), 5s);
  ASSERT_TRUE(error);
  EXPECT_EQ((*error)["code"], "invalid_command");
  EXPECT_EQ((*error)["path"], "/cmd");
  ws.Send(R"({"cmd": "speed", "value": -1})");
  error = ReadUntil(ws, Type("error"), 5s);
  ASSERT_TRUE(error);
  EXPECT_EQ((*error)["path"], "/value");
  ws.Send(R"({"cmd": "step"})");
  error = ReadUntil(ws, Type("error"), 5s);
  ASSERT_TRUE(error);
  EXPECT_EQ((*error)["code"], "not_paused");
  // Still usable: a real command works.
  ws.Send(R"({"cmd": "pause"})");
  ASSERT_TRUE(ReadUntil(ws, Status("paused"), 5s));
  ws.Send(R"({"cmd": "stop"})");
  const auto end = ReadUntil(ws, Type("end"), 5s);
  ASSERT_TRUE(end);
  EXPECT_EQ((*end)["status"], "cancelled");
}

TEST_F(ApiTest, AFinishedRunStreamsHelloThenEnd) {
  Start();
  const std::int64_t id = CreateRun(json{{"scenario", json::parse(SmallScenario(2))}}.dump());
  WaitFinished(id);
  WsClient ws(port(), Stream(id));
  const auto hello = ws.Read(5s);
  ASSERT_TRUE(hello);
  EXPECT_EQ((*hello)["type"], "hello");
  EXPECT_EQ((*hello)["history"]["frames"], 21);
  const std::string url = (*hello)["history"]["samples_url"];
  EXPECT_EQ(Get(port(), url).json()["rows"].size(), 42u);
  const auto end = ws.Read(5s);
  ASSERT_TRUE(end);
  EXPECT_EQ((*end)["type"], "end");
  EXPECT_EQ((*end)["summary"]["status"], "completed");
  EXPECT_FALSE(ws.Read(2s)) << "the server closes the stream after end";

  EXPECT_EQ(WsHandshakeStatus(port(), "/api/runs/999/stream"), 404);
  EXPECT_EQ(WsHandshakeStatus(port(), Stream(id, 0)), 400);
  EXPECT_EQ(Get(port(), Stream(id)).status, 426);
}

TEST_F(ApiTest, ALateViewerGetsTheHistoryToDrawFirst) {
  Start();
  const std::int64_t id = CreateRun(
      json{{"scenario", json::parse(SmallScenario(1000))}, {"mode", "live"}, {"speed", 10}}.dump());
  std::this_thread::sleep_for(500ms);
  WsClient ws(port(), Stream(id));
  const auto hello = ws.Read(5s);
  ASSERT_TRUE(hello);
  const long frames = (*hello)["history"]["frames"];
  EXPECT_GT(frames, 0);
  const json history = Get(port(), (*hello)["history"]["samples_url"].get<std::string>()).json();
  EXPECT_EQ(history["rows"].size(), static_cast<std::size_t>(2 * frames));
  EXPECT_EQ((*hello)["controls"]["beta"], 1);
  const auto next = ReadUntil(ws, Type("frame"), 5s);
  ASSERT_TRUE(next);
  EXPECT_GE((*next)["t"].get<double>(), (*hello)["history"]["t"].get<double>());
  Http(port(), "DELETE", "/api/runs/" + std::to_string(id));
}

TEST_F(ApiTest, ViewersComingAndGoingAndACancelLeaveTheServerWell) {
  Start();
  const std::int64_t id = CreateRun(json{
      {"scenario", json::parse(ChainScenario(20, 1000))},
      {"mode", "live"},
      {"speed", 50}}.dump());
  // Viewers that drop the connection at once or after a message, without a close frame.
  for (int k = 0; k < 30; ++k) {
    WsClient ws(port(), Stream(id, 120));
    if (k % 2 == 0) ws.Read(20ms);
  }
  // Batch runs with viewers of their own meanwhile.
  const std::int64_t batch = CreateRun(R"({"preset": "paper-fig3"})");
  WsClient batch_viewer(port(), Stream(batch, 60));
  std::vector<std::unique_ptr<WsClient>> viewers;
  for (int k = 0; k < 3; ++k) {
    viewers.push_back(std::make_unique<WsClient>(port(), Stream(id, 30)));
    ASSERT_TRUE(ReadUntil(*viewers.back(), Type("frame"), 10s));
  }
  EXPECT_EQ(Get(port(), "/api/runs/" + std::to_string(id)).json()["live"]["viewers"], 3);
  EXPECT_EQ(Http(port(), "DELETE", "/api/runs/" + std::to_string(id)).status, 202);
  for (auto& viewer : viewers) {
    const auto end = ReadUntil(*viewer, Type("end"), 10s);
    ASSERT_TRUE(end);
    EXPECT_EQ((*end)["status"], "cancelled");
  }
  const auto batch_end = ReadUntil(batch_viewer, Type("end"), 30s);
  ASSERT_TRUE(batch_end);
  EXPECT_EQ((*batch_end)["status"], "completed");
  EXPECT_EQ(Get(port(), "/api/health").json()["status"], "ok");
  EXPECT_EQ(server_->Stop(SIGTERM), 0);
}

}  // namespace
}  // namespace guk::apitest
