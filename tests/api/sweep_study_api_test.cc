// Studies over JSON pointers through the API: the runs keep the values written in, the summary
// table's columns are the pointers as written, errors point into the study; and an optimisation
// posted to a server that does not run one is refused before anything is stored.

#include <chrono>
#include <cstdint>
#include <string>
#include <thread>

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include "tests/api/api_fixture.h"

namespace guk::apitest {
namespace {

using nlohmann::json;
using namespace std::chrono_literals;

TEST_F(ApiTest, APointerGridStoresItsValuesInTheRunsAndNamesItsColumnsAsWritten) {
  Start();
  const json body = {{"scenario", json::parse(SmallScenario(1))},
                     {"grid", {{"/sim/t_end", {0.5, 1}}, {"alpha", {2}}}}};
  const HttpResult created = Post(port(), "/api/sweeps", body.dump());
  ASSERT_EQ(created.status, 201) << created.body;
  const std::int64_t id = created.json()["id"];
  const json runs = created.json()["runs"];
  ASSERT_EQ(runs.size(), 2u);
  for (const json& run : runs) WaitFinished(run.get<std::int64_t>());
  json s;
  for (int k = 0; k < 500; ++k) {
    s = Get(port(), "/api/sweeps/" + std::to_string(id) + "/summary").json();
    if (s.value("finished", 0) == 2) break;
    std::this_thread::sleep_for(20ms);
  }
  EXPECT_EQ(s["parameters"], json({"alpha", "/sim/t_end"}));
  ASSERT_EQ(s["rows"].size(), 2u);
  for (std::size_t k = 0; k < 2; ++k) {
    const json run = Get(port(), "/api/runs/" + s["rows"][k]["run"].dump()).json();
    EXPECT_EQ(run["scenario"]["sim"]["t_end"], s["rows"][k]["params"]["/sim/t_end"]);
    EXPECT_EQ(run["summary"]["t_end"], k == 0 ? 0.5 : 1.0);
  }
  const HttpResult csv = Get(port(), "/api/sweeps/" + std::to_string(id) + "/summary?format=csv");
  EXPECT_TRUE(csv.body.starts_with("point,alpha,/sim/t_end,run,status,")) << csv.body;

  const HttpResult bad =
      Post(port(), "/api/sweeps",
           json{{"scenario", json::parse(SmallScenario(1))}, {"grid", {{"/sim/t_end", {1, -1}}}}}
               .dump());
  EXPECT_EQ(bad.status, 400) << bad.body;
  EXPECT_EQ(bad.json()["error"]["path"], "/grid/~1sim~1t_end/1") << bad.body;
}

TEST_F(ApiTest, AnOptimisationIsRefusedBeforeAnythingIsStored) {
  Start();
  const json body = {{"scenario", json::parse(SmallScenario(1))},
                     {"optimize", {{"parameters", {{"alpha", {0.5, 8}}}}, {"objective", "steps"}}}};
  const HttpResult r = Post(port(), "/api/sweeps", body.dump());
  EXPECT_EQ(r.status, 400) << r.body;
  EXPECT_EQ(r.json()["error"]["code"], "optimize_unavailable");
  EXPECT_EQ(r.json()["error"]["path"], "/optimize");
  EXPECT_EQ(Get(port(), "/api/sweeps").json()["total"], 0);
  // A bad definition is still reported where it is written.
  json wrong = body;
  wrong["optimize"]["algorithm"] = "lbfgs";
  const HttpResult bad = Post(port(), "/api/sweeps", wrong.dump());
  EXPECT_EQ(bad.status, 400);
  EXPECT_EQ(bad.json()["error"]["path"], "/optimize/algorithm") << bad.body;
}

}  // namespace
}  // namespace guk::apitest
