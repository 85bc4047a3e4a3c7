// GET /api/metrics and the request log: the counters move when a run is made and viewed, in the
// Prometheus text format; the log has one line per request and per run state change.

#include <signal.h>
#include <sys/wait.h>

#include <regex>

#include "tests/api/api_fixture.h"

namespace guk::apitest {
namespace {

using nlohmann::json;

// The value of one sample line `name{labels} value` (or `name value`); -1 when absent.
double Metric(const std::string& text, const std::string& series) {
  const std::size_t at = text.find("\n" + series + " ");
  if (at == std::string::npos) return -1;
  return std::stod(text.substr(at + series.size() + 2));
}

TEST_F(ApiTest, MetricsCountRunsRequestsAndViewers) {
  Start();
  const HttpResult first = Get(port(), "/api/metrics");
  ASSERT_EQ(first.status, 200);
  EXPECT_EQ(first.headers.at("content-type"), "text/plain; version=0.0.4; charset=utf-8");
  EXPECT_NE(first.body.find("# TYPE guk_runs gauge"), std::string::npos);
  EXPECT_EQ(Metric(first.body, "guk_runs{status=\"completed\"}"), 0);
  EXPECT_EQ(Metric(first.body, "guk_frames_sent_total"), 0);

  // A batch run that completes, and a live run watched for a few frames.
  const std::int64_t batch = CreateRun(json({{"scenario", json::parse(SmallScenario())}}).dump());
  WaitFinished(batch);
  const std::int64_t live =
      CreateRun(json({{"scenario", json::parse(SmallScenario(200))}, {"mode", "live"}}).dump());
  {
    WsClient ws(port(), "/api/runs/" + std::to_string(live) + "/stream?fps=30");
    int frames = 0;
    for (int k = 0; k < 200 && frames < 3; ++k) {
      const auto message = ws.Read(10s);
      ASSERT_TRUE(message.has_value());
      frames += (*message)["type"] == "frame";
    }
    const std::string watching = Get(port(), "/api/metrics").body;
    EXPECT_EQ(Metric(watching, "guk_viewers"), 1) << watching;
    EXPECT_GE(Metric(watching, "guk_frames_sent_total"), 3);
    EXPECT_EQ(Metric(watching, "guk_live_runs"), 1);
    ws.Send(R"({"cmd": "stop"})");
  }
  WaitFinished(live);

  const std::string after = Get(port(), "/api/metrics").body;
  EXPECT_EQ(Metric(after, "guk_runs{status=\"completed\"}"), 1) << after;
  EXPECT_EQ(Metric(after, "guk_runs{status=\"cancelled\"}") +
                Metric(after, "guk_runs{status=\"completed\"}"),
            2);
  EXPECT_GE(Metric(after, "guk_robot_samples_stored"), 21 * 2) << "21 frames × 2 robots at least";
  EXPECT_GE(Metric(after, "guk_frames_written_total"), 21);
  EXPECT_GT(Metric(after, "guk_database_bytes"), 0);
  EXPECT_GE(
      Metric(after, "guk_http_requests_total{route=\"/api/runs\",method=\"POST\",status=\"201\"}"),
      2);
  EXPECT_GE(
      Metric(after,
             "guk_http_requests_total{route=\"/api/runs/{id}\",method=\"GET\",status=\"200\"}"),
      1);
  EXPECT_GE(Metric(after, "guk_http_request_duration_seconds_count"), 4);
  EXPECT_EQ(Metric(after, "guk_http_request_duration_seconds_bucket{le=\"+Inf\"}"),
            Metric(after, "guk_http_request_duration_seconds_count"));
  // Viewer gone: the gauge is back at 0 (the session ends a moment after the close).
  double viewers = 1;
  for (int k = 0; k < 500 && viewers != 0; ++k) {
    viewers = Metric(Get(port(), "/api/metrics").body, "guk_viewers");
    if (viewers != 0) std::this_thread::sleep_for(10ms);
  }
  EXPECT_EQ(viewers, 0);
}

TEST_F(ApiTest, EveryAnswerHasARequestId) {
  Start();
  const HttpResult a = Get(port(), "/api/health");
  const HttpResult b = Get(port(), "/api/nope");
  ASSERT_TRUE(a.headers.contains("x-request-id"));
  ASSERT_TRUE(b.headers.contains("x-request-id"));
  EXPECT_NE(a.headers.at("x-request-id"), b.headers.at("x-request-id"));
}

// The server's stderr goes to a file here, so the log lines can be read.
TEST_F(ApiTest, TheLogHasALinePerRequestAndPerRunStateAsJson) {
  const fs::path log = dir_ / "server.log";
  const std::string command = "'" GUK_BINARY "' serve --port 0 --log-format json --db '" +
                              db().string() + "' --web '" + (dir_ / "web").string() + "' 2>'" +
                              log.string() + "'";
  // The fixture's server cannot redirect stderr; this one is started by a shell.
  const fs::path pid_file = dir_ / "server.pid";
  FILE* out = popen(("echo $$ >'" + pid_file.string() + "'; exec " + command).c_str(), "r");
  ASSERT_NE(out, nullptr);
  char line[512];
  unsigned short server_port = 0;
  while (server_port == 0 && std::fgets(line, sizeof line, out) != nullptr) {
    std::cmatch match;
    if (std::regex_search(line, match, std::regex(R"(listening on http://[^:]+:(\d+)/)"))) {
      server_port = static_cast<unsigned short>(std::stoi(match[1]));
    }
  }
  ASSERT_NE(server_port, 0);
  const HttpResult run = Post(server_port, "/api/runs?token=hidden",
                              json({{"scenario", json::parse(SmallScenario())}}).dump());
  ASSERT_EQ(run.status, 201);
  const std::int64_t id = run.json()["id"];
  for (int k = 0; k < 3000; ++k) {
    if (IsFinished(Get(server_port, "/api/runs/" + std::to_string(id)).json().value("status", "")))
      break;
    std::this_thread::sleep_for(10ms);
  }
  Get(server_port, "/api/nope");
  // The key of a query parameter is percent-decoded before it is read: this is the token too.
  Get(server_port, "/api/runs?limit=1&tok%65n=secret2&%74oken=secret3&tok%2=x");
  ::kill(static_cast<pid_t>(std::stol(ReadFile(pid_file))), SIGTERM);  // the shell became guk
  // pclose stops reading stdout before guk prints that it stops: a server killed by SIGPIPE
  // there skipped its shutdown, and with it the log line of a run ending at that moment.
  const int exit_status = pclose(out);
  EXPECT_TRUE(WIFEXITED(exit_status) && WEXITSTATUS(exit_status) == 0) << exit_status;

  bool post_line = false, missing_line = false, encoded_line = false, running = false,
       completed = false;
  std::istringstream lines(ReadFile(log));
  for (std::string text; std::getline(lines, text);) {
    const json entry = json::parse(text, nullptr, false);
    ASSERT_FALSE(entry.is_discarded()) << "not a JSON line: " << text;
    ASSERT_TRUE(entry.contains("time")) << text;
    if (entry["event"] == "request") {
      for (const char* key : {"request_id", "method", "path", "status", "bytes", "duration_ms"}) {
        EXPECT_TRUE(entry.contains(key)) << key << " in " << text;
      }
      if (entry["method"] == "POST" && entry["status"] == 201) {
        post_line = true;
        EXPECT_EQ(entry["path"], "/api/runs?token=***") << "a token in a URL is not logged";
        EXPECT_GT(entry["bytes"].get<int>(), 0);
      }
      missing_line = missing_line || (entry["path"] == "/api/nope" && entry["status"] == 404);
      encoded_line =
          encoded_line || entry["path"] == "/api/runs?limit=1&tok%65n=***&%74oken=***&tok%2=x";
    }
    if (entry["event"] == "run" && entry["run"] == id) {
      running = running || entry["status"] == "running";
      completed = completed || entry["status"] == "completed";
    }
  }
  EXPECT_TRUE(post_line && missing_line && encoded_line) << ReadFile(log);
  for (const char* secret : {"hidden", "secret2", "secret3"}) {
    EXPECT_EQ(ReadFile(log).find(secret), std::string::npos) << secret << " is in the log";
  }
  EXPECT_TRUE(running && completed) << ReadFile(log);
}

}  // namespace
}  // namespace guk::apitest
