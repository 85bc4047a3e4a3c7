// The hostile battery (issue 8 "What must hold"): inputs sent to hurt the server, one row each,
// every one answered with a clear 4xx (a path, or a line and column, where one applies) while
// the server stays up, /api/health answers in under a second and the stored runs stay as they
// were. A finding of the issue gets its row here, so that it stays fixed.

#include <regex>
#include <sstream>

#include "tests/api/api_fixture.h"
#include "tests/support/cycle_scenario.h"

namespace guk::apitest {
namespace {

using nlohmann::json;

struct HostileCase {
  std::string name;
  std::string method;
  std::string target;
  std::string body;
  int status;
  std::string code;
  std::string message_part;  // a piece the error message must contain
  std::string path = "-";    // the error's path; "-": not checked
  std::vector<std::pair<std::string, std::string>> headers = {};
};

// A scenario for runs with `edit` applied (a JSON pointer and the value it gets).
std::string Edited(const std::string& pointer, const json& value) {
  json doc = json::parse(SmallScenario());
  doc[json::json_pointer(pointer)] = value;
  return json{{"scenario", doc}}.dump();
}

// Two edges of 1e308 into robot 1 of a cycle: the weights robot 1 hears add up past the largest
// double (the eigenvalue iteration on them did not converge and left a run `running` for good).
std::string HugeWeights() {
  return json{{"scenario", test_support::CycleScenarioDocument(1e308)}}.dump();
}

std::vector<HostileCase> HostileCases() {
  const std::string overflow_run = R"({"scenario": "paper-fig6", "speed": 1e400})";
  json many_robots = json::parse(SmallScenario());
  many_robots["robots"]["initial"] = {
      {"generator", {{"kind", "circle"}, {"followers", 1999999}, {"radius", 5}}}};
  many_robots.erase("topology");
  many_robots["formation"]["h"] = {{"generator", {{"kind", "circle"}, {"radius", 2}}}};
  return {
      // Finding 1: numbers no double holds.
      {"a number too large for a double in a run", "POST", "/api/runs", overflow_run, 400,
       "invalid_json", "line 1, column"},
      {"a number too large for a double in a scenario", "POST", "/api/scenarios",
       R"({"name": "x", "scenario": {"version": 1e400}})", 400, "invalid_json", "number overflow"},
      {"a bare 1e400 to validate", "POST", "/api/scenarios/validate", "1e400", 400, "invalid_json",
       "line 1, column"},
      {"-1e400 in a sweep", "POST", "/api/sweeps",
       R"({"scenario": "paper-fig6", "points": [{"alpha": -1e400}]})", 400, "invalid_json",
       "number overflow"},
      {"1e400 as a control command", "POST", "/api/runs/1/control",
       R"({"cmd": "speed", "value": 1e400})", 400, "invalid_json", "number overflow"},
      // Malformed, truncated and deep JSON.
      {"truncated JSON", "POST", "/api/runs", R"({"scenario": {"version": 1, "robots": )", 400,
       "invalid_json", "line 1, column"},
      {"a trailing comma", "POST", "/api/scenarios/validate", "{\n\"version\": 1,\n}", 400,
       "invalid_json", "line 3, column"},
      {"not JSON at all", "POST", "/api/runs", "scenario=paper-fig3", 400, "invalid_json",
       "line 1"},
      {"10^5-deep nesting", "POST", "/api/runs",
       std::string(100000, '[') + std::string(100000, ']'), 400, "json_too_deep", "64"},
      {"10^5-deep objects", "POST", "/api/scenarios/validate",
       [] {
         std::string s;
         for (int k = 0; k < 100000; ++k) s += "{\"a\":";
         return s + "1" + std::string(100000, '}');
       }(),
       400, "json_too_deep", "64"},
      {"an empty body", "POST", "/api/runs", "", 400, "invalid_json", "JSON body"},
      // Classified by the parser's code: broken JSON quoting the too-deep message is invalid.
      {"broken JSON that quotes nesting deeper", "POST", "/api/scenarios/validate",
       "[\"JSON nesting deeper than 64 levels\x01\"]", 400, "invalid_json", "nesting deeper"},
      // Sizes.
      {"a 64 MiB body", "POST", "/api/runs", std::string(std::size_t{64} << 20, ' '), 413,
       "payload_too_large", "16777216"},
      {"200 KB of headers",
       "GET",
       "/api/health",
       "",
       431,
       "header_too_large",
       "8192",
       "-",
       {{"X-Pad-1", std::string(50000, 'a')},
        {"X-Pad-2", std::string(50000, 'b')},
        {"X-Pad-3", std::string(50000, 'c')},
        {"X-Pad-4", std::string(50000, 'd')}}},
      // Expressions.
      {"a 20 000-character expression", "POST", "/api/runs",
       Edited("/formation/h/0/0", std::string(20000, '1')), 400, "invalid_scenario", "4096",
       "/scenario/formation/h/0/0"},
      {"an expression nested 10^4 deep", "POST", "/api/runs",
       Edited("/formation/h/0/1", std::string(3000, '(') + "t" + std::string(3000, ')')), 400,
       "invalid_scenario", "", "/scenario/formation/h/0/1"},
      {"an unknown name in an expression", "POST", "/api/runs", Edited("/formation/h/0/0", "2*q"),
       400, "invalid_scenario", "unknown name 'q'", "/scenario/formation/h/0/0"},
      {"an unknown function in the leader path", "POST", "/api/runs",
       Edited("/leader/q/1", "gamma(t)"), 400, "invalid_scenario", "gamma", "/scenario/leader/q/1"},
      // Sizes of the simulation.
      {"2·10^6 robots", "POST", "/api/runs", json{{"scenario", many_robots}}.dump(), 400,
       "invalid_scenario", "limit", "/scenario/robots/initial/generator/followers"},
      {"10^12 samples", "POST", "/api/runs", Edited("/sim/t_end", 1e11), 400, "invalid_scenario",
       "robot-frames", "/scenario/sim"},
      // Numbers out of their domain.
      {"a zero dt_out", "POST", "/api/runs", Edited("/sim/dt_out", 0), 400, "invalid_scenario",
       "must be > 0", "/scenario/sim/dt_out"},
      {"a negative control_dt", "POST", "/api/runs", Edited("/sim/control_dt", -0.01), 400,
       "invalid_scenario", "must be > 0", "/scenario/sim/control_dt"},
      {"a zero mass", "POST", "/api/runs", Edited("/robots/params", json{{"m", 0}}), 400,
       "invalid_scenario", "must be > 0", "/scenario/robots/params/m"},
      {"a negative mass of one robot", "POST", "/api/runs", Edited("/robots/initial/1/m", -1), 400,
       "invalid_scenario", "must be > 0", "/scenario/robots/initial/1/m"},
      {"a negative leader weight", "POST", "/api/runs", Edited("/topology/leader/0/weight", -1),
       400, "invalid_scenario", "must be > 0", "/scenario/topology/leader/0/weight"},
      {"two weights of 1e308 into one robot", "POST", "/api/runs", HugeWeights(), 400,
       "invalid_scenario", "add up to more than the largest double",
       "/scenario/topology/edges/1/weight"},
      {"a negative gain", "POST", "/api/runs", Edited("/gains/alpha", -4), 400, "invalid_scenario",
       "must be > 0", "/scenario/gains/alpha"},
      {"a zero gamma", "POST", "/api/runs", Edited("/gains/gamma2", 0), 400, "invalid_scenario",
       "must be > 0", "/scenario/gains/gamma2"},
      {"a string for a number", "POST", "/api/runs", Edited("/gains/beta", "0.5"), 400,
       "invalid_scenario", "number", "/scenario/gains/beta"},
      {"a misspelt field of a run", "POST", "/api/runs",
       R"({"scenario": "paper-fig3", "mdoe": "live"})", 400, "invalid_request",
       "unknown key, valid: scenario, preset, scenario_id, replay_of, mode, speed, name", "/mdoe"},
      {"a name that is not a string", "POST", "/api/runs",
       R"({"scenario": "paper-fig3", "name": 5})", 400, "invalid_request",
       "must be a string, got number 5", "/name"},
      {"a misspelt field of a trajectory", "POST", "/api/scenarios/trajectory",
       R"({"scenario": "paper-fig3", "sample": 5})", 400, "invalid_request",
       "unknown key, valid: scenario, preset, scenario_id, from, to, samples, formation",
       "/sample"},
      {"a string for the speed", "POST", "/api/runs", R"({"scenario": "paper-fig3", "speed": "2"})",
       400, "invalid_request", "[0.001, 1000]", "/speed"},
      {"a robot id out of range", "POST", "/api/runs",
       Edited("/topology/edges", json::array({{{"from", 99}, {"to", 1}, {"weight", 1}}})), 400,
       "invalid_scenario", "99", "/scenario/topology/edges/0/from"},
      // Ids and parameters out of range.
      {"run id 0", "GET", "/api/runs/0", "", 404, "not_found", "no run"},
      {"a negative run id", "DELETE", "/api/runs/-1", "", 404, "not_found", "no run"},
      {"a run id past int64", "GET", "/api/runs/99999999999999999999999", "", 404, "not_found",
       "no run"},
      {"a run id that is a word", "GET", "/api/runs/abc/samples", "", 404, "not_found", "no run"},
      {"a scenario id out of range", "POST", "/api/runs", R"({"scenario_id": 1e30})", 400,
       "invalid_request", "saved scenario", "/scenario_id"},
      {"a string for a limit", "GET", "/api/runs?limit=ten", "", 400, "invalid_parameter", "limit",
       "?limit"},
      {"stride 0", "GET", "/api/runs/1/samples?stride=0", "", 400, "invalid_parameter", "stride",
       "?stride"},
      {"from not a number", "GET", "/api/runs/1/samples?from=soon", "", 400, "invalid_parameter",
       "from", "?from"},
      // Finding 6: from/to do not skip the samples row cap.
      {"from=-1e300 past the row cap", "GET", "/api/runs/1/samples?format=csv&from=-1e300", "", 413,
       "too_many_samples", "rows", "?stride"},
      {"from and to around everything", "GET", "/api/runs/1/samples?from=-1e300&to=1e300", "", 413,
       "too_many_samples", "rows", "?stride"},
      {"an events page of 0", "GET", "/api/runs/1/events?limit=0", "", 400, "invalid_parameter",
       "limit", "?limit"},
      // Path traversal, every encoding.
      {"dot-dot", "GET", "/../secret.txt", "", 400, "bad_path", ""},
      {"percent-encoded dot-dot", "GET", "/%2e%2e/secret.txt", "", 400, "bad_path", ""},
      {"upper-case percent dot-dot", "GET", "/%2E%2E/%2E%2E/etc/passwd", "", 400, "bad_path", ""},
      {"an encoded slash", "GET", "/..%2fsecret.txt", "", 400, "bad_path", ""},
      {"a backslash", "GET", "/..%5csecret.txt", "", 400, "bad_path", ""},
      {"a NUL byte", "GET", "/index.html%00.js", "", 400, "bad_path", ""},
      {"double encoding", "GET", "/%252e%252e/secret.txt", "", 404, "not_found", ""},
      {"overlong UTF-8 dots", "GET", "/%c0%ae%c0%ae/secret.txt", "", 404, "not_found", ""},
      {"a broken escape", "GET", "/%zz", "", 400, "bad_path", ""},
      {"a symlink out of the root", "GET", "/leak.txt", "", 403, "forbidden", ""},
      // Routes and methods.
      {"an unknown route", "GET", "/api/nothing/here", "", 404, "not_found", "/api/nothing/here"},
      {"an unknown method on the API", "PUT", "/api/health", "", 405, "method_not_allowed",
       "allowed: GET"},
      {"DELETE on a file", "DELETE", "/index.html", "", 405, "method_not_allowed", "GET or HEAD"},
      {"a stream without an upgrade", "GET", "/api/runs/1/stream", "", 426, "upgrade_required",
       "WebSocket"},
      // Pages of other origins: an IP address or another loopback port is not this server.
      {"a POST from a page on an IP address",
       "POST",
       "/api/scenarios",
       SmallScenario(),
       403,
       "origin_not_allowed",
       "--allowed-origins http://203.0.113.5",
       "-",
       {{"Origin", "http://203.0.113.5"}}},
      {"a POST from an https page on an IP address and port",
       "POST",
       "/api/scenarios",
       SmallScenario(),
       403,
       "origin_not_allowed",
       "--allowed-origins https://8.8.8.8:8443",
       "-",
       {{"Origin", "https://8.8.8.8:8443"}}},
      {"a POST from a page on an IPv6 address",
       "POST",
       "/api/scenarios",
       SmallScenario(),
       403,
       "origin_not_allowed",
       "--allowed-origins http://[2001:db8::1]",
       "-",
       {{"Origin", "http://[2001:db8::1]"}}},
      {"a DELETE from a page on another loopback port",
       "DELETE",
       "/api/runs/1",
       "",
       403,
       "origin_not_allowed",
       "own origin (http://127.0.0.1)",
       "-",
       {{"Origin", "http://127.0.0.1:1"}}},
      {"a stop from a page on localhost",
       "POST",
       "/api/runs/1/control",
       R"({"cmd": "stop"})",
       403,
       "origin_not_allowed",
       "",
       "-",
       {{"Origin", "http://localhost"}}},
  };
}

// Raw bytes for what a well-behaved client library cannot send.
struct RawCase {
  std::string name;
  std::string bytes;
  std::string status_line;  // e.g. "HTTP/1.1 400"
  std::string body_part;
};

std::vector<RawCase> RawCases() {
  std::string extensions =
      "POST /api/scenarios/validate HTTP/1.1\r\nHost: 127.0.0.1\r\nContent-Type: "
      "application/json\r\n"
      "Transfer-Encoding: chunked\r\n\r\n";
  for (int k = 0; k < 200; ++k) extensions += "1;" + std::string(100, 'e') + "\r\n{\r\n";
  const std::string trailer =
      "POST /api/scenarios/validate HTTP/1.1\r\nHost: 127.0.0.1\r\nContent-Type: "
      "application/json\r\n"
      "Transfer-Encoding: chunked\r\n\r\n2\r\n{}\r\n0\r\nX-T: " +
      std::string(200000, 't') + "\r\n\r\n";
  return {
      // Finding 9: framing that could smuggle a second request.
      {"Transfer-Encoding: gzip",
       "POST /api/runs HTTP/1.1\r\nHost: 127.0.0.1\r\nContent-Type: "
       "application/json\r\nTransfer-Encoding: gzip\r\n"
       "\r\nGET /api/runs HTTP/1.1\r\nHost: 127.0.0.1\r\nContent-Type: application/json\r\n\r\n",
       "HTTP/1.1 501", "gzip"},
      {"chunked twice",
       "POST /api/runs HTTP/1.1\r\nHost: 127.0.0.1\r\nContent-Type: "
       "application/json\r\nTransfer-Encoding: chunked, chunked"
       "\r\n\r\n0\r\n\r\n",
       "HTTP/1.1 400", "chunked 2 times"},
      {"chunked in two fields",
       "POST /api/runs HTTP/1.1\r\nHost: 127.0.0.1\r\nContent-Type: "
       "application/json\r\nTransfer-Encoding: chunked"
       "\r\nTransfer-Encoding: chunked\r\n\r\n0\r\n\r\n",
       "HTTP/1.1 400", "Transfer-Encoding"},
      {"Content-Length and chunked",
       "POST /api/runs HTTP/1.1\r\nHost: 127.0.0.1\r\nContent-Type: "
       "application/json\r\nContent-Length: 5\r\n"
       "Transfer-Encoding: chunked\r\n\r\n0\r\n\r\n",
       "HTTP/1.1 400", "malformed HTTP request"},
      {"two Content-Lengths",
       "POST /api/runs HTTP/1.1\r\nHost: 127.0.0.1\r\nContent-Type: "
       "application/json\r\nContent-Length: 2\r\n"
       "Content-Length: 3\r\n\r\n{}",
       "HTTP/1.1 400", "malformed HTTP request"},
      {"HTTP/1.1 without Host", "GET /api/health HTTP/1.1\r\n\r\n", "HTTP/1.1 400", "Host header"},
      // Finding 4: chunk extensions and trailers capped.
      {"a flood of chunk extensions", extensions, "HTTP/1.1 400", "chunk extension"},
      {"a 200 KB trailer", trailer, "HTTP/1.1 400", "trailer"},
      {"a request line of garbage", "NONSENSE\r\n\r\n", "HTTP/1.1 400", "malformed"},
      {"an unknown method",
       "BREW /api/health HTTP/1.1\r\nHost: 127.0.0.1\r\nContent-Type: application/json\r\n\r\n",
       "HTTP/1.1 405", "allowed: GET"},
      // Two Host headers: the checks and a proxy in front could each read another one.
      {"two Host headers",
       "GET /api/runs HTTP/1.1\r\nHost: 127.0.0.1\r\nHost: evil.example\r\n\r\n", "HTTP/1.1 400",
       "2 Host headers"},
      {"two Host headers, a foreign one first",
       "DELETE /api/runs/1 HTTP/1.1\r\nHost: evil.example\r\nHost: 127.0.0.1\r\n\r\n",
       "HTTP/1.1 400", "2 Host headers"},
      {"a WebSocket from a page on an IP address",
       "GET /api/runs/1/stream HTTP/1.1\r\nHost: 127.0.0.1\r\nUpgrade: websocket\r\nConnection: "
       "Upgrade\r\nSec-WebSocket-Version: 13\r\nSec-WebSocket-Key: "
       "dGhlIHNhbXBsZSBub25jZQ==\r\nOrigin: http://203.0.113.5\r\n\r\n",
       "HTTP/1.1 403", "origin_not_allowed"},
      {"a bad chunk size",
       "POST /api/runs HTTP/1.1\r\nHost: 127.0.0.1\r\nContent-Type: "
       "application/json\r\nTransfer-Encoding: chunked"
       "\r\n\r\nzz\r\n",
       "HTTP/1.1 400", "malformed"},
  };
}

class Hostile : public ApiTest {
 protected:
  // The stored run the battery must leave as it was: its row and its CSV.
  void StartWithStoredRun() {
    Start({"--max-sample-rows", "100"});
    stored_ = CreateRun(json{{"scenario", json::parse(SmallScenario(20))}}.dump());
    ASSERT_EQ(stored_, 1);
    ASSERT_EQ(WaitFinished(stored_)["status"], "completed");
    run_ = Get(port(), "/api/runs/1").json();
    csv_ = Get(port(), "/api/runs/1/samples?format=csv&stride=5").body;
    ASSERT_NE(csv_.find("\n10,"), std::string::npos);
  }
  void ExpectUpAndUnchanged() {
    const auto before = std::chrono::steady_clock::now();
    EXPECT_EQ(Get(port(), "/api/health").status, 200);
    EXPECT_LT(std::chrono::steady_clock::now() - before, 1s) << "health took over a second";
    EXPECT_EQ(Get(port(), "/api/runs/1").json(), run_);
    EXPECT_EQ(Get(port(), "/api/runs").json()["total"], 1) << "no run was created";
    EXPECT_EQ(Get(port(), "/api/runs/1/samples?format=csv&stride=5").body, csv_);
  }
  std::int64_t stored_ = 0;
  json run_;
  std::string csv_;
};

TEST_F(Hostile, EveryHostileRequestIsAClear4xxAndTheServerStaysUp) {
  StartWithStoredRun();
  for (const HostileCase& c : HostileCases()) {
    SCOPED_TRACE(c.name);
    std::vector<std::pair<std::string, std::string>> headers = c.headers;
    if (c.method == "POST") headers.emplace_back("Content-Type", "application/json");
    const HttpResult r = Http(port(), c.method, c.target, c.body, headers);
    EXPECT_EQ(r.status, c.status) << r.body.substr(0, 400);
    EXPECT_EQ(r.json()["error"]["code"], c.code) << r.body.substr(0, 400);
    const std::string message = r.json()["error"].value("message", "");
    EXPECT_NE(message.find(c.message_part), std::string::npos) << message;
    if (c.path != "-") {
      EXPECT_EQ(r.json()["error"]["path"], c.path) << r.body.substr(0, 400);
    }
    EXPECT_EQ(r.body.find("TOP SECRET"), std::string::npos);
    EXPECT_EQ(r.body.find("sqlite"), std::string::npos) << "no raw SQLite text";
    ExpectUpAndUnchanged();
  }
}

// Validation refuses what it cannot compute, with the path, where it answered 500 ("the
// eigenvalue iteration did not converge").
TEST_F(Hostile, ValidateRefusesWeightsWhoseSpectrumCannotBeComputedWithTheirPath) {
  StartWithStoredRun();
  const json scenario = test_support::CycleScenarioDocument(1e308);
  const HttpResult r = Post(port(), "/api/scenarios/validate", scenario.dump());
  ASSERT_EQ(r.status, 200) << r.body.substr(0, 400);
  EXPECT_EQ(r.json()["valid"], false);
  ASSERT_FALSE(r.json()["errors"].empty()) << r.body.substr(0, 400);
  EXPECT_EQ(r.json()["errors"][0]["path"], "/topology/edges/1/weight");
  ExpectUpAndUnchanged();
}

TEST_F(Hostile, EveryMalformedHttpRequestIsRefusedAndNothingIsSmuggled) {
  StartWithStoredRun();
  for (const RawCase& c : RawCases()) {
    SCOPED_TRACE(c.name);
    const RawResult r = RawExchange(port(), c.bytes, 10s);
    EXPECT_EQ(r.received.substr(0, c.status_line.size()), c.status_line)
        << r.received.substr(0, 300);
    EXPECT_NE(r.received.find(c.body_part), std::string::npos) << r.received.substr(0, 600);
    // One answer only: a body taken for a second request would answer twice.
    const std::regex status_line("HTTP/1\\.1 [0-9]{3} ");
    EXPECT_EQ(std::distance(std::sregex_iterator(r.received.begin(), r.received.end(), status_line),
                            std::sregex_iterator()),
              1)
        << r.received.substr(0, 600);
    ExpectUpAndUnchanged();
  }
}

// The number of lines of the request counter, and whether any names `part`.
struct Series {
  int count = 0;
  bool names = false;
};
Series RequestSeries(const std::string& metrics, const std::string& part) {
  Series out;
  std::istringstream lines(metrics);
  for (std::string line; std::getline(lines, line);) {
    if (!line.starts_with("guk_http_requests_total{")) continue;
    ++out.count;
    out.names = out.names || line.find(part) != std::string::npos;
  }
  return out;
}

TEST_F(Hostile, MadeUpMethodsAndRoutesAddNoMetricsSeries) {
  Start();
  // Requests on kept-alive connections, 100 to a connection; the last closes it.
  int sent = 0;
  const auto flood = [&](int requests) {
    for (int done = 0; done < requests; done += 100) {
      std::string bytes;
      for (int k = 0; k < 100; ++k, ++sent) {
        const std::string n = std::to_string(sent);
        bytes += "MADEUP" + n + std::string(200, 'X') + " /api/made-up/" + n +
                 " HTTP/1.1\r\nHost: 127.0.0.1\r\n" + (k == 99 ? "Connection: close\r\n" : "") +
                 "\r\n";
      }
      const RawResult r = RawExchange(port(), bytes, 10s);
      ASSERT_TRUE(r.closed);
      ASSERT_EQ(r.received.find("HTTP/1.1 2"), std::string::npos) << r.received.substr(0, 300);
    }
    for (int k = 0; k < 50; ++k) Get(port(), "/api/made-up/get" + std::to_string(k));
    for (int k = 0; k < 50; ++k) Get(port(), "/no-such-file-" + std::to_string(k) + ".html");
  };
  flood(500);
  const std::string after_500 = Get(port(), "/api/metrics").body;
  flood(1500);
  const std::string after_2000 = Get(port(), "/api/metrics").body;
  const Series series = RequestSeries(after_2000, "MADEUP");
  EXPECT_FALSE(series.names) << "a made-up method is no label";
  EXPECT_FALSE(RequestSeries(after_2000, "made-up").names) << "an unknown route is no label";
  EXPECT_EQ(series.count, RequestSeries(after_500, "").count + 1)
      << "1 500 more made-up requests added no series; the one new line is /api/metrics' own";
  EXPECT_LT(after_2000.size(), 16384u);
  double other = 0;
  std::istringstream lines(after_2000);
  for (std::string line; std::getline(lines, line);) {
    if (line.starts_with("guk_http_requests_total{route=\"unmatched\",method=\"other\"")) {
      other += std::stod(line.substr(line.rfind(' ') + 1));
    }
  }
  EXPECT_EQ(other, 2000);
}

// With a token, ?token= (under any spelling of its key) is refused on everything but a GET.
TEST_F(Hostile, WithATokenAChangeCannotCarryItInTheUrl) {
  constexpr const char* kToken = "hostile-token";
  Start({"--token", kToken});
  const HttpResult created = Http(
      port(), "POST", "/api/runs", json{{"scenario", json::parse(SmallScenario())}}.dump(),
      {{"Content-Type", "application/json"}, {"Authorization", std::string("Bearer ") + kToken}});
  ASSERT_EQ(created.status, 201) << created.body;
  WaitFinished(1);
  const std::vector<std::pair<std::string, std::string>> changes = {
      {"POST", std::string("/api/runs?token=") + kToken},
      {"POST", std::string("/api/runs/1/control?tok%65n=") + kToken},
      {"DELETE", std::string("/api/runs/1?token=") + kToken},
      {"DELETE", std::string("/api/runs/1?%74oken=") + kToken},
      {"PUT", std::string("/api/scenarios/1?token=") + kToken}};
  for (const auto& [method, target] : changes) {
    SCOPED_TRACE(method + " " + target);
    const HttpResult r = Http(port(), method, target, method == "DELETE" ? "" : "{}",
                              {{"Content-Type", "application/json"}});
    EXPECT_EQ(r.status, 401) << r.body;
    EXPECT_EQ(r.json()["error"]["code"], "unauthorized");
    EXPECT_NE(r.json()["error"]["message"].get<std::string>().find("Authorization: Bearer TOKEN"),
              std::string::npos);
  }
  EXPECT_EQ(Get(port(), "/api/runs").json()["total"], 1) << "nothing created or deleted";
  EXPECT_EQ(Get(port(), "/api/runs/1").json()["status"], "completed");
}

TEST_F(Hostile, WebSocketGarbageAndOversizeCloseTheStreamNotTheServer) {
  Start({"--max-ws-message", "4096"});
  const std::int64_t id =
      CreateRun(json{{"scenario", json::parse(SmallScenario(1000))}, {"mode", "live"}}.dump());
  const std::string stream = "/api/runs/" + std::to_string(id) + "/stream";
  const std::vector<std::string> garbage = {"1e400",
                                            R"({"cmd": "speed", "value": 1e400})",
                                            "not json",
                                            "[]",
                                            R"({"cmd": 7})",
                                            R"({"cmd": "warp"})",
                                            std::string(3000, '[')};
  for (const std::string& text : garbage) {
    SCOPED_TRACE(text.substr(0, 40));
    WsClient ws(port(), stream);
    ASSERT_EQ(ws.Read(10s).value_or(json())["type"], "hello");
    ws.Send(text);
    // An error message comes back (frames may come first).
    bool error = false;
    for (int k = 0; k < 200 && !error; ++k) {
      const auto message = ws.Read(50ms);
      error = message && (*message)["type"] == "error";
    }
    EXPECT_TRUE(error);
    EXPECT_EQ(Get(port(), "/api/health").status, 200);
  }
  // A message over --max-ws-message, and text that is not UTF-8 (a protocol error), close the
  // stream with it.
  for (const std::string& text :
       {R"({"cmd": "set", "alpha": 1, "pad": ")" + std::string(100000, 'x') + "\"}",
        std::string("\x00\xff\xfe", 3)}) {
    WsClient ws(port(), stream);
    ws.Send(text);
    bool closed = false;
    for (int k = 0; k < 200 && !closed; ++k) closed = !ws.Read(50ms) && !ws.open();
    EXPECT_TRUE(closed) << text.size();
  }
  const auto before = std::chrono::steady_clock::now();
  EXPECT_EQ(Get(port(), "/api/health").status, 200);
  EXPECT_LT(std::chrono::steady_clock::now() - before, 1s);
  EXPECT_EQ(Http(port(), "DELETE", "/api/runs/" + std::to_string(id)).status, 202);
  EXPECT_EQ(WaitFinished(id)["status"], "cancelled");
}

}  // namespace
}  // namespace guk::apitest
