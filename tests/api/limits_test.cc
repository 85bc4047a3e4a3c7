// Bad input of every class DESIGN §4 names: a clear 4xx JSON error (with a path where one
// applies), never a 5xx, a crash or a hang; and the web root served safely.

#include "tests/api/api_fixture.h"

namespace guk::apitest {
namespace {

using nlohmann::json;

TEST_F(ApiTest, AnOversizedBodyIs413) {
  Start({"--max-body", "1048576"});
  const std::string body(1048576 + 10, ' ');
  const HttpResult r = Post(port(), "/api/scenarios/validate", body);
  EXPECT_EQ(r.status, 413);
  EXPECT_EQ(r.json()["error"]["code"], "payload_too_large");
  EXPECT_EQ(Get(port(), "/api/health").status, 200) << "the server is still there";
}

TEST_F(ApiTest, TheDefaultBodyLimitIs16MiB) {
  Start();
  const HttpResult r = Post(port(), "/api/runs", std::string((16 << 20) + 1, ' '));
  EXPECT_EQ(r.status, 413);
  EXPECT_EQ(r.json()["error"]["code"], "payload_too_large");
}

TEST_F(ApiTest, AnOversizedHeaderIs431) {
  Start();
  const HttpResult r =
      Http(port(), "GET", "/api/health", "", {{"X-Padding", std::string(9000, 'a')}});
  EXPECT_EQ(r.status, 431);
  EXPECT_EQ(r.json()["error"]["code"], "header_too_large");
}

TEST_F(ApiTest, DeepAndBrokenJsonAre400WithWhere) {
  Start();
  const std::string deep = std::string(100, '[') + std::string(100, ']');
  const HttpResult too_deep = Post(port(), "/api/scenarios/validate", deep);
  EXPECT_EQ(too_deep.status, 400);
  EXPECT_EQ(too_deep.json()["error"]["code"], "json_too_deep");
  EXPECT_NE(too_deep.json()["error"]["message"].get<std::string>().find("64"), std::string::npos);

  const HttpResult broken = Post(port(), "/api/runs", "{\n  \"scenario\": {\"version\": 1,,}\n}");
  EXPECT_EQ(broken.status, 400);
  EXPECT_EQ(broken.json()["error"]["code"], "invalid_json");
  EXPECT_NE(broken.json()["error"]["message"].get<std::string>().find("line 2, column"),
            std::string::npos)
      << broken.body;
  EXPECT_EQ(Post(port(), "/api/runs", "").json()["error"]["code"], "invalid_json");
}

TEST_F(ApiTest, AnInvalidScenarioNamesThePath) {
  Start();
  json doc = json::parse(SmallScenario());
  doc["topology"]["leader"][0]["weight"] = -1;
  const HttpResult r = Post(port(), "/api/runs", json{{"scenario", doc}}.dump());
  EXPECT_EQ(r.status, 400);
  EXPECT_EQ(r.json()["error"]["code"], "invalid_scenario");
  EXPECT_EQ(r.json()["error"]["path"], "/scenario/topology/leader/0/weight");
  EXPECT_EQ(r.json()["error"]["errors"][0]["path"], "/scenario/topology/leader/0/weight");

  doc = json::parse(SmallScenario());
  doc["formation"]["h"][0][0] = "2*q";
  const HttpResult expr = Post(port(), "/api/runs", json{{"scenario", doc}}.dump());
  EXPECT_EQ(expr.json()["error"]["path"], "/scenario/formation/h/0/0");

  doc["formation"]["h"][0][0] = std::string(5000, '1');
  const HttpResult long_expr = Post(port(), "/api/runs", json{{"scenario", doc}}.dump());
  EXPECT_EQ(long_expr.status, 400);
  EXPECT_EQ(long_expr.json()["error"]["path"], "/scenario/formation/h/0/0");

  doc["formation"]["h"][0][0] = std::string(100, '(') + "1" + std::string(100, ')');
  EXPECT_EQ(Post(port(), "/api/runs", json{{"scenario", doc}}.dump()).status, 400);

  EXPECT_EQ(Post(port(), "/api/runs", R"({"scenario": "paper-fig3", "mode": "fast"})")
                .json()["error"]["path"],
            "/mode");
  EXPECT_EQ(Post(port(), "/api/runs", R"({"mode": "batch"})").json()["error"]["code"],
            "missing_scenario");
  EXPECT_EQ(Post(port(), "/api/runs", R"({"scenario": "paper-fig9"})").status, 400);
}

TEST_F(ApiTest, TooManyRobotsAndRobotFramesAreRefused) {
  Start({"--max-robots", "5", "--max-robot-frames", "1000"});
  const HttpResult robots =
      Post(port(), "/api/runs", json{{"scenario", json::parse(ChainScenario(6, 1))}}.dump());
  EXPECT_EQ(robots.status, 400);
  EXPECT_EQ(robots.json()["error"]["code"], "invalid_scenario");
  EXPECT_EQ(robots.json()["error"]["path"], "/scenario/robots/initial") << robots.body;

  const HttpResult frames =
      Post(port(), "/api/runs", json{{"scenario", json::parse(SmallScenario(1000))}}.dump());
  EXPECT_EQ(frames.status, 400);
  EXPECT_EQ(frames.json()["error"]["code"], "invalid_scenario");
}

TEST_F(ApiTest, StaticFilesWithMimeTypes) {
  Start();
  const HttpResult index = Get(port(), "/");
  EXPECT_EQ(index.status, 200);
  EXPECT_EQ(index.headers.at("content-type"), "text/html; charset=utf-8");
  EXPECT_EQ(index.body, ReadFile(dir_ / "web" / "index.html"));
  EXPECT_EQ(Get(port(), "/app.js").headers.at("content-type"), "text/javascript; charset=utf-8");
  EXPECT_EQ(Get(port(), "/lib.mjs").headers.at("content-type"), "text/javascript; charset=utf-8");
  EXPECT_EQ(Get(port(), "/style.css").headers.at("content-type"), "text/css; charset=utf-8");
  EXPECT_EQ(Get(port(), "/sub/").body, "sub page\n");
  EXPECT_EQ(Get(port(), "/st%79le.css").status, 200) << "percent-encoding is decoded";
  EXPECT_EQ(Get(port(), "/missing.js").status, 404);
  const HttpResult head = Http(port(), "HEAD", "/app.js");
  EXPECT_EQ(head.status, 200);
}

TEST_F(ApiTest, PathTraversalIsRefusedInEveryEncoding) {
  Start();
  for (const std::string target :
       {"/../secret.txt", "/%2e%2e/secret.txt", "/%2E%2E%2Fsecret.txt", "/..%2fsecret.txt",
        "/sub/..%2f..%2fsecret.txt", "/%252e%252e/secret.txt", "/%252e%252e%252fsecret.txt",
        "/index.html%00.png", "/%00", "/leak.txt", "/sub%5c..%5c..%5csecret.txt", "/%zz"}) {
    const HttpResult r = Get(port(), target);
    EXPECT_GE(r.status, 400) << target;
    EXPECT_LT(r.status, 500) << target;
    EXPECT_EQ(r.body.find("TOP SECRET"), std::string::npos) << target;
    EXPECT_TRUE(r.json().contains("error")) << target << ": " << r.body;
  }
  EXPECT_EQ(Get(port(), "/leak.txt").status, 403) << "a symlink out of the root";
  EXPECT_EQ(Get(port(), "/%2e%2e/secret.txt").status, 400);
}

TEST_F(ApiTest, ASlowLorisHeaderIsCutOff) {
  Start({"--request-timeout", "1"});
  // Half a request line, then nothing: the server closes the connection.
  const RawResult r = RawExchange(port(), "GET /api/health HTTP/1.1\r\nHost: x\r\nX-Slow:", 10s);
  EXPECT_TRUE(r.closed);
  EXPECT_EQ(r.received.find("200 OK"), std::string::npos);
  EXPECT_EQ(Get(port(), "/api/health").status, 200);
}

TEST_F(ApiTest, ExpectContinueIsAnswered) {
  Start();
  const RawResult r = RawExchange(
      port(),
      "POST /api/scenarios/validate HTTP/1.1\r\nHost: 127.0.0.1\r\nContent-Length: 2\r\n"
      "Content-Type: application/json\r\nExpect: 100-continue\r\n\r\n",
      500ms);
  EXPECT_EQ(r.received, "HTTP/1.1 100 Continue\r\n\r\n");
  EXPECT_FALSE(r.closed) << "the server waits for the body";
}

TEST_F(ApiTest, GarbageRequestsAre400) {
  Start();
  const RawResult r = RawExchange(port(), "NONSENSE\r\n\r\n", 5s);
  EXPECT_NE(r.received.find("400"), std::string::npos) << r.received;
  EXPECT_TRUE(r.closed);
  EXPECT_EQ(Get(port(), "/api/health").status, 200);
}

TEST_F(ApiTest, AnOversizedWebSocketMessageClosesTheStreamNotTheServer) {
  Start({"--max-ws-message", "1024"});
  const std::int64_t id =
      CreateRun(json{{"scenario", json::parse(SmallScenario(1000))}, {"mode", "live"}}.dump());
  WsClient ws(port(), "/api/runs/" + std::to_string(id) + "/stream");
  ws.Send(R"({"cmd": "set", "alpha": 1, "pad": ")" + std::string(4096, 'x') + "\"}");
  bool closed = false;
  for (int k = 0; k < 200 && !closed; ++k) closed = !ws.Read(50ms) && !ws.open();
  EXPECT_TRUE(closed);
  EXPECT_EQ(Get(port(), "/api/health").status, 200);
  Http(port(), "DELETE", "/api/runs/" + std::to_string(id));
}

}  // namespace
}  // namespace guk::apitest

namespace guk::apitest {
namespace {

TEST(ServeArgs, BadOptionsExitWithStatus2) {
  for (const char* args :
       {"--port 99999", "--bogus 1", "--workers 0", "--workers 100000", "--request-timeout x"}) {
    const std::string command = "'" GUK_BINARY "' serve " + std::string(args) + " >/dev/null 2>&1";
    const int status = std::system(command.c_str());
    EXPECT_EQ(WEXITSTATUS(status), 2) << args;
  }
}

}  // namespace
}  // namespace guk::apitest
