// Retention (server/storage/retention.h): which runs go, which never do, and that the space of
// the deleted ones goes back to the file system.

#include "server/storage/retention.h"

#include <filesystem>

#include <gtest/gtest.h>

#include "server/storage/sqlite.h"
#include "server/storage/write_and_wait.h"
#include "server/storage/writer.h"
#include "tests/server/temp_db.h"

namespace guk::storage {
namespace {

std::int64_t AddRun(Store& store, RunStatus status, const std::string& finished_at, int frames) {
  NewRun run;
  run.name = "r";
  run.scenario = R"({"name": "a retention test run"})";
  run.engine_version = "test";
  run.robots = 2;
  const std::int64_t id = store.CreateRun(run);
  std::vector<FrameRow> rows;
  for (int k = 0; k < frames; ++k) {
    rows.push_back({k, 0.1 * k, false, std::vector<double>(2 * 14, 0.5 + k)});
  }
  if (!rows.empty()) store.AppendFrames(id, rows);
  if (status == RunStatus::kRunning || status == RunStatus::kPaused) {
    store.UpdateRunStatus(id, RunStatus::kRunning);
    if (status == RunStatus::kPaused) store.UpdateRunStatus(id, status);
  } else if (status != RunStatus::kQueued) {
    store.FinishRun(id, status, std::nullopt, std::nullopt, finished_at);
  }
  return id;
}

TEST(RetentionTest, KeepsTheNewestFinishedRunsAndNeverAnActiveOne) {
  TempDb temp;
  Store store(temp.path());
  const std::string at = "2026-12-01T00:00:00.000Z";
  const std::int64_t running = AddRun(store, RunStatus::kRunning, at, 0);
  const std::int64_t old_done = AddRun(store, RunStatus::kCompleted, at, 0);
  const std::int64_t queued = AddRun(store, RunStatus::kQueued, at, 0);
  const std::int64_t failed = AddRun(store, RunStatus::kFailed, at, 0);
  const std::int64_t paused = AddRun(store, RunStatus::kPaused, at, 0);
  const std::int64_t newest = AddRun(store, RunStatus::kCancelled, at, 0);
  EXPECT_EQ(DeleteExpiredRuns(store, {2, 0}), 1);
  EXPECT_FALSE(store.RunExists(old_done));
  for (const std::int64_t id : {running, queued, failed, paused, newest}) {
    EXPECT_TRUE(store.RunExists(id)) << id;
  }
  EXPECT_EQ(DeleteExpiredRuns(store, {2, 0}), 0) << "nothing more to do";
  EXPECT_EQ(DeleteExpiredRuns(store, {}), 0) << "no policy deletes nothing";
}

TEST(RetentionTest, DeletesRunsFinishedLongerAgoThanTheDays) {
  TempDb temp;
  Store store(temp.path());
  const std::int64_t ancient = AddRun(store, RunStatus::kCompleted, "2026-11-01T00:00:00.000Z", 0);
  const std::int64_t week = AddRun(store, RunStatus::kBreached, "2026-12-09T00:00:00.000Z", 0);
  const std::int64_t today = AddRun(store, RunStatus::kCompleted, "2026-12-16T07:00:00.000Z", 0);
  const std::int64_t active = AddRun(store, RunStatus::kRunning, "", 0);
  const std::string now = "2026-12-16T08:00:00.000Z";
  EXPECT_EQ(DeleteExpiredRuns(store, {0, 10}, now), 1);
  EXPECT_FALSE(store.RunExists(ancient));
  EXPECT_TRUE(store.RunExists(week));
  EXPECT_EQ(DeleteExpiredRuns(store, {0, 0.5}, now), 1);
  EXPECT_FALSE(store.RunExists(week));
  EXPECT_TRUE(store.RunExists(today));
  EXPECT_TRUE(store.RunExists(active)) << "a running run is never deleted, however old";
}

TEST(RetentionTest, TheSpaceOfDeletedRunsGoesBackToTheFileSystem) {
  TempDb temp;
  // One row per frame (no block is full), so that the runs take many pages.
  StoreOptions rows;
  rows.frames_per_block = 1 << 20;
  {
    Store store(temp.path(), rows);
    const std::string at = "2026-12-01T00:00:00.000Z";
    for (int k = 0; k < 3; ++k) AddRun(store, RunStatus::kCompleted, at, 4000);
    const std::int64_t kept = AddRun(store, RunStatus::kCompleted, at, 10);
    EXPECT_EQ(DeleteExpiredRuns(store, {1, 0}), 3);
    EXPECT_TRUE(store.RunExists(kept));
  }
  ReclaimSpace(temp.path());  // converts to incremental auto_vacuum, WAL checkpointed
  const auto after_first = std::filesystem::file_size(temp.path());
  std::error_code no_wal;  // removed with the last connection, or truncated
  const std::uintmax_t wal = std::filesystem::file_size(temp.path() + "-wal", no_wal);
  EXPECT_TRUE(no_wal || wal == 0) << wal << " bytes of WAL left";
  {
    Store store(temp.path(), rows);
    for (int k = 0; k < 3; ++k)
      AddRun(store, RunStatus::kCompleted, "2026-12-02T00:00:00.000Z", 4000);
    Store(temp.path()).db().Exec("PRAGMA wal_checkpoint(TRUNCATE)");
  }
  const auto grown = std::filesystem::file_size(temp.path());
  ASSERT_GT(grown, after_first + 100'000) << "3 × 4000 frames take room";
  {
    Store store(temp.path());
    EXPECT_EQ(DeleteExpiredRuns(store, {1, 0}), 3);  // the small one and two of the large ones
  }
  EXPECT_GT(ReclaimSpace(temp.path()), 100) << "incremental vacuum gave pages back";
  // One large run of three is left: the file is about a third of what it was.
  EXPECT_LT(std::filesystem::file_size(temp.path()), after_first + (grown - after_first) / 2);
}

// Retention through the server's writer: a run whose samples a download holds is hidden at
// once, its samples stay until the hold ends, and then they go.
TEST(RetentionTest, ARunBeingDownloadedLosesItsSamplesOnlyOnceTheDownloadEnds) {
  TempDb temp;
  std::int64_t downloaded = 0;
  std::int64_t unread = 0;
  {
    Store store(temp.path());
    const std::string at = "2026-12-01T00:00:00.000Z";
    downloaded = AddRun(store, RunStatus::kCompleted, at, 300);
    unread = AddRun(store, RunStatus::kCompleted, at, 300);
    AddRun(store, RunStatus::kCompleted, at, 1);
  }
  StoreWriter writer(temp.path());
  StoreOptions read_only;
  read_only.read_only = true;
  Store reader(temp.path(), read_only);
  std::shared_ptr<const void> hold = writer.HoldSamples(downloaded);
  ASSERT_TRUE(hold);
  FrameCursor cursor = reader.OpenFrames(downloaded, -1e300, 1e300, 1);
  EXPECT_EQ(reader.ReadPiece(cursor, 100).size(), 100u);

  const std::int64_t deleted = SubmitAndWait(writer, [&writer](Store& s) {
    return DeleteExpiredRuns(s, {1, 0}, "now", &writer);
  });
  EXPECT_EQ(deleted, 2);
  EXPECT_FALSE(reader.RunExists(downloaded)) << "hidden from every read at once";
  EXPECT_FALSE(reader.RunExists(unread));
  EXPECT_TRUE(reader.ReadFrames(unread).empty()) << "deleted at once, samples and all";
  EXPECT_EQ(reader.ReadPiece(cursor, 1000).size(), 200u) << "the download gets every frame";
  EXPECT_TRUE(cursor.done());
  EXPECT_EQ(reader.DeletedRuns().size(), 1u) << "the held run waits, hidden";

  hold.reset();  // the download has ended
  // Each step of the deletion queues the next before it counts as written.
  for (int step = 0; step < 10 && !reader.DeletedRuns().empty(); ++step) writer.Flush();
  EXPECT_TRUE(reader.ReadFrames(downloaded).empty());
  EXPECT_TRUE(reader.DeletedRuns().empty()) << "its row is gone too";
}

}  // namespace
}  // namespace guk::storage
