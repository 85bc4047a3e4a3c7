// Storage quotas and faults through the server (issue 8 items 5 and 7), the HTTP edge cases
// of item 9 that are not refusals: HEAD, keep-alive idling as --help says; and the memory that
// large runs leave behind once they are over.

#include <netinet/in.h>
#include <sys/socket.h>
#include <unistd.h>

#include "tests/api/api_fixture.h"
#include "tests/support/ring_scenario.h"

namespace guk::apitest {
namespace {

using nlohmann::json;

TEST_F(ApiTest, ARunLargerThanMaxRunBytesIs507BeforeItStarts) {
  Start({"--max-run-bytes", "10000"});
  const HttpResult r =
      Post(port(), "/api/runs", json{{"scenario", json::parse(SmallScenario(100))}}.dump());
  EXPECT_EQ(r.status, 507) << r.body;
  EXPECT_EQ(r.json()["error"]["code"], "insufficient_storage");
  EXPECT_EQ(r.json()["error"]["path"], "/scenario");
  EXPECT_EQ(Get(port(), "/api/runs").json()["total"], 0) << "nothing was created";
}

TEST_F(ApiTest, AFullDatabaseFailsTheRunDegradesHealthAndDeleteFreesIt) {
  // Each run's frames (~2.5 MB at most uncompressed, a fraction of that in compressed blocks)
  // fit the quota alone, sixteen together do not. A long run of a few frames holds the one
  // worker while all sixteen are admitted (the database is nearly empty then); cancelling it
  // lets them run, and a later one fills the database while it runs.
  Start({"--max-db-bytes", "4000000", "--workers", "1"});
  json blocker = json::parse(SmallScenario(1e6, "blocker"));
  blocker["sim"]["dt_out"] = 1000;
  const std::int64_t blocker_id = CreateRun(json{{"scenario", blocker}}.dump());
  const std::string scenario = json{{"scenario", json::parse(ChainScenario(20, 60))}}.dump();
  std::vector<std::int64_t> ids;
  for (int k = 0; k < 16; ++k) ids.push_back(CreateRun(scenario));
  const HttpResult cancelled = Http(port(), "DELETE", "/api/runs/" + std::to_string(blocker_id));
  ASSERT_EQ(cancelled.status, 202) << cancelled.body << " (the blocker is still running)";
  const json kept = WaitFinished(ids[0]);
  ASSERT_EQ(kept["status"], "completed");
  const std::string kept_path = "/api/runs/" + std::to_string(ids[0]) + "/samples?format=csv";
  const std::string kept_csv = Get(port(), kept_path).body;
  json run;  // the first that failed; every run ends before the deletion below
  for (std::size_t k = 1; k < ids.size(); ++k) {
    const json ended = WaitFinished(ids[k]);
    if (run.is_null() && ended["status"] == "failed") run = ended;
  }
  ASSERT_FALSE(run.is_null()) << "sixteen runs fit in the quota";
  EXPECT_EQ(run["status"], "failed");
  EXPECT_NE(run["error"].dump().find("storage"), std::string::npos) << run.dump();
  EXPECT_EQ(Get(port(), "/api/health").json()["status"], "degraded");
  // Reads go on, the stored run is as it was, and DELETE frees the space.
  EXPECT_EQ(Get(port(), kept_path).body, kept_csv);
  const HttpResult deleted = Http(port(), "DELETE", "/api/runs/" + run["id"].dump());
  EXPECT_EQ(deleted.status, 200) << deleted.body;
  EXPECT_EQ(deleted.body.find("sqlite"), std::string::npos);
  std::string status;
  for (int k = 0; k < 300 && status != "ok"; ++k) {
    status = Get(port(), "/api/health").json()["status"];
    std::this_thread::sleep_for(10ms);
  }
  EXPECT_EQ(status, "ok") << "health recovers once the deletion freed room";
}

// One scenario too large for the room the quota leaves is refused to its sender; the database
// still takes ordinary writes, so health stays ok and the next small run is stored.
TEST_F(ApiTest, OneRefusedLargeScenarioLeavesHealthOkWhileSmallRunsStillFit) {
  Start({"--max-db-bytes", "4000000"});
  json large = json::parse(SmallScenario(1));
  large["description"] = std::string(6'000'000, 'x');
  const HttpResult refused = Post(port(), "/api/runs", json{{"scenario", large}}.dump());
  ASSERT_EQ(refused.status, 507) << refused.body;
  EXPECT_EQ(refused.json()["error"]["code"], "insufficient_storage");
  const json health = Get(port(), "/api/health").json();
  EXPECT_EQ(health["status"], "ok") << health.dump();
  const std::int64_t id = CreateRun(json{{"scenario", json::parse(SmallScenario(1))}}.dump());
  EXPECT_EQ(WaitFinished(id)["status"], "completed");
  EXPECT_EQ(Get(port(), "/api/health").json()["status"], "ok");
}

TEST_F(ApiTest, HeadOfHealthIs200WithoutABody) {
  Start();
  const HttpResult r = Http(port(), "HEAD", "/api/health");
  EXPECT_EQ(r.status, 200);
  EXPECT_TRUE(r.body.empty());
  ASSERT_TRUE(r.headers.contains("content-length"));
  EXPECT_NE(r.headers.at("content-length"), "0");
}

TEST_F(ApiTest, EventsArePagedWithTheirTotal) {
  Start();
  const std::int64_t id =
      CreateRun(json{{"scenario", json::parse(SmallScenario(1000))}, {"mode", "live"}}.dump());
  for (int k = 0; k < 3; ++k) Post(port(), "/api/runs/1/control", R"({"cmd": "pause"})");
  Post(port(), "/api/runs/1/control", R"({"cmd": "stop"})");
  WaitFinished(id);
  const HttpResult all = Get(port(), "/api/runs/1/events");
  ASSERT_EQ(all.status, 200);
  const auto total = std::stoll(all.headers.at("x-total-count"));
  EXPECT_EQ(total, static_cast<long long>(all.json().size()));
  const HttpResult page = Get(port(), "/api/runs/1/events?limit=1&offset=1");
  EXPECT_EQ(page.json().size(), total > 1 ? 1u : 0u);
  EXPECT_EQ(page.headers.at("x-total-count"), all.headers.at("x-total-count"));
}

TEST_F(ApiTest, ACommandPastTheEventCapIsRefusedOverRestAndWebSocketAndAStopStillEndsTheRun) {
  // Four events a run: three commands, the fourth place kept for a stop.
  Start({"--max-events-per-run", "4"});
  const std::int64_t id =
      CreateRun(json{{"scenario", json::parse(SmallScenario(1e6))}, {"mode", "live"}}.dump());
  const std::string control = "/api/runs/" + std::to_string(id) + "/control";
  for (const double speed : {2.0, 3.0, 4.0}) {
    const HttpResult r = Post(port(), control, json{{"cmd", "speed"}, {"value", speed}}.dump());
    ASSERT_EQ(r.status, 202) << r.body;
  }
  const HttpResult refused = Post(port(), control, R"({"cmd": "speed", "value": 5})");
  EXPECT_EQ(refused.status, 409) << refused.body;
  EXPECT_EQ(refused.json()["error"]["code"], "too_many_events");
  EXPECT_NE(refused.body.find("--max-events-per-run 4"), std::string::npos) << refused.body;
  EXPECT_NE(refused.body.find("takes only stop"), std::string::npos) << refused.body;

  // The WebSocket is told the same, in an error message on its own connection.
  WsClient ws(port(), "/api/runs/" + std::to_string(id) + "/stream");
  ws.Send(R"({"cmd": "pause"})");
  std::optional<json> error;
  for (int k = 0; k < 500 && !error; ++k) {
    const auto message = ws.Read(5s);
    if (!message) break;
    if ((*message)["type"] == "error") error = message;
  }
  ASSERT_TRUE(error) << "no error message for a command past the cap";
  EXPECT_EQ((*error)["code"], "too_many_events") << error->dump();

  // Nothing was dropped silently: the three speeds and the stop are the run's events.
  const HttpResult stop = Post(port(), control, R"({"cmd": "stop"})");
  EXPECT_EQ(stop.status, 202) << stop.body;
  EXPECT_EQ(WaitFinished(id)["status"], "cancelled");
  const HttpResult events = Get(port(), "/api/runs/" + std::to_string(id) + "/events");
  ASSERT_EQ(events.status, 200) << events.body;
  ASSERT_EQ(events.json().size(), 4u) << events.body;
  EXPECT_EQ(events.json()[2]["params"]["value"], 4) << events.body;
  EXPECT_EQ(events.json()[3]["cmd"], "stop") << events.body;
}

TEST_F(ApiTest, AQueuedRunRefusesHeldCommandsPastTheEventCap) {
  // The one worker is busy with a long batch run, so the second run waits in the queue.
  Start({"--max-events-per-run", "3", "--workers", "1"});
  const std::int64_t busy =
      CreateRun(json{{"scenario", json::parse(ChainScenario(200, 24000))}}.dump());
  const std::int64_t id = CreateRun(json{{"scenario", json::parse(SmallScenario(1e6))}}.dump());
  const std::string control = "/api/runs/" + std::to_string(id) + "/control";
  EXPECT_EQ(Post(port(), control, R"({"cmd": "speed", "value": 2})").status, 202);
  EXPECT_EQ(Post(port(), control, R"({"cmd": "speed", "value": 3})").status, 202);
  const HttpResult refused = Post(port(), control, R"({"cmd": "speed", "value": 4})");
  EXPECT_EQ(refused.status, 409) << refused.body;
  EXPECT_EQ(refused.json()["error"]["code"], "too_many_events");
  EXPECT_EQ(Post(port(), control, R"({"cmd": "stop"})").status, 202) << "a stop always fits";
  Http(port(), "DELETE", "/api/runs/" + std::to_string(busy));
  EXPECT_EQ(WaitFinished(id)["status"], "cancelled");
}

// Sends a request on an open socket and reads until a whole small answer has come (or 3 s).
std::string Exchange(int fd, const std::string& request) {
  send(fd, request.data(), request.size(), MSG_NOSIGNAL);
  std::string got;
  char buffer[4096];
  const auto deadline = std::chrono::steady_clock::now() + 3s;
  while (got.find("}") == std::string::npos && std::chrono::steady_clock::now() < deadline) {
    const ssize_t n = recv(fd, buffer, sizeof buffer, MSG_DONTWAIT);
    if (n > 0) got.append(buffer, static_cast<std::size_t>(n));
    if (n == 0) break;
    std::this_thread::sleep_for(10ms);
  }
  return got;
}

TEST_F(ApiTest, AKeepAliveConnectionMayIdlePastTheRequestTimeout) {
  Start({"--request-timeout", "1", "--idle-timeout", "4"});
  const int fd = socket(AF_INET, SOCK_STREAM, 0);
  sockaddr_in address{};
  address.sin_family = AF_INET;
  address.sin_port = htons(port());
  address.sin_addr.s_addr = htonl(INADDR_LOOPBACK);
  ASSERT_EQ(connect(fd, reinterpret_cast<sockaddr*>(&address), sizeof address), 0);
  const std::string request = "GET /api/health HTTP/1.1\r\nHost: 127.0.0.1\r\n\r\n";
  EXPECT_NE(Exchange(fd, request).find("200 OK"), std::string::npos);
  // Idle for twice the request timeout, well within the idle timeout: still open.
  std::this_thread::sleep_for(2s);
  EXPECT_NE(Exchange(fd, request).find("200 OK"), std::string::npos) << "closed while idle";
  close(fd);
}

TEST_F(ApiTest, LargeRunsFinishedAndDeletedLeaveTheIdleServerTheirMemory) {
  Start();
  // Three 5·10⁴-robot rings (21 frames of 2 s): about 330 MB resident while two run; with the
  // freed heap kept per arena, 325 MB stayed after they were over, 73 MB without.
  const json scenario = {
      {"scenario", test_support::RingScenario(49999, test_support::OneMetreSpacing(50000))}};
  std::vector<std::int64_t> ids;
  for (int k = 0; k < 3; ++k) ids.push_back(CreateRun(scenario.dump()));
  // The list, not each run's row (which holds its whole scenario), until none is active.
  for (int k = 0; k < 1200; ++k) {
    const json runs = Get(port(), "/api/runs").json();
    if (std::ranges::all_of(runs["runs"],
                            [](const json& run) { return IsFinished(run.value("status", "")); })) {
      break;
    }
    std::this_thread::sleep_for(100ms);
  }
  for (const std::int64_t id : ids) {
    const HttpResult deleted = Http(port(), "DELETE", "/api/runs/" + std::to_string(id));
    EXPECT_EQ(deleted.status, 200) << deleted.body;
  }
  // The memory goes back once the last run has let go of it, a moment after its end is
  // stored: looked at until it has, or for 20 s. What stays is the process's own and the free
  // tops of the arenas of the threads that served the runs, which malloc_trim does not trim (at
  // most 64 MB each): 95–179 MB measured here under stress-ng, against 325 MB without the trim.
  constexpr long kBoundKiB = 200 * 1024;
  long resident = server_->ResidentKiB();
  for (int k = 0; k < 200 && resident >= kBoundKiB; ++k) {
    std::this_thread::sleep_for(100ms);
    resident = server_->ResidentKiB();
  }
  EXPECT_LT(resident, kBoundKiB) << "KiB resident with no run left";
}

}  // namespace
}  // namespace guk::apitest
