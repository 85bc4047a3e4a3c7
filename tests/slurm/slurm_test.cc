// Sweeps on a real one-node Slurm cluster (tests/slurm/cluster.sh runs this binary inside one,
// with SLURM_CONF set): the slurm executor against the local one point for point, cancelling,
// a server restart while the array runs, a breaching point, `guk sweep submit` + `guk import`,
// a spool an earlier database used, and hostile files in a point's folder.

#include <fcntl.h>
#include <sys/stat.h>
#include <unistd.h>

#include <csignal>
#include <cstdlib>
#include <functional>

#include "tests/api/api_fixture.h"

namespace guk::apitest {
namespace {

using nlohmann::json;

// A 20-point grid of the small two-robot scenario (5 α × 4 β).
json Grid20(double t_end) {
  return {{"scenario", json::parse(SmallScenario(t_end))},
          {"grid", {{"alpha", {1, 2, 3, 4, 5}}, {"beta", {0.5, 1, 2, 4}}}}};
}

class SlurmTest : public ApiTest {
 protected:
  fs::path spool() const { return dir_ / "spool"; }
  void StartWithSlurm(const std::vector<std::string>& extra = {}) {
    std::vector<std::string> args = {"--slurm-spool", spool().string()};
    args.insert(args.end(), extra.begin(), extra.end());
    Start(args);
  }

  // Polls GET /api/sweeps/ID until the Slurm part says state (finished or cancelled).
  json WaitSlurm(std::int64_t id, const std::string& state, std::chrono::seconds limit = 300s) {
    json sweep;
    const auto deadline = std::chrono::steady_clock::now() + limit;
    while (std::chrono::steady_clock::now() < deadline) {
      sweep = Get(port(), "/api/sweeps/" + std::to_string(id)).json();
      if (sweep["slurm"]["state"] == state) return sweep;
      std::this_thread::sleep_for(200ms);
    }
    ADD_FAILURE() << "sweep " << id << " did not reach " << state << ": " << sweep.dump();
    return sweep;
  }

  std::size_t Count(const json& sweep, const std::string& state) {
    if (!sweep.is_object() || !sweep.contains("slurm")) return 0;
    std::size_t n = 0;
    for (const json& p : sweep["slurm"]["points"]) n += p["state"] == state ? 1 : 0;
    return n;
  }

  std::size_t FinishedOnDisk(std::int64_t id) {
    std::size_t n = 0;
    for (int k = 0; k < 100; ++k) {
      n += fs::exists(spool() / std::to_string(id) / "points" / std::to_string(k) / "summary.json");
    }
    return n;
  }

  std::string Csv(std::int64_t run) {
    return Get(port(), "/api/runs/" + std::to_string(run) + "/samples?format=csv").body;
  }

  // `guk run SWEEP --point K --out OUT`, as a task of the array runs it.
  void RunPoint(const fs::path& sweep, std::size_t k, const fs::path& out) {
    const std::string command = "'" GUK_BINARY "' run '" + sweep.string() + "' --point " +
                                std::to_string(k) + " --out '" + out.string() + "' >/dev/null 2>&1";
    ASSERT_EQ(std::system(command.c_str()), 0) << command;
  }

