// Access control against the real `guk serve`: the token on changes and, with --token-reads, on
// reads (in the URL only on a GET); JSON-only bodies; the Host check against DNS rebinding and
// the Origin check against pages the server did not send; the warning for a non-loopback
// address without a token.

#include <cstdio>

#include "tests/api/api_fixture.h"

namespace guk::apitest {
namespace {

using nlohmann::json;

constexpr const char* kToken = "s3cret-token";

HttpResult AuthedPost(unsigned short port, const std::string& target, const std::string& body,
                      const std::string& token) {
  return Http(port, "POST", target, body,
              {{"Content-Type", "application/json"}, {"Authorization", "Bearer " + token}});
}

// A WebSocket handshake written by hand, so that its Origin and Host are ours to choose.
std::string Handshake(unsigned short port, const std::string& target, const std::string& origin) {
  return "GET " + target + " HTTP/1.1\r\nHost: 127.0.0.1:" + std::to_string(port) +
         "\r\nUpgrade: websocket\r\nConnection: Upgrade\r\nSec-WebSocket-Version: 13\r\n"
         "Sec-WebSocket-Key: dGhlIHNhbXBsZSBub25jZQ==\r\n" +
         (origin.empty() ? "" : "Origin: " + origin + "\r\n") + "\r\n";
}

// A POST as a page of `origin` sends it to this server at 127.0.0.1:PORT.
HttpResult PostFrom(unsigned short port, const std::string& target, const std::string& body,
                    const std::string& origin) {
  return Http(port, "POST", target, body,
              {{"Content-Type", "application/json"},
               {"Host", "127.0.0.1:" + std::to_string(port)},
               {"Origin", origin}});
}

int StatusOf(const std::string& raw) {
  return raw.size() > 12 ? std::atoi(raw.substr(9, 3).c_str()) : 0;
}

TEST_F(ApiTest, WithATokenEveryChangeNeedsIt) {
  Start({"--token", kToken});
  const HttpResult none =
      Post(port(), "/api/runs", json({{"scenario", json::parse(SmallScenario())}}).dump());
  EXPECT_EQ(none.status, 401);
  EXPECT_EQ(none.json()["error"]["code"], "unauthorized");
  EXPECT_EQ(none.headers.at("www-authenticate"), "Bearer realm=\"guk\"");
  const std::string body = json({{"scenario", json::parse(SmallScenario())}}).dump();
  const HttpResult wrong = AuthedPost(port(), "/api/runs", body, "s3cret-tokem");
  EXPECT_EQ(wrong.status, 401);
  EXPECT_NE(wrong.json()["error"]["message"].get<std::string>().find("wrong"), std::string::npos);
  EXPECT_EQ(AuthedPost(port(), "/api/runs", body, std::string(kToken) + "x").status, 401);
  const HttpResult right = AuthedPost(port(), "/api/runs", body, kToken);
  ASSERT_EQ(right.status, 201) << right.body;
  const std::string run = "/api/runs/" + std::to_string(right.json()["id"].get<int>());
  // Reads stay open without --token-reads.
  EXPECT_EQ(Get(port(), run).status, 200);
  EXPECT_EQ(Get(port(), "/api/runs").status, 200);
  WaitFinished(right.json()["id"].get<std::int64_t>());
  EXPECT_EQ(Http(port(), "DELETE", run).status, 401);
  EXPECT_EQ(Get(port(), run).status, 200) << "a refused DELETE deletes nothing";
  EXPECT_EQ(
      Http(port(), "DELETE", run, "", {{"Authorization", std::string("bearer ") + kToken}}).status,
      200);
}

TEST_F(ApiTest, TokenReadsCoverTheApiButNotHealthOrThePage) {
  Start({"--token", kToken, "--token-reads"});
  EXPECT_EQ(Get(port(), "/api/runs").status, 401);
  EXPECT_EQ(Get(port(), "/api/presets").status, 401);
  EXPECT_EQ(
      Http(port(), "GET", "/api/runs", "", {{"Authorization", std::string("Bearer ") + kToken}})
          .status,
      200);
  EXPECT_EQ(Get(port(), std::string("/api/runs?token=") + kToken).status, 200);
  // The container's health check and the page that asks for the token stay reachable.
  EXPECT_EQ(Get(port(), "/api/health").status, 200);
  EXPECT_EQ(Get(port(), "/").status, 200);
}

TEST_F(ApiTest, AWebSocketNeedsTheTokenInItsUrl) {
  Start({"--token", kToken});
  const std::string body =
      json({{"scenario", json::parse(SmallScenario(200))}, {"mode", "live"}}).dump();
  const HttpResult created = AuthedPost(port(), "/api/runs", body, kToken);
  ASSERT_EQ(created.status, 201) << created.body;
  const std::string stream =
      "/api/runs/" + std::to_string(created.json()["id"].get<int>()) + "/stream";
  EXPECT_EQ(WsHandshakeStatus(port(), stream), 401);
  EXPECT_EQ(WsHandshakeStatus(port(), stream + "?token=wrong"), 401);
  WsClient ws(port(), stream + "?fps=10&token=" + kToken);
  const auto hello = ws.Read(10s);
  ASSERT_TRUE(hello.has_value());
  EXPECT_EQ((*hello)["type"], "hello");
  ws.Send(R"({"cmd": "stop"})");
  WaitFinished(created.json()["id"].get<std::int64_t>());
}

TEST_F(ApiTest, APostBodyMustBeJson) {
  Start();
  const std::string body = SmallScenario();
  const HttpResult form = Http(port(), "POST", "/api/scenarios", "version=1",
                               {{"Content-Type", "application/x-www-form-urlencoded"}});
  EXPECT_EQ(form.status, 415);
  EXPECT_EQ(form.json()["error"]["code"], "unsupported_media_type");
  EXPECT_NE(
      form.json()["error"]["message"].get<std::string>().find("application/x-www-form-urlencoded"),
      std::string::npos);
  EXPECT_EQ(Http(port(), "POST", "/api/scenarios", body, {{"Content-Type", "text/plain"}}).status,
            415);
  EXPECT_EQ(Http(port(), "POST", "/api/scenarios", body).status, 415) << "no Content-Type at all";
  EXPECT_EQ(Http(port(), "POST", "/api/scenarios", body,
                 {{"Content-Type", "Application/JSON; charset=utf-8"}})
                .status,
            201);
  EXPECT_EQ(Get(port(), "/api/scenarios").json()["total"], 1) << "only the JSON one was stored";
}

TEST_F(ApiTest, AForeignHostIsRefusedAgainstDnsRebinding) {
  Start();
  const HttpResult evil = Http(port(), "GET", "/api/runs", "", {{"Host", "evil.example"}});
  EXPECT_EQ(evil.status, 421);
  EXPECT_EQ(evil.json()["error"]["code"], "host_not_allowed");
  EXPECT_EQ(Http(port(), "GET", "/", "", {{"Host", "evil.example:8080"}}).status, 421);
  for (const char* ok :
       {"localhost", "LOCALHOST:8080", "127.0.0.1", "[::1]:8080", "app.localhost"}) {
    EXPECT_EQ(Http(port(), "GET", "/api/health", "", {{"Host", ok}}).status, 200) << ok;
  }
}

TEST_F(ApiTest, AllowedHostsAreAccepted) {
  Start({"--allowed-hosts", "guk.lab.example,.cluster.local"});
  EXPECT_EQ(Http(port(), "GET", "/api/health", "", {{"Host", "guk.lab.example:8080"}}).status, 200);
  EXPECT_EQ(Http(port(), "GET", "/api/health", "", {{"Host", "node1.cluster.local"}}).status, 200);
  EXPECT_EQ(Http(port(), "GET", "/api/health", "", {{"Host", "evil.example"}}).status, 421);
}

TEST_F(ApiTest, AnotherSitesPageCannotOpenAStreamOrChangeAnything) {
  Start();
  const HttpResult created =
      Post(port(), "/api/runs",
           json({{"scenario", json::parse(SmallScenario(200))}, {"mode", "live"}}).dump());
  ASSERT_EQ(created.status, 201) << created.body;
  const std::string stream =
      "/api/runs/" + std::to_string(created.json()["id"].get<int>()) + "/stream";
  const RawResult evil = RawExchange(port(), Handshake(port(), stream, "http://evil.example"), 5s);
  EXPECT_EQ(StatusOf(evil.received), 403) << evil.received;
  EXPECT_NE(evil.received.find("origin_not_allowed"), std::string::npos);
  EXPECT_EQ(StatusOf(RawExchange(port(), Handshake(port(), stream, "null"), 5s).received), 403);
  const std::string own = "http://127.0.0.1:" + std::to_string(port());
  EXPECT_EQ(StatusOf(RawExchange(port(), Handshake(port(), stream, own), 2s).received), 101);
  EXPECT_EQ(StatusOf(RawExchange(port(), Handshake(port(), stream, ""), 2s).received), 101)
      << "a script sends no Origin";
  const HttpResult post =
      PostFrom(port(), "/api/scenarios", SmallScenario(), "http://evil.example");
  EXPECT_EQ(post.status, 403);
  EXPECT_EQ(PostFrom(port(), "/api/scenarios", SmallScenario(), own).status, 201);
  EXPECT_EQ(
      Post(port(), "/api/runs/" + std::to_string(created.json()["id"].get<int>()) + "/control",
           R"({"cmd": "stop"})")
              .status /
          100,
      2);
}

TEST_F(ApiTest, OnlyThePagesOfThisServersOwnOriginMayStreamOrChange) {
  Start();
  const HttpResult created =
      Post(port(), "/api/runs",
           json({{"scenario", json::parse(SmallScenario(200))}, {"mode", "live"}}).dump());
  ASSERT_EQ(created.status, 201) << created.body;
  const std::string run = "/api/runs/" + std::to_string(created.json()["id"].get<int>());
  const std::string own = "http://127.0.0.1:" + std::to_string(port());
  // Pages on an IP address, on another loopback port, under another name for this machine or
  // over another scheme are other sites: none of them may open the stream or stop the run.
  for (const std::string& other :
       {std::string("http://203.0.113.5"), std::string("http://127.0.0.1:1"),
        "http://localhost:" + std::to_string(port()), "https://127.0.0.1:" + std::to_string(port()),
        std::string("http://[::1]"), own + "/page", std::string("null")}) {
    SCOPED_TRACE(other);
    const RawResult stream = RawExchange(port(), Handshake(port(), run + "/stream", other), 5s);
    EXPECT_EQ(StatusOf(stream.received), 403) << stream.received;
    EXPECT_NE(stream.received.find("origin_not_allowed"), std::string::npos);
    const HttpResult stop = PostFrom(port(), run + "/control", R"({"cmd": "stop"})", other);
    EXPECT_EQ(stop.status, 403) << stop.body;
  }
  for (const char* other : {"https://8.8.8.8:8443", "http://[2001:db8::1]", "http://10.0.0.5"}) {
    const HttpResult post = PostFrom(port(), "/api/scenarios", SmallScenario(), other);
    EXPECT_EQ(post.status, 403) << other;
    EXPECT_NE(post.json()["error"]["message"].get<std::string>().find(
                  std::string("--allowed-origins ") + other),
              std::string::npos)
        << post.body;
  }
  EXPECT_EQ(Get(port(), "/api/scenarios").json()["total"], 0) << "no foreign POST stored one";
  EXPECT_EQ(Get(port(), run).json()["status"], "running") << "no foreign page stopped the run";
  // The page this server sent, as a browser names it (host in any case, the default port 80
  // written out or not).
  EXPECT_EQ(StatusOf(RawExchange(port(), Handshake(port(), run + "/stream", own), 2s).received),
            101);
  EXPECT_EQ(PostFrom(port(), "/api/scenarios", SmallScenario(), own).status, 201);
  EXPECT_EQ(Http(port(), "POST", "/api/scenarios", SmallScenario(),
                 {{"Content-Type", "application/json"},
                  {"Host", "LocalHost"},
                  {"Origin", "http://localhost:80"}})
                .status,
            201);
  EXPECT_EQ(PostFrom(port(), run + "/control", R"({"cmd": "stop"})", own).status / 100, 2);
  EXPECT_EQ(WaitFinished(created.json()["id"].get<std::int64_t>())["status"], "cancelled");
}

TEST_F(ApiTest, AllowedOriginsMayStreamAndChangeToo) {
  Start({"--allowed-origins", "https://guk.lab.example, http://10.0.0.5:8080"});
  EXPECT_EQ(PostFrom(port(), "/api/scenarios", SmallScenario(), "https://guk.lab.example").status,
            201);
  EXPECT_EQ(
      PostFrom(port(), "/api/scenarios", SmallScenario(), "https://GUK.lab.example:443").status,
      201)
      << "the same origin written with the default port";
  EXPECT_EQ(PostFrom(port(), "/api/scenarios", SmallScenario(), "http://10.0.0.5:8080").status,
            201);
  for (const char* other : {"http://guk.lab.example", "https://a.guk.lab.example",
                            "https://guk.lab.example:8443", "http://10.0.0.5"}) {
    EXPECT_EQ(PostFrom(port(), "/api/scenarios", SmallScenario(), other).status, 403) << other;
  }
  EXPECT_EQ(
      StatusOf(
          RawExchange(port(), Handshake(port(), "/api/runs/1/stream", "http://10.0.0.5:8080"), 2s)
              .received),
      404)
      << "past the Origin check (no run 1)";
}

TEST_F(ApiTest, ATokenInTheUrlIsTakenOnlyOnAGet) {
  Start({"--token", kToken});
  const std::string body = json({{"scenario", json::parse(SmallScenario())}}).dump();
  const HttpResult post = Post(port(), std::string("/api/runs?token=") + kToken, body);
  EXPECT_EQ(post.status, 401);
  EXPECT_EQ(post.headers.at("www-authenticate"), "Bearer realm=\"guk\"");
  EXPECT_NE(post.json()["error"]["message"].get<std::string>().find(
                "?token= is taken only on a GET (a WebSocket, a download link); a POST sends the "
                "token as Authorization: Bearer TOKEN"),
            std::string::npos)
      << post.body;
  EXPECT_EQ(Post(port(), std::string("/api/runs?tok%65n=") + kToken, body).status, 401)
      << "the key decoded";
  EXPECT_EQ(Get(port(), "/api/runs").json()["total"], 0);
  const HttpResult created = AuthedPost(port(), "/api/runs", body, kToken);
  ASSERT_EQ(created.status, 201) << created.body;
  const std::int64_t id = created.json()["id"];
  const std::string run = "/api/runs/" + std::to_string(id);
  WaitFinished(id);
  EXPECT_EQ(Http(port(), "DELETE", run + "?token=" + kToken).status, 401);
  EXPECT_EQ(Get(port(), run).status, 200) << "the refused DELETE deleted nothing";
  // A GET takes it: a download link, and a WebSocket under either spelling of the key.
  EXPECT_EQ(Get(port(), run + "/samples?format=csv&token=" + kToken).status, 200);
  WsClient ws(port(), run + "/stream?tok%65n=" + kToken);
  EXPECT_EQ(ws.Read(10s).value_or(json())["type"], "hello");
}

TEST_F(ApiTest, ANonLoopbackAddressWithoutATokenIsWarnedAbout) {
  // The warning is printed before the server serves; `timeout` ends it.
  const std::string command = "timeout 3 '" GUK_BINARY "' serve --host 0.0.0.0 --port 0 --db '" +
                              db().string() + "' --web '" + (dir_ / "web").string() + "' 2>&1";
  FILE* out = popen(command.c_str(), "r");
  ASSERT_NE(out, nullptr);
  std::string text;
  char buffer[512];
  while (std::fgets(buffer, sizeof buffer, out) != nullptr) text += buffer;
  pclose(out);
  EXPECT_NE(text.find("warning: listening on 0.0.0.0, which is not a loopback address, without a "
                      "token"),
            std::string::npos)
      << text;

  const std::string with_token = "timeout 3 '" GUK_BINARY "' serve --host 0.0.0.0 --port 0 --db '" +
                                 db().string() + "' --token t 2>&1";
  out = popen(with_token.c_str(), "r");
  ASSERT_NE(out, nullptr);
  text.clear();
  while (std::fgets(buffer, sizeof buffer, out) != nullptr) text += buffer;
  pclose(out);
  EXPECT_NE(text.find("listening on"), std::string::npos) << text;
  EXPECT_EQ(text.find("warning"), std::string::npos) << text;
}

}  // namespace
}  // namespace guk::apitest
