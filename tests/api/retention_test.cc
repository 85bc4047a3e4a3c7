// Retention through the real server: with --retain-runs the server deletes, when it starts, the
// finished runs beyond the newest N (that active runs are never deleted:
// tests/server/retention_test.cc). A run deleted while its CSV is being downloaded is deleted
// only once the download has ended: the answer is whole.

#include "tests/api/api_fixture.h"
#include "tests/api/slow_client.h"

namespace guk::apitest {
namespace {

using nlohmann::json;

// The body of a chunked answer, and whether its last chunk came.
struct Chunked {
  std::string body;
  bool last_chunk = false;
};
Chunked Dechunk(const std::string& answer) {
  Chunked out;
  std::size_t at = answer.find("\r\n\r\n");
  if (at == std::string::npos) return out;
  at += 4;
  for (;;) {
    const std::size_t line_end = answer.find("\r\n", at);
    if (line_end == std::string::npos) return out;
    const std::size_t size = std::stoul(answer.substr(at, line_end - at), nullptr, 16);
    at = line_end + 2;
    if (size == 0) {
      out.last_chunk = answer.compare(at, 2, "\r\n") == 0;
      return out;
    }
    if (answer.size() < at + size + 2) return out;
    out.body.append(answer, at, size);
    at += size + 2;
  }
}

TEST_F(ApiTest, RetainRunsDeletesAllButTheNewestFinishedRunAtStart) {
  Start();
  std::vector<std::int64_t> ids;
  for (int k = 0; k < 3; ++k) {
    ids.push_back(CreateRun(json({{"scenario", json::parse(SmallScenario())}}).dump()));
    WaitFinished(ids.back());
  }
  server_.reset();
  // The restart marks nothing interrupted (all finished); retention runs right after the start.
  Start({"--retain-runs", "1"});
  json runs;
  for (int k = 0; k < 3000; ++k) {
    runs = Get(port(), "/api/runs").json();
    if (runs["total"] == 1) break;
    std::this_thread::sleep_for(10ms);
  }
  ASSERT_EQ(runs["total"], 1) << runs.dump();
  EXPECT_EQ(runs["runs"][0]["id"], ids.back());
  EXPECT_EQ(Get(port(), "/api/runs/" + std::to_string(ids[0])).status, 404);
  EXPECT_EQ(Get(port(), "/api/runs/" + std::to_string(ids.back()) + "/samples?format=csv").status,
            200);
}

TEST_F(ApiTest, ARunDeletedDuringItsCsvDownloadIsDeletedOnlyAfterTheDownloadIsWhole) {
  Start();
  // 100 robots × 601 frames: about 19 MB of CSV, sent in pieces of 81 frames, while the
  // stored samples (6.7 MB) go in one deletion step.
  const std::int64_t id =
      CreateRun(json({{"scenario", json::parse(ChainScenario(99, 60))}}).dump());
  const json run = WaitFinished(id);
  ASSERT_EQ(run["status"], "completed") << run.dump();
  const std::int64_t frames = run["frames"];
  ASSERT_EQ(frames, 601);

  SlowClient download(port(), "/api/runs/" + std::to_string(id) + "/samples?format=csv",
                      "Connection: close\r\n");
  ASSERT_TRUE(download.connected());
  download.ReadAtLeast(64 << 10);
  ASSERT_TRUE(download.received().starts_with("HTTP/1.1 200 OK\r\n")) << download.received();
  // The download is stalled a few MB in; the run is deleted meanwhile. A write queued after
  // the deletion (a new scenario) is stored only after the deletion's first step.
  const HttpResult deleted = Http(port(), "DELETE", "/api/runs/" + std::to_string(id));
  ASSERT_EQ(deleted.status, 200) << deleted.body;
  EXPECT_EQ(Get(port(), "/api/runs/" + std::to_string(id)).status, 404) << "hidden at once";
  ASSERT_EQ(Post(port(), "/api/scenarios", SmallScenario()).status, 201);

  download.ReadToEnd();
  const Chunked csv = Dechunk(download.received());
  EXPECT_TRUE(csv.last_chunk) << "the body ends with its last chunk";
  ASSERT_FALSE(csv.body.empty());
  EXPECT_EQ(csv.body.back(), '\n') << "every row is whole";
  const auto lines = std::count(csv.body.begin(), csv.body.end(), '\n');
  EXPECT_EQ(lines, 1 + frames * 100) << "the header and a row per robot and frame";
  EXPECT_EQ(Get(port(), "/api/runs/" + std::to_string(id) + "/samples?format=csv").status, 404);
}

}  // namespace
}  // namespace guk::apitest
