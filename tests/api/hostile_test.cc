// The hostile battery: inputs sent to hurt the server, each answered with a clear 4xx (a path
// or a line and column where one applies) while the server stays up and answers quickly.

#include "tests/api/api_fixture.h"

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
};

std::vector<HostileCase> HostileCases() {
  const std::string overflow_run = R"({"scenario": "paper-fig6", "speed": 1e400})";
  return {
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
  };
}

TEST_F(ApiTest, HostileRequestsAreRefusedAndTheServerStaysUp) {
  Start();
  const std::int64_t id = CreateRun(R"({"scenario": "paper-fig6", "mode": "live"})");
  ASSERT_EQ(id, 1);
  for (const HostileCase& c : HostileCases()) {
    SCOPED_TRACE(c.name);
    const HttpResult r =
        Http(port(), c.method, c.target, c.body, {{"Content-Type", "application/json"}});
    EXPECT_EQ(r.status, c.status) << r.body;
    EXPECT_EQ(r.json()["error"]["code"], c.code) << r.body;
    EXPECT_NE(r.json()["error"]["message"].get<std::string>().find(c.message_part),
              std::string::npos)
        << r.body;
    const auto before = std::chrono::steady_clock::now();
    EXPECT_EQ(Get(port(), "/api/health").status, 200);
    EXPECT_LT(std::chrono::steady_clock::now() - before, 1s);
  }
  EXPECT_EQ(Post(port(), "/api/runs/1/control", R"({"cmd": "stop"})").status, 202);
  EXPECT_EQ(WaitFinished(id)["status"], "cancelled");
}

}  // namespace
}  // namespace guk::apitest