  // A sweep document at α 20, 30, 40 of the small scenario, its points written out.
  static json GainsSweep(double t_end) {
    return {{"kind", "sweep"},
            {"name", "gains"},
            {"scenario", json::parse(SmallScenario(t_end))},
            {"points", {{{"alpha", 20}}, {{"alpha", 30}}, {{"alpha", 40}}}}};
  }
};

// The summary table without the columns that must differ (run ids, wall time).
std::vector<json> Comparable(const json& summary) {
  std::vector<json> rows;
  for (json row : summary["rows"]) {
    row.erase("run");
    row.erase("wall_s");
    rows.push_back(row);
  }
  return rows;
}

TEST_F(SlurmTest, ASlurmSweepEqualsTheLocalOnePointForPoint) {
  StartWithSlurm();
  // 1201 frames a point: an import writes them in three batches (kImportBatchFrames = 512).
  const HttpResult local = Post(port(), "/api/sweeps", Grid20(120).dump());
  ASSERT_EQ(local.status, 201) << local.body;
  json slurm_body = Grid20(120);
  slurm_body["executor"] = "slurm";
  const HttpResult slurm = Post(port(), "/api/sweeps", slurm_body.dump());
  ASSERT_EQ(slurm.status, 201) << slurm.body;
  EXPECT_EQ(slurm.json()["points"], 20);
  EXPECT_FALSE(slurm.json()["job_id"].get<std::string>().empty());
  const std::int64_t local_id = local.json()["id"], slurm_id = slurm.json()["id"];
  const json local_runs = local.json()["runs"];  // a named copy: the temporary dies before the loop
  for (const json& run : local_runs) WaitFinished(run.get<std::int64_t>());
  const json done = WaitSlurm(slurm_id, "finished");
  ASSERT_EQ(Count(done, "done"), 20u) << done.dump();

  const json a = Get(port(), "/api/sweeps/" + std::to_string(local_id) + "/summary").json();
  const json b = Get(port(), "/api/sweeps/" + std::to_string(slurm_id) + "/summary").json();
  EXPECT_EQ(b["executor"], "slurm");
  ASSERT_EQ(a["rows"].size(), 20u);
  EXPECT_EQ(Comparable(a), Comparable(b));
  EXPECT_EQ(b["counts"]["completed"], 20);
  for (std::size_t k = 0; k < 20; ++k) {
    const std::string local_csv = Csv(a["rows"][k]["run"]);
    ASSERT_GT(local_csv.size(), 1000u);
    EXPECT_EQ(local_csv, Csv(b["rows"][k]["run"])) << "point " << k;
    // The stored point is the ordinary scenario of the point.
    const json run = Get(port(), "/api/runs/" + b["rows"][k]["run"].dump()).json();
    EXPECT_EQ(run["scenario"]["gains"]["alpha"], a["rows"][k]["params"]["alpha"]);
    EXPECT_EQ(run["sweep_id"], slurm_id);
  }
  const std::string csv =
      Get(port(), "/api/sweeps/" + std::to_string(slurm_id) + "/summary?format=csv").body;
  EXPECT_TRUE(csv.starts_with("point,alpha,beta,run,status,final_e_norm_total,")) << csv;
  EXPECT_EQ(std::count(csv.begin(), csv.end(), '\n'), 21);
  // The spool keeps what Slurm was given.
  EXPECT_TRUE(fs::exists(spool() / std::to_string(slurm_id) / "sweep.json"));
  EXPECT_EQ(ReadFile(spool() / std::to_string(slurm_id) / "job_id"),
            slurm.json()["job_id"].get<std::string>() + "\n");
}

TEST_F(SlurmTest, CancellingStopsTheArrayInTheMiddle) {
  StartWithSlurm({"--slurm-max-parallel", "1"});
  json body = Grid20(60);
  body["executor"] = "slurm";
  const HttpResult created = Post(port(), "/api/sweeps", body.dump());
  ASSERT_EQ(created.status, 201) << created.body;
  const std::int64_t id = created.json()["id"];
  json sweep;
  for (int k = 0; k < 1500; ++k) {
    sweep = Get(port(), "/api/sweeps/" + std::to_string(id)).json();
    if (Count(sweep, "done") >= 2) break;
    std::this_thread::sleep_for(200ms);
  }
  ASSERT_GE(Count(sweep, "done"), 2u);
  const HttpResult cancel = Post(port(), "/api/sweeps/" + std::to_string(id) + "/cancel", "{}");
  EXPECT_EQ(cancel.status, 202) << cancel.body;
  const json end = WaitSlurm(id, "cancelled");
  const std::size_t done = Count(end, "done"), cancelled = Count(end, "cancelled");
  EXPECT_GE(done, 2u);
  EXPECT_GE(cancelled, 10u) << "one task at a time: most had not started";
  EXPECT_EQ(done + cancelled, 20u) << end.dump();
  const json summary = Get(port(), "/api/sweeps/" + std::to_string(id) + "/summary").json();
  EXPECT_EQ(summary["counts"]["cancelled"], cancelled);
  EXPECT_EQ(summary["finished"], done);
  EXPECT_EQ(Post(port(), "/api/sweeps/" + std::to_string(id) + "/cancel", "{}").status, 409);
}

TEST_F(SlurmTest, ARestartedServerPicksTheSweepUpWhereItStands) {
  StartWithSlurm({"--slurm-max-parallel", "1"});
  json body = Grid20(30);
  body["grid"]["beta"] = {1, 2};  // 10 points
  body["executor"] = "slurm";
  const HttpResult created = Post(port(), "/api/sweeps", body.dump());
  ASSERT_EQ(created.status, 201) << created.body;
  const std::int64_t id = created.json()["id"];
  const std::string job_id = created.json()["job_id"];
  json sweep = json::object();
  for (int k = 0; k < 1500 && Count(sweep, "done") < 1; ++k) {
    sweep = Get(port(), "/api/sweeps/" + std::to_string(id)).json();
    std::this_thread::sleep_for(200ms);
  }
  ASSERT_GE(Count(sweep, "done"), 1u);
  EXPECT_EQ(server_->Stop(SIGTERM), 0);
  // The array goes on without the server: wait until more points are on disk than were imported.
  const std::size_t imported = Count(sweep, "done");
  for (int k = 0; k < 1500 && FinishedOnDisk(id) <= imported + 1; ++k) {
    std::this_thread::sleep_for(200ms);
  }
  ASSERT_GT(FinishedOnDisk(id), imported + 1);
  StartWithSlurm({"--slurm-max-parallel", "1"});
  const json end = WaitSlurm(id, "finished");
  EXPECT_EQ(end["slurm"]["job_id"], job_id);
  EXPECT_EQ(Count(end, "done"), 10u) << end.dump();
  EXPECT_EQ(end["runs"].size(), 10u) << "each point imported once";
  std::set<std::int64_t> points;
  for (const json& run : end["runs"]) points.insert(run["point"].get<std::int64_t>());
  EXPECT_EQ(points.size(), 10u);
}

TEST_F(SlurmTest, ABreachingPointIsReportedAsBreached) {
  StartWithSlurm();
  // The formation asks for 30 m between the two robots in a 20 m wide enforced box: the region
  // only moves the formation as a whole, so it cannot keep both inside (CliTest's breach).
  json scenario = json::parse(SmallScenario(20));
  scenario["formation"]["h"][0][0] = "30";
  scenario["region"] = {{"enforce", true},
                        {"outer", {{"x", {-10, 10}}, {"y", {-10, 10}}}},
                        {"inner", {{"x", {-9, 9}}, {"y", {-9, 9}}}}};
  const json body = {{"scenario", scenario}, {"grid", {{"alpha", {2, 4}}}}, {"executor", "slurm"}};
  const HttpResult created = Post(port(), "/api/sweeps", body.dump());
  ASSERT_EQ(created.status, 201) << created.body;
  const std::int64_t id = created.json()["id"];
  const json end = WaitSlurm(id, "finished");
  EXPECT_EQ(Count(end, "done"), 2u) << "a breached run is a finished point, imported";
  const json summary = Get(port(), "/api/sweeps/" + std::to_string(id) + "/summary").json();
  ASSERT_EQ(summary["rows"].size(), 2u);
  for (const json& row : summary["rows"]) {
    EXPECT_EQ(row["status"], "breached");
    EXPECT_EQ(row["breach_robot"], 0);
    EXPECT_GT(row["breach_t"].get<double>(), 0);
    const json run = Get(port(), "/api/runs/" + row["run"].dump()).json();
    EXPECT_EQ(run["status"], "breached");
    EXPECT_EQ(run["summary"]["breach"]["t"], row["breach_t"]);
  }
  EXPECT_EQ(summary["inside"], 0);
  EXPECT_EQ(summary["inside_fraction"], 0.0);
  const std::string csv =
      Get(port(), "/api/sweeps/" + std::to_string(id) + "/summary?format=csv").body;
  EXPECT_NE(csv.find(",breached,"), std::string::npos) << csv;
}

TEST_F(SlurmTest, SweepSubmitThenImportWithoutAServer) {
  // 601 frames a point: `guk import` stores them in two transactions.
  std::ofstream(dir_ / "small.json") << SmallScenario(60);
  std::ofstream(dir_ / "sweep.json")
      << R"({"kind": "sweep", "scenario": "small.json", "grid": {"alpha": [1, 2], "beta": [1, 3]}})";
  const std::string submit = "cd '" + dir_.string() +
                             "' && '" GUK_BINARY
                             "' sweep submit sweep.json --slurm --spool spool --max-parallel 2 "
                             ">submit.txt 2>&1";
  ASSERT_EQ(std::system(submit.c_str()), 0) << ReadFile(dir_ / "submit.txt");
  EXPECT_NE(ReadFile(dir_ / "submit.txt").find("submitted 4 points as Slurm job"),
            std::string::npos);
  const fs::path folder = spool() / "cli-1";
  for (int k = 0; k < 1500; ++k) {
    int n = 0;
    for (int p = 0; p < 4; ++p)
      n += fs::exists(folder / "points" / std::to_string(p) / "summary.json");
    if (n == 4) break;
    std::this_thread::sleep_for(200ms);
  }
  const std::string import = "'" GUK_BINARY "' import '" + folder.string() + "' --db '" +
                             db().string() + "' >import.txt 2>&1";
  ASSERT_EQ(std::system(("cd '" + dir_.string() + "' && " + import).c_str()), 0)
      << ReadFile(dir_ / "import.txt");
  EXPECT_NE(ReadFile(dir_ / "import.txt").find("imported 4 point(s), 0 already there"),
            std::string::npos)
      << ReadFile(dir_ / "import.txt");
  ASSERT_EQ(std::system(("cd '" + dir_.string() + "' && " + import).c_str()), 0);
  EXPECT_NE(ReadFile(dir_ / "import.txt").find("imported 0 point(s), 4 already there"),
            std::string::npos);

  Start();
  const json sweeps = Get(port(), "/api/sweeps").json();
  ASSERT_EQ(sweeps["total"], 1);
  const std::int64_t id = sweeps["sweeps"][0]["id"];
  const json summary = Get(port(), "/api/sweeps/" + std::to_string(id) + "/summary").json();
  ASSERT_EQ(summary["rows"].size(), 4u);
  for (int k = 0; k < 4; ++k) {
    EXPECT_EQ(summary["rows"][k]["status"], "completed");
    const std::string point = "cd '" + dir_.string() +
                              "' && '" GUK_BINARY "' run sweep.json --point " + std::to_string(k) +
                              " --out p" + std::to_string(k) + " >/dev/null 2>&1";
    ASSERT_EQ(std::system(point.c_str()), 0);
    EXPECT_EQ(Csv(summary["rows"][k]["run"]),
              ReadFile(dir_ / ("p" + std::to_string(k)) / "samples.csv"))
        << "point " << k;
  }
}

TEST_F(SlurmTest, ANewSweepNeverTakesTheOutputAnEarlierSweepLeftInTheSpool) {
  // SPOOL/1 as a sweep of an earlier database left it: t_end 47 at the same gains (471 frames a
  // point), every point finished. SPOOL/2 is a symlink to a folder elsewhere.
  const json earlier = GainsSweep(47);
  fs::create_directories(spool() / "1" / "points");
  std::ofstream(spool() / "1" / "sweep.json") << earlier.dump() << '\n';
  for (std::size_t k = 0; k < 3; ++k) {
    RunPoint(spool() / "1" / "sweep.json", k, spool() / "1" / "points" / std::to_string(k));
  }
  fs::create_directories(dir_ / "elsewhere");
  fs::create_symlink(dir_ / "elsewhere", spool() / "2");

  StartWithSlurm();  // a fresh database: its first sweep is sweep 1
  json body = GainsSweep(5);
  body.erase("kind");
  body.erase("name");
  body["executor"] = "slurm";
  const HttpResult created = Post(port(), "/api/sweeps", body.dump());
  ASSERT_EQ(created.status, 201) << created.body;
  ASSERT_EQ(created.json()["id"], 1);
  const std::string folder = created.json()["spool"];
  EXPECT_TRUE(folder.starts_with((spool() / "1-").string())) << folder;
  const HttpResult second = Post(port(), "/api/sweeps", body.dump());
  ASSERT_EQ(second.status, 201) << second.body;
  ASSERT_EQ(second.json()["id"], 2);
  EXPECT_TRUE(second.json()["spool"].get<std::string>().starts_with((spool() / "2-").string()))
      << second.body;

  for (std::int64_t id : {1, 2}) {
    const json end = WaitSlurm(id, "finished");
    ASSERT_EQ(Count(end, "done"), 3u) << end.dump();
    const json summary = Get(port(), "/api/sweeps/" + std::to_string(id) + "/summary").json();
    ASSERT_EQ(summary["rows"].size(), 3u);
    for (std::size_t k = 0; k < 3; ++k) {
      const json run = Get(port(), "/api/runs/" + summary["rows"][k]["run"].dump()).json();
      EXPECT_EQ(run["summary"]["t_end"], 5.0) << "point " << k;
      EXPECT_EQ(run["summary"]["frames"], 51) << "point " << k;
      EXPECT_EQ(run["scenario"]["gains"]["alpha"], 20 + 10 * static_cast<int>(k));
      const std::string csv = Csv(summary["rows"][k]["run"]);
      EXPECT_EQ(std::count(csv.begin(), csv.end(), '\n'), 1 + 51 * 2) << "point " << k;
    }
  }
  // What was there is as it was, and nothing went through the symlink.
  EXPECT_EQ(ReadFile(spool() / "1" / "sweep.json"), earlier.dump() + "\n");
  EXPECT_TRUE(fs::is_empty(dir_ / "elsewhere"));
}

TEST_F(SlurmTest, HostileFilesInAPointFailItAndBlockNoOtherSweep) {
  // Every array is submitted held (sbatch --hold): sweep A's tasks never run, so its points/
  // holds only what this test puts there; sweep B is released and runs.
  StartWithSlurm({"--slurm-options", "--hold"});
  json body = {{"scenario", json::parse(SmallScenario(5))},
               {"grid", {{"alpha", {1, 2, 3, 4, 5, 6, 7}}}},
               {"executor", "slurm"}};
  const HttpResult a = Post(port(), "/api/sweeps", body.dump());
  ASSERT_EQ(a.status, 201) << a.body;
  body["grid"]["alpha"] = {1, 2};
  const HttpResult b = Post(port(), "/api/sweeps", body.dump());
  ASSERT_EQ(b.status, 201) << b.body;
  const std::int64_t a_id = a.json()["id"], b_id = b.json()["id"];
  const fs::path a_spool = a.json()["spool"].get<std::string>();

  // Each point's own output, made beside the spool as its task would have made it.
  for (std::size_t k = 0; k < 7; ++k) {
    RunPoint(a_spool / "sweep.json", k, dir_ / "made" / std::to_string(k));
  }
  std::ofstream(dir_ / "earlier.json") << GainsSweep(47).dump();
  RunPoint(dir_ / "earlier.json", 0, dir_ / "made" / "earlier");
  const auto point = [&](int k) { return a_spool / "points" / std::to_string(k); };
  const auto made = [&](const std::string& k, const char* name) {
    return ReadFile(dir_ / "made" / k / name);
  };
  // samples.csv first, then summary.json renamed into place: the watcher sees whole points.
  const auto plant = [&](int k, const std::function<void(const fs::path&)>& samples,
                         const std::string& summary) {
    fs::create_directories(point(k));
    samples(point(k) / "samples.csv");
    std::ofstream(point(k) / "summary.json.partial") << summary;
    fs::rename(point(k) / "summary.json.partial", point(k) / "summary.json");
  };
  const auto copy = [&](const std::string& from) {
    return [&, from](const fs::path& to) { std::ofstream(to) << made(from, "samples.csv"); };
  };
  plant(
      0, [](const fs::path& to) { ASSERT_EQ(::mkfifo(to.c_str(), 0600), 0); },
      made("0", "summary.json"));
  plant(1, copy("1"), std::string(100000, '['));
  std::string deep = made("2", "summary.json");
  deep.insert(deep.find('{') + 1,
              "\"deep\": " + std::string(10000, '[') + std::string(10000, ']') + ", ");
  plant(2, copy("2"), deep);
  plant(
      3, [](const fs::path& to) { fs::create_symlink("/dev/zero", to); },
      made("3", "summary.json"));
  plant(4, copy("earlier"), made("earlier", "summary.json"));
  std::string nan = made("5", "samples.csv");
  const std::size_t row = nan.find('\n', nan.find('\n') + 1) + 1;  // line 3: frame 0, robot 1
  const std::size_t x = nan.find(',', nan.find(',', row) + 1) + 1;
  nan.replace(x, nan.find(',', x) - x, "nan");
  plant(
      5, [&](const fs::path& to) { std::ofstream(to) << nan; }, made("5", "summary.json"));
  plant(6, copy("6"), made("6", "summary.json"));

  const std::string release = "scontrol release " + b.json()["job_id"].get<std::string>();
  ASSERT_EQ(std::system(release.c_str()), 0);
  const json b_end = WaitSlurm(b_id, "finished", 180s);
  EXPECT_EQ(Count(b_end, "done"), 2u) << "another sweep's points are imported";
  const json a_end = WaitSlurm(a_id, "finished", 60s);
  // A FIFO a process holds open for reading takes a non-blocking writer; none may.
  const int fifo = ::open((point(0) / "samples.csv").c_str(), O_WRONLY | O_NONBLOCK);
  EXPECT_LT(fifo, 0) << "the watcher is blocked reading the FIFO";
  if (fifo >= 0) ::close(fifo);
  ASSERT_EQ(a_end["slurm"]["points"].size(), 7u) << a_end.dump();
  const auto error = [&](int k) {
    const json& p = a_end["slurm"]["points"][k];
    EXPECT_EQ(p["state"], k == 6 ? "done" : "failed") << "point " << k;
    return p["error"].is_string() ? p["error"].get<std::string>() : std::string();
  };
  EXPECT_NE(error(0).find("points/0/samples.csv: is not a regular file"), std::string::npos)
      << error(0);
  EXPECT_NE(error(1).find("points/1/summary.json: JSON nesting deeper than 64 levels"),
            std::string::npos)
      << error(1);
  EXPECT_NE(error(2).find("points/2/summary.json: JSON nesting deeper than 64 levels"),
            std::string::npos)
      << error(2);
  EXPECT_NE(error(3).find("points/3/samples.csv: is a symlink"), std::string::npos) << error(3);
  EXPECT_NE(error(4).find("bytes that the scenario's 51 frames of 2 robots can take"),
            std::string::npos)
      << error(4);
  EXPECT_NE(error(5).find("points/5/samples.csv:3: x 'nan' is not a finite number"),
            std::string::npos)
      << error(5);
  EXPECT_EQ(error(6), "");
  const json summary = Get(port(), "/api/sweeps/" + std::to_string(a_id) + "/summary").json();
  EXPECT_EQ(summary["finished"], 1) << summary.dump();

  const std::string cancel = "scancel " + a.json()["job_id"].get<std::string>();
  EXPECT_EQ(std::system(cancel.c_str()), 0);
  EXPECT_EQ(server_->Stop(SIGTERM), 0) << "SIGTERM stops the server";
  // A restart finds the points as they ended, and nothing left to import.
  StartWithSlurm();
  const json again = Get(port(), "/api/sweeps/" + std::to_string(a_id)).json();
  EXPECT_EQ(Count(again, "failed"), 6u) << again.dump();
  EXPECT_EQ(Count(again, "done"), 1u) << again.dump();
}

}  // namespace
}  // namespace guk::apitest
