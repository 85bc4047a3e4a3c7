// The REST endpoints of DESIGN §4/§5 against the real `guk serve`.

#include "tests/api/api_fixture.h"

namespace guk::apitest {
namespace {

using nlohmann::json;

TEST_F(ApiTest, HealthAndPresets) {
  Start();
  EXPECT_TRUE(fs::exists(db())) << "the server creates the database and its folder";
  const json health = Get(port(), "/api/health").json();
  EXPECT_EQ(health["status"], "ok");
  EXPECT_EQ(health["version"], GUK_VERSION);

  const HttpResult presets = Get(port(), "/api/presets");
  ASSERT_EQ(presets.status, 200);
  EXPECT_EQ(presets.headers.at("content-type"), "application/json");
  std::set<std::string> names;
  for (const json& p : presets.json()) {
    names.insert(p["name"].get<std::string>());
    EXPECT_TRUE(p["title"].is_string());
    EXPECT_EQ(p["kind"], p["name"] == "paper-fig9" ? "sweep" : "scenario");
  }
  EXPECT_EQ(names, (std::set<std::string>{
                       "circle-arena", "closing-walls", "crossing", "obstacle-course", "paper-fig3",
                       "paper-fig6", "paper-fig6-delay", "paper-fig9", "rigid-bar", "robust-mass",
                       "robust-noise", "robust-saturation", "switching-graph"}));
  const json fig3 = Get(port(), "/api/presets/paper-fig3").json();
  EXPECT_EQ(fig3["name"], "paper-fig3");
  EXPECT_EQ(fig3["gains"]["alpha"], 4);
  const HttpResult missing = Get(port(), "/api/presets/nope");
  EXPECT_EQ(missing.status, 404);
  EXPECT_EQ(missing.json()["error"]["code"], "not_found");
}

TEST_F(ApiTest, UnknownRoutesAre404AndWrongMethods405WithAllow) {
  Start();
  const HttpResult unknown = Get(port(), "/api/nothing/here");
  EXPECT_EQ(unknown.status, 404);
  EXPECT_EQ(unknown.json()["error"]["code"], "not_found");
  EXPECT_EQ(Get(port(), "/api/runs/abc").status, 404);
  EXPECT_EQ(Get(port(), "/api/runs/999").status, 404);

  const HttpResult put = Http(port(), "PUT", "/api/runs");
  EXPECT_EQ(put.status, 405);
  EXPECT_EQ(put.headers.at("allow"), "GET, POST");
  EXPECT_EQ(put.json()["error"]["code"], "method_not_allowed");
  const HttpResult post = Http(port(), "POST", "/api/runs/1");
  EXPECT_EQ(post.status, 405);
  EXPECT_EQ(post.headers.at("allow"), "GET, DELETE");
  EXPECT_EQ(Http(port(), "DELETE", "/api/health").status, 405);
  EXPECT_EQ(Http(port(), "POST", "/index.html").status, 405);
}

TEST_F(ApiTest, ValidateAnswersDiagnosticsWithErrorPaths) {
  Start();
  const HttpResult ok = Post(port(), "/api/scenarios/validate", SmallScenario());
  ASSERT_EQ(ok.status, 200) << ok.body;
  EXPECT_TRUE(ok.json()["valid"]);
  EXPECT_TRUE(ok.json()["spanning_tree"]);
  EXPECT_TRUE(ok.json().contains("theorem1"));

  json bad = json::parse(SmallScenario());
  bad["gains"]["alpha"] = -1;
  const HttpResult invalid = Post(port(), "/api/scenarios/validate", bad.dump());
  ASSERT_EQ(invalid.status, 200);
  EXPECT_FALSE(invalid.json()["valid"]);
  EXPECT_EQ(invalid.json()["errors"][0]["path"], "/gains/alpha");
}

TEST_F(ApiTest, ScenariosAreSavedListedAndRunById) {
  Start();
  const HttpResult created =
      Post(port(), "/api/scenarios",
           json{{"scenario", json::parse(SmallScenario())}, {"name", "mine"}}.dump());
  ASSERT_EQ(created.status, 201) << created.body;
  const std::int64_t id = created.json()["id"];
  const json got = Get(port(), "/api/scenarios/" + std::to_string(id)).json();
  EXPECT_EQ(got["name"], "mine");
  EXPECT_EQ(got["scenario"], json::parse(SmallScenario()));
  const json list = Get(port(), "/api/scenarios").json();
  EXPECT_EQ(list["total"], 1);
  EXPECT_EQ(list["scenarios"][0]["id"], id);

  json bad = json::parse(SmallScenario());
  bad["sim"].erase("t_end");
  const HttpResult refused = Post(port(), "/api/scenarios", bad.dump());
  EXPECT_EQ(refused.status, 400);
  EXPECT_EQ(refused.json()["error"]["path"], "/sim/t_end");
  EXPECT_EQ(Get(port(), "/api/scenarios/77").status, 404);

  const std::int64_t run = CreateRun(json{{"scenario_id", id}}.dump());
  const json done = WaitFinished(run);
  EXPECT_EQ(done["status"], "completed");
  EXPECT_EQ(done["scenario_id"], id);
  EXPECT_EQ(Post(port(), "/api/runs", R"({"scenario_id": 12345})").status, 404);
}

TEST_F(ApiTest, BatchRunCsvIsByteIdenticalToGukRun) {
  Start();
  const std::string scenario = SmallScenario(3);
  const HttpResult created = Post(
      port(), "/api/runs", json{{"scenario", json::parse(scenario)}, {"mode", "batch"}}.dump());
  ASSERT_EQ(created.status, 201) << created.body;
  EXPECT_EQ(created.json()["status"], "queued");
  const std::int64_t id = created.json()["id"];
  const json run = WaitFinished(id);
  EXPECT_EQ(run["status"], "completed");
  EXPECT_EQ(run["mode"], "batch");
  EXPECT_EQ(run["frames"], 31);
  EXPECT_EQ(run["scenario"], json::parse(scenario));
  for (const char* key : {"id", "status", "mode", "created_at", "scenario", "summary", "error"}) {
    EXPECT_TRUE(run.contains(key)) << key;
  }
  EXPECT_EQ(run["summary"]["status"], "completed");
  EXPECT_TRUE(run["summary"]["diagnostics"]["valid"]);

  const HttpResult csv = Get(port(), "/api/runs/" + std::to_string(id) + "/samples?format=csv");
  ASSERT_EQ(csv.status, 200);
  EXPECT_EQ(csv.headers.at("content-type"), "text/csv; charset=utf-8");
  EXPECT_EQ(csv.body, GukRunCsv(scenario));
}

TEST_F(ApiTest, PaperFig3CsvIsByteIdenticalToGukRun) {
  Start();
  const std::int64_t id = CreateRun(R"({"preset": "paper-fig3"})");
  EXPECT_EQ(WaitFinished(id)["status"], "completed");
  const HttpResult csv = Get(port(), "/api/runs/" + std::to_string(id) + "/samples?format=csv");
  EXPECT_EQ(csv.body, GukRunCsv(ReadFile(fs::path(GUK_SOURCE_DIR) / "engine" / "presets" /
                                         "paper-fig3.json")));
}

TEST_F(ApiTest, SamplesAsJsonWithFromToAndStride) {
  Start();
  const std::int64_t id = CreateRun(json{{"scenario", json::parse(SmallScenario(2))}}.dump());
  WaitFinished(id);
  const std::string base = "/api/runs/" + std::to_string(id) + "/samples";
  const json all = Get(port(), base + "?format=json").json();
  ASSERT_EQ(all["columns"].size(), 17u);
  EXPECT_EQ(all["columns"][0], "t");
  EXPECT_EQ(all["columns"][16], "region_active");
  EXPECT_EQ(all["rows"].size(), 21u * 2);  // 21 frames × 2 robots

  const json part = Get(port(), base + "?format=json&from=0.5&to=1.5&stride=5").json();
  ASSERT_EQ(part["rows"].size(), 3u * 2);  // t = 0.5, 1.0, 1.5
  EXPECT_DOUBLE_EQ(part["rows"][0][0].get<double>(), 0.5);
  EXPECT_DOUBLE_EQ(part["rows"][2][0].get<double>(), 1.0);
  EXPECT_DOUBLE_EQ(part["rows"][4][0].get<double>(), 1.5);
  EXPECT_EQ(part["rows"][1][1], 1);  // robot 1

  // The JSON numbers are the CSV's: the same doubles.
  const std::string csv = Get(port(), base + "?format=csv&from=0.5&to=0.5").body;
  const std::string row =
      csv.substr(csv.find('\n') + 1, csv.find('\n', csv.find('\n') + 1) - csv.find('\n') - 1);
  EXPECT_EQ(std::stod(row.substr(row.find(',', row.find(',') + 1) + 1)),
            part["rows"][0][2].get<double>());

  EXPECT_EQ(Get(port(), base + "?format=xml").status, 400);
  const HttpResult bad_stride = Get(port(), base + "?stride=0");
  EXPECT_EQ(bad_stride.status, 400);
  EXPECT_EQ(bad_stride.json()["error"]["path"], "?stride");
  EXPECT_EQ(Get(port(), base + "?from=abc").json()["error"]["code"], "invalid_parameter");
  EXPECT_EQ(Get(port(), "/api/runs/" + std::to_string(id) + "/events").json(), json::array());
}

TEST_F(ApiTest, RunsAreListedNewestFirstWithTotal) {
  Start();
  const std::int64_t a = CreateRun(json{{"scenario", json::parse(SmallScenario(0.5))}}.dump());
  const std::int64_t b = CreateRun(R"({"scenario": "paper-fig3", "name": "fig3"})");
  WaitFinished(a);
  WaitFinished(b);
  const json page = Get(port(), "/api/runs?limit=1&offset=0").json();
  EXPECT_EQ(page["total"], 2);
  ASSERT_EQ(page["runs"].size(), 1u);
  EXPECT_EQ(page["runs"][0]["id"], b);
  EXPECT_EQ(page["runs"][0]["name"], "fig3");
  EXPECT_EQ(Get(port(), "/api/runs?limit=1&offset=1").json()["runs"][0]["id"], a);
  EXPECT_EQ(Get(port(), "/api/runs?limit=-3").status, 400);
}

TEST_F(ApiTest, DeleteRemovesAFinishedRun) {
  Start();
  const std::int64_t id = CreateRun(json{{"scenario", json::parse(SmallScenario(0.5))}}.dump());
  WaitFinished(id);
  const HttpResult deleted = Http(port(), "DELETE", "/api/runs/" + std::to_string(id));
  EXPECT_EQ(deleted.status, 200);
  EXPECT_EQ(deleted.json()["deleted"], true);
  EXPECT_EQ(Get(port(), "/api/runs/" + std::to_string(id)).status, 404);
  EXPECT_EQ(Get(port(), "/api/runs/" + std::to_string(id) + "/samples").status, 404);
  EXPECT_EQ(Http(port(), "DELETE", "/api/runs/" + std::to_string(id)).status, 404);
}

TEST_F(ApiTest, ControlOfAFinishedOrBatchRunIsRefused) {
  Start();
  const std::int64_t id = CreateRun(json{{"scenario", json::parse(SmallScenario(0.5))}}.dump());
  WaitFinished(id);
  const std::string control = "/api/runs/" + std::to_string(id) + "/control";
  const HttpResult finished = Post(port(), control, R"({"cmd": "pause"})");
  EXPECT_EQ(finished.status, 409);
  EXPECT_EQ(finished.json()["error"]["code"], "run_finished");
  const HttpResult garbage = Post(port(), control, R"({"cmd": "fly"})");
  EXPECT_EQ(garbage.status, 400);
  EXPECT_EQ(garbage.json()["error"]["path"], "/cmd");
  const HttpResult bad_set = Post(port(), control, R"({"cmd": "set", "alpha": -2})");
  EXPECT_EQ(bad_set.status, 400);
  EXPECT_EQ(bad_set.json()["error"]["path"], "/alpha");
  EXPECT_EQ(Post(port(), "/api/runs/4242/control", R"({"cmd": "pause"})").status, 404);

  // A batch run still going: pause is refused, a speed is let pass, stop cancels.
  const std::int64_t long_batch =
      CreateRun(json{{"scenario", json::parse(SmallScenario(100000))}}.dump());
  const std::string long_control = "/api/runs/" + std::to_string(long_batch) + "/control";
  const HttpResult pause = Post(port(), long_control, R"({"cmd": "pause"})");
  EXPECT_EQ(pause.status, 409);
  EXPECT_EQ(pause.json()["error"]["code"], "not_live");
  EXPECT_EQ(Post(port(), long_control, R"({"cmd": "speed", "value": 3})").status, 202);
  EXPECT_EQ(Post(port(), long_control, R"({"cmd": "stop"})").status, 202);
  EXPECT_EQ(WaitFinished(long_batch)["status"], "cancelled");
  const json events = Get(port(), "/api/runs/" + std::to_string(long_batch) + "/events").json();
  ASSERT_EQ(events.size(), 1u);
  EXPECT_EQ(events[0]["cmd"], "stop");
}

TEST_F(ApiTest, SweepRunsEveryPointAndListsTheSummaries) {
  Start();
  const json body = {{"scenario", json::parse(SmallScenario(1))},
                     {"points", {{{"alpha", 2}, {"beta", 1}}, {{"alpha", 4}, {"beta", 2}}}}};
  const HttpResult created = Post(port(), "/api/sweeps", body.dump());
  ASSERT_EQ(created.status, 201) << created.body;
  const std::int64_t id = created.json()["id"];
  ASSERT_EQ(created.json()["runs"].size(), 2u);
  const json run_ids = created.json()["runs"];
  for (const json& run : run_ids) WaitFinished(run.get<std::int64_t>());
  const json sweep = Get(port(), "/api/sweeps/" + std::to_string(id)).json();
  ASSERT_EQ(sweep["runs"].size(), 2u);
  EXPECT_EQ(sweep["runs"][1]["gains"]["alpha"], 4);
  for (const json& run : sweep["runs"]) {
    EXPECT_EQ(run["status"], "completed");
    EXPECT_TRUE(run["summary"]["final_e_norm_total"].is_number());
    EXPECT_EQ(run["sweep_id"], id);
  }
  EXPECT_NE(sweep["runs"][0]["summary"]["final_e_norm_total"],
            sweep["runs"][1]["summary"]["final_e_norm_total"]);

  const HttpResult bad = Post(
      port(), "/api/sweeps",
      json{{"scenario", json::parse(SmallScenario(1))}, {"points", {{{"alpha", "fast"}}}}}.dump());
  EXPECT_EQ(bad.status, 400);
  EXPECT_EQ(bad.json()["error"]["path"], "/points/0/alpha");
  EXPECT_EQ(Get(port(), "/api/sweeps/99").status, 404);
  const json list = Get(port(), "/api/sweeps").json();
  EXPECT_EQ(list["total"], 1);
  EXPECT_EQ(list["sweeps"][0]["id"], id);
  EXPECT_EQ(list["sweeps"][0]["runs"], run_ids);
  EXPECT_EQ(list["sweeps"][0]["points"][1]["alpha"], 4);
}

TEST_F(ApiTest, AFullQueueAnswers503) {
  Start({"--workers", "1", "--max-queued", "1"});
  // Batch runs: one computes on the one worker place, one waits, and the queue is full. (Live
  // runs take no worker place; they have --max-live-runs.)
  const json long_batch = {{"scenario", json::parse(ChainScenario(60, 2000))}};
  const std::int64_t running = CreateRun(long_batch.dump());
  // Wait until the worker has taken it, so the one queue place is free.
  for (int k = 0;
       k < 500 && Get(port(), "/api/runs/" + std::to_string(running)).json()["status"] != "running";
       ++k) {
    std::this_thread::sleep_for(10ms);
  }
  const std::int64_t queued = CreateRun(long_batch.dump());
  const HttpResult full = Post(port(), "/api/runs", long_batch.dump());
  EXPECT_EQ(full.status, 503);
  EXPECT_EQ(full.json()["error"]["code"], "queue_full");
  EXPECT_NE(full.json()["error"]["message"].get<std::string>().find("queue is full"),
            std::string::npos);

  // DELETE takes a queued run out of the queue, and cancels a running one.
  const HttpResult cancel_queued = Http(port(), "DELETE", "/api/runs/" + std::to_string(queued));
  EXPECT_EQ(cancel_queued.status, 200);
  EXPECT_EQ(WaitFinished(queued)["status"], "cancelled");
  const HttpResult cancel = Http(port(), "DELETE", "/api/runs/" + std::to_string(running));
  EXPECT_EQ(cancel.status, 202);
  EXPECT_EQ(WaitFinished(running)["status"], "cancelled");
  EXPECT_EQ(Get(port(), "/api/health").json()["queued"], 0);
}

}  // namespace
}  // namespace guk::apitest

namespace guk::apitest {
namespace {

TEST_F(ApiTest, ASamplesAnswerOverTheRowLimitIs413UntilNarrowed) {
  Start({"--max-sample-rows", "10"});
  const std::int64_t id =
      CreateRun(nlohmann::json{{"scenario", nlohmann::json::parse(SmallScenario(2))}}.dump());
  WaitFinished(id);
  const std::string base = "/api/runs/" + std::to_string(id) + "/samples";
  const HttpResult all = Get(port(), base + "?format=csv");
  EXPECT_EQ(all.status, 413);
  EXPECT_EQ(all.json()["error"]["code"], "too_many_samples");
  EXPECT_EQ(all.json()["error"]["path"], "?stride");
  const HttpResult fewer = Get(port(), base + "?format=json&stride=5");  // frames 0, 5, …, 20
  EXPECT_EQ(fewer.status, 200);
  EXPECT_EQ(fewer.json()["rows"].size(), 10u);
}

}  // namespace
}  // namespace guk::apitest
