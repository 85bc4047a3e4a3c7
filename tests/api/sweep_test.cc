// Sweeps through the API: bounded before they are expanded, parsed with the server's limits
// (issue 8, items 4 and 6), grids and Monte Carlo studies, the summary table, cancelling.

#include "tests/api/api_fixture.h"

namespace guk::apitest {
namespace {

using nlohmann::json;

// The small scenario carrying a description of about `bytes` (allowed at the root, kept in
// every point's document): the size of a large scenario without its cost to run.
json Padded(std::size_t bytes) {
  json doc = json::parse(SmallScenario(1));
  doc["description"] = std::string(bytes, 'x');
  return doc;
}

TEST_F(ApiTest, ASweepIsBoundedBeforeItIsExpanded) {
  Start({"--max-queued", "1000"});
  const json big = Padded(986 * 1024);
  json points = json::array(), values = json::array();
  for (int k = 0; k < 300; ++k) {
    points.push_back({{"alpha", 1 + k * 0.01}});
    values.push_back(1 + k * 0.01);
  }
  const long before = server_->ResidentKiB();
  for (const json& body :
       {json{{"scenario", big}, {"points", points}},
        json{{"scenario", big}, {"grid", {{"alpha", values}}}},
        json{{"scenario", big},
             {"random", {{"count", 300}, {"seed", 1}, {"alpha", {{"uniform", {1, 2}}}}}}}}) {
    const HttpResult r = Post(port(), "/api/sweeps", body.dump());
    EXPECT_EQ(r.status, 413) << r.body.substr(0, 300);
    EXPECT_EQ(r.json()["error"]["code"], "sweep_too_large");
    EXPECT_NE(r.json()["error"]["message"].get<std::string>().find("300 points"),
              std::string::npos);
  }
  // 300 copies would be 3 GB and more; one parse of the base is what it may cost.
  EXPECT_LT(server_->ResidentKiB() - before, 200 * 1024) << "KiB";
  EXPECT_EQ(Get(port(), "/api/sweeps").json()["total"], 0) << "nothing was stored";
  EXPECT_EQ(Get(port(), "/api/runs").json()["total"], 0);
}

TEST_F(ApiTest, ASweepLargerThanTheQueueIsRefusedBeforeItIsExpanded) {
  Start({"--max-queued", "8"});
  const json body = {{"scenario", json::parse(SmallScenario(1))},
                     {"grid", {{"alpha", {1, 2, 3}}, {"beta", {1, 2, 3}}}}};
  const HttpResult r = Post(port(), "/api/sweeps", body.dump());
  EXPECT_EQ(r.status, 503) << r.body;
  EXPECT_EQ(r.json()["error"]["code"], "queue_full");
  EXPECT_NE(r.json()["error"]["message"].get<std::string>().find("no room for 9 runs"),
            std::string::npos);
}

TEST_F(ApiTest, ASweepIsParsedWithTheServersLimits) {
  Start({"--max-robots", "10", "--max-robot-frames", "100000"});
  const json fifty = json::parse(ChainScenario(49, 1));
  for (const json& body :
       {json{{"scenario", fifty}, {"points", {{{"alpha", 1}}}}},
        json{{"kind", "sweep"}, {"scenario", fifty}, {"points", {{{"alpha", 1}}}}},
        json{{"scenario", fifty}, {"executor", "local"}, {"grid", {{"alpha", {1, 2}}}}}}) {
    const HttpResult r = Post(port(), "/api/sweeps", body.dump());
    EXPECT_EQ(r.status, 400) << body.dump().substr(0, 100);
    EXPECT_EQ(r.json()["error"]["code"], "invalid_scenario");
    EXPECT_EQ(r.json()["error"]["path"], "/scenario/robots/initial") << r.body.substr(0, 300);
  }
  const HttpResult frames = Post(
      port(), "/api/sweeps",
      json{{"scenario", json::parse(SmallScenario(100000))}, {"points", {{{"alpha", 1}}}}}.dump());
  EXPECT_EQ(frames.status, 400);
  EXPECT_EQ(Get(port(), "/api/runs").json()["total"], 0);
}

TEST_F(ApiTest, AGridSweepHasASummaryTable) {
  Start();
  const json body = {{"scenario", json::parse(SmallScenario(1))},
                     {"name", "g"},
                     {"grid", {{"beta", {1, 2}}, {"alpha", {2, 4}}}}};
  const HttpResult created = Post(port(), "/api/sweeps", body.dump());
  ASSERT_EQ(created.status, 201) << created.body;
  EXPECT_EQ(created.json()["executor"], "local");
  const std::int64_t id = created.json()["id"];
  const json runs = created.json()["runs"];  // a named copy: the temporary dies before the loop
  for (const json& run : runs) WaitFinished(run.get<std::int64_t>());
  // The table reads the stored rows, which can trail the run's own end by a writer batch.
  json s;
  for (int k = 0; k < 500; ++k) {
    s = Get(port(), "/api/sweeps/" + std::to_string(id) + "/summary").json();
    if (s.value("finished", 0) == 4) break;
    std::this_thread::sleep_for(20ms);
  }
  EXPECT_EQ(s["parameters"], json({"alpha", "beta"}));
  ASSERT_EQ(s["rows"].size(), 4u);
  const double order[4][2] = {{2, 1}, {2, 2}, {4, 1}, {4, 2}};  // alpha slowest
  for (std::size_t k = 0; k < 4; ++k) {
    const json& row = s["rows"][k];
    EXPECT_EQ(row["point"], k);
    EXPECT_EQ(row["params"]["alpha"], order[k][0]);
    EXPECT_EQ(row["params"]["beta"], order[k][1]);
    EXPECT_EQ(row["status"], "completed");
    EXPECT_EQ(row["run"], created.json()["runs"][k]);
    const json run = Get(port(), "/api/runs/" + row["run"].dump()).json();
    EXPECT_EQ(run["summary"]["final_e_norm_total"], row["final_e_norm_total"]);
    EXPECT_EQ(run["summary"]["steps"], row["steps"]);
    EXPECT_EQ(run["scenario"]["gains"]["alpha"], order[k][0]) << "the stored run keeps its point";
    EXPECT_TRUE(row["max_abs_uce"].is_number());
    EXPECT_TRUE(row["breach_t"].is_null());
  }
  EXPECT_EQ(s["inside_fraction"], 1.0);
  const HttpResult csv = Get(port(), "/api/sweeps/" + std::to_string(id) + "/summary?format=csv");
  EXPECT_EQ(csv.headers.at("content-type"), "text/csv; charset=utf-8");
  EXPECT_TRUE(csv.body.starts_with(
      "point,alpha,beta,run,status,final_e_norm_total,max_e_norm_total,settling_time,"
      "min_boundary_distance,breach_t,breach_robot,region_active_frames,max_abs_uce,max_abs_uci,"
      "steps,wall_s\n0,2,1," +
      created.json()["runs"][0].dump() + ",completed,"))
      << csv.body;
  const HttpResult bad = Get(port(), "/api/sweeps/" + std::to_string(id) + "/summary?format=xml");
  EXPECT_EQ(bad.status, 400);
  EXPECT_EQ(bad.json()["error"]["path"], "?format");
  EXPECT_EQ(Get(port(), "/api/sweeps/77/summary").status, 404);
}

TEST_F(ApiTest, SweepErrorsPointIntoTheSweep) {
  Start();
  const json scenario = json::parse(SmallScenario(1));
  const auto path_of = [&](const json& extra) {
    json body = {{"scenario", scenario}};
    body.update(extra);
    return Post(port(), "/api/sweeps", body.dump()).json()["error"]["path"];
  };
  EXPECT_EQ(path_of({{"grid", {{"alpha", {1, 2, -1}}}}}), "/grid/alpha/2");
  EXPECT_EQ(path_of({{"grid", {{"kappa", {1}}}}}), "/grid/kappa");
  EXPECT_EQ(path_of({{"random", {{"count", 0}, {"seed", 1}, {"alpha", {{"uniform", {1, 2}}}}}}}),
            "/random/count");
  EXPECT_EQ(path_of({{"points", {{{"alpha", -1}}}}}), "/points/0/alpha");
  EXPECT_EQ(path_of({{"grid", {{"alpha", {1}}}}, {"executor", "cloud"}}), "/executor");
  const HttpResult slurm =
      Post(port(), "/api/sweeps",
           json{{"scenario", scenario}, {"grid", {{"alpha", {1}}}}, {"executor", "slurm"}}.dump());
  EXPECT_EQ(slurm.status, 400);
  EXPECT_EQ(slurm.json()["error"]["code"], "slurm_unavailable");
}

TEST_F(ApiTest, AMonteCarloSweepRunsItsDrawsAndCancels) {
  Start({"--workers", "1"});
  // 10⁶ frames each: none has finished when the cancel arrives.
  const json body = {
      {"scenario", json::parse(SmallScenario(100000))},
      {"random", {{"count", 3}, {"seed", 5}, {"initial.position", {{"uniform", {-1, 1}}}}}}};
  const HttpResult created = Post(port(), "/api/sweeps", body.dump());
  ASSERT_EQ(created.status, 201) << created.body;
  const std::int64_t id = created.json()["id"];
  const json sweep = Get(port(), "/api/sweeps/" + std::to_string(id)).json();
  ASSERT_EQ(sweep["points"].size(), 3u);
  EXPECT_EQ(sweep["points"][0]["initial.position"].size(), 1u) << "one [dx, dy] per follower";
  const HttpResult cancel = Post(port(), "/api/sweeps/" + std::to_string(id) + "/cancel", "{}");
  EXPECT_EQ(cancel.status, 202);
  EXPECT_EQ(cancel.json()["cancelled"], 3);
  const json runs = created.json()["runs"];  // a named copy: the temporary dies before the loop
  for (const json& run : runs) {
    EXPECT_EQ(WaitFinished(run.get<std::int64_t>())["status"], "cancelled");
  }
  // The summary reads the stored rows: wait for the last end to be written.
  json s;
  for (int k = 0; k < 300; ++k) {
    s = Get(port(), "/api/sweeps/" + std::to_string(id) + "/summary").json();
    if (s["counts"].value("cancelled", 0) == 3) break;
    std::this_thread::sleep_for(20ms);
  }
  EXPECT_EQ(s["counts"]["cancelled"], 3) << s.dump();
}

// The summary joins each point with the run that stores it: deleting the run of point 2 of a
// 6-point Monte Carlo study leaves every other point with its own run, draws and figures.
TEST_F(ApiTest, ADeletedRunLeavesItsSweepsOtherPointsInPlace) {
  Start();
  const json body = {
      {"scenario", json::parse(SmallScenario(1))},
      {"random", {{"count", 6}, {"seed", 11}, {"initial.position", {{"uniform", {-1, 1}}}}}}};
  const HttpResult created = Post(port(), "/api/sweeps", body.dump());
  ASSERT_EQ(created.status, 201) << created.body;
  const std::int64_t id = created.json()["id"];
  const json runs = created.json()["runs"];
  ASSERT_EQ(runs.size(), 6u);
  for (const json& run : runs) WaitFinished(run.get<std::int64_t>());
  const std::string summary_url = "/api/sweeps/" + std::to_string(id) + "/summary";
  json before;
  for (int k = 0; k < 500; ++k) {
    before = Get(port(), summary_url).json();
    if (before.value("finished", 0) == 6) break;
    std::this_thread::sleep_for(20ms);
  }
  ASSERT_EQ(before["finished"], 6) << before.dump();

  const HttpResult deleted = Http(port(), "DELETE", "/api/runs/" + runs[2].dump());
  ASSERT_LT(deleted.status, 300) << deleted.body;
  ASSERT_EQ(Get(port(), "/api/runs/" + runs[2].dump()).status, 404);

  const json after = Get(port(), summary_url).json();
  ASSERT_EQ(after["rows"].size(), 6u) << after.dump();
  for (std::size_t k = 0; k < 6; ++k) {
    const json& row = after["rows"][k];
    EXPECT_EQ(row["point"], k);
    EXPECT_EQ(row["params"], before["rows"][k]["params"]) << "point " << k << "'s draws";
    if (k == 2) {
      EXPECT_EQ(row["status"], "deleted");
      EXPECT_TRUE(row["run"].is_null()) << row.dump();
      EXPECT_TRUE(row["final_e_norm_total"].is_null()) << row.dump();
      EXPECT_TRUE(row["steps"].is_null()) << row.dump();
      continue;
    }
    EXPECT_EQ(row, before["rows"][k]) << "point " << k << " moved";
    const json run = Get(port(), "/api/runs/" + row["run"].dump()).json();
    EXPECT_EQ(run["summary"]["final_e_norm_total"], row["final_e_norm_total"]);
  }
  EXPECT_EQ(after["finished"], 5);
  EXPECT_EQ(after["counts"], json({{"completed", 5}, {"deleted", 1}}));

  // The sweep's own listing names each remaining run with its point and its draws.
  const json sweep = Get(port(), "/api/sweeps/" + std::to_string(id)).json();
  ASSERT_EQ(sweep["runs"].size(), 5u) << sweep.dump();
  for (const json& run : sweep["runs"]) {
    const std::size_t point = run["point"];
    EXPECT_EQ(run["id"], runs[point]);
    EXPECT_EQ(run["gains"], before["rows"][point]["params"]);
  }
}

}  // namespace
}  // namespace guk::apitest
