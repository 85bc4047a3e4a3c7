// Storage that loses nothing and stays bounded (issue 8 items 5 and 7): ids never reused, a
// version-1 file migrated with every row kept, a samples answer read in short pieces, a large
// run deleted in steps, events capped per run, and a full database that fails the run being
// written, keeps every stored run as it was and takes writes again once a deletion freed room.

#include <sqlite3.h>

#include <chrono>
#include <thread>

#include <gtest/gtest.h>

#include "server/storage/schema.h"
#include "server/storage/store.h"
#include "server/storage/write_and_wait.h"
#include "server/storage/writer.h"
#include "tests/server/temp_db.h"

namespace guk::storage {
namespace {

NewRun TestRun(std::int64_t robots = 2, const std::string& name = "r") {
  NewRun run;
  run.name = name;
  run.scenario = R"({"version": 1})";
  run.engine_version = "0.1.0";
  run.robots = robots;
  return run;
}

std::vector<FrameRow> Frames(long first, long count, std::int64_t robots = 2) {
  std::vector<FrameRow> frames;
  for (long k = first; k < first + count; ++k) {
    FrameRow& f = frames.emplace_back();
    f.index = k;
    f.t = static_cast<double>(k) * 0.1;
    f.values.assign(static_cast<std::size_t>(robots * kValuesPerRobot), static_cast<double>(k));
  }
  return frames;
}

TEST(StoreIds, ARunIdIsNeverGivenAgainAfterItsRunIsDeleted) {
  TempDb temp;
  Store store(temp.path());
  const std::int64_t first = store.CreateRun(TestRun());
  const std::int64_t second = store.CreateRun(TestRun());
  ASSERT_TRUE(store.DeleteRun(second));
  const std::int64_t third = store.CreateRun(TestRun());
  EXPECT_GT(third, second) << "a stale DELETE of run " << second << " would hit the new run";
  // The same for scenarios and sweeps.
  const std::int64_t scenario = store.CreateScenario("s", "{}");
  const std::int64_t sweep = store.CreateSweep("w", "{}", "[]");
  store.db().Exec("DELETE FROM scenarios; DELETE FROM sweeps;");
  EXPECT_GT(store.CreateScenario("s", "{}"), scenario);
  EXPECT_GT(store.CreateSweep("w", "{}", "[]"), sweep);
  EXPECT_EQ(first, 1);
}

TEST(StoreIds, AVersion1DatabaseIsMigratedWithEveryRowAndItsSamplesKept) {
  TempDb temp;
  {
    // A file as version 1 wrote it: the first migration's tables, no AUTOINCREMENT.
    Db db(temp.path());
    db.Exec(R"sql(
CREATE TABLE scenarios (id INTEGER PRIMARY KEY, name TEXT NOT NULL, document TEXT NOT NULL,
                        created_at TEXT NOT NULL);
CREATE TABLE sweeps (id INTEGER PRIMARY KEY, name TEXT NOT NULL, scenario TEXT NOT NULL,
                     points TEXT NOT NULL, created_at TEXT NOT NULL);
CREATE TABLE runs (id INTEGER PRIMARY KEY,
  scenario_id INTEGER REFERENCES scenarios(id) ON DELETE SET NULL,
  sweep_id INTEGER REFERENCES sweeps(id) ON DELETE SET NULL, name TEXT NOT NULL,
  mode TEXT NOT NULL, status TEXT NOT NULL, scenario TEXT NOT NULL, engine_version TEXT NOT NULL,
  created_at TEXT NOT NULL, started_at TEXT, finished_at TEXT, summary TEXT, error TEXT,
  frames INTEGER NOT NULL DEFAULT 0, robots INTEGER NOT NULL);
CREATE TABLE samples (run_id INTEGER NOT NULL REFERENCES runs(id) ON DELETE CASCADE,
  frame INTEGER NOT NULL, t REAL NOT NULL, region_active INTEGER NOT NULL, data BLOB NOT NULL,
  PRIMARY KEY (run_id, frame));
CREATE INDEX samples_by_time ON samples(run_id, t, frame);
CREATE TABLE events (id INTEGER PRIMARY KEY,
  run_id INTEGER NOT NULL REFERENCES runs(id) ON DELETE CASCADE, t REAL NOT NULL,
  cmd TEXT NOT NULL, params TEXT NOT NULL, created_at TEXT NOT NULL);
INSERT INTO scenarios VALUES (3, 'saved', '{}', '2024-01-01T00:00:00.000Z');
INSERT INTO runs VALUES (7, 3, NULL, 'old', 'batch', 'completed', '{}', '0.1.0',
  '2024-01-01T00:00:00.000Z', NULL, NULL, '{"status": "completed"}', NULL, 1, 1);
INSERT INTO sweeps VALUES (2, 'w', '{}', '[{}, {}]', '2024-01-01T00:00:00.000Z');
INSERT INTO runs VALUES (8, NULL, 2, 'w 0', 'batch', 'completed', '{}', '0.1.0',
  '2024-01-01T00:00:00.000Z', NULL, NULL, NULL, NULL, 0, 1);
INSERT INTO runs VALUES (9, NULL, 2, 'w 1', 'batch', 'completed', '{}', '0.1.0',
  '2024-01-01T00:00:00.000Z', NULL, NULL, NULL, NULL, 0, 1);
INSERT INTO samples VALUES (7, 0, 0, 0, zeroblob(112));
INSERT INTO events VALUES (1, 7, 0, 'pause', '{}', '2024-01-01T00:00:00.000Z');
PRAGMA user_version = 1;
)sql");
  }
  Store store(temp.path());
  Statement version(store.db(), "PRAGMA user_version");
  version.Step();
  EXPECT_EQ(version.ColumnInt64(0), LatestSchemaVersion());
  const auto run = store.GetRun(7);
  ASSERT_TRUE(run);
  EXPECT_EQ(run->name, "old");
  EXPECT_EQ(run->scenario_id, 3);
  EXPECT_EQ(store.ReadFrames(7).size(), 1u) << "the migration must not cascade-delete samples";
  EXPECT_EQ(store.ListEvents(7).size(), 1u);
  EXPECT_FALSE(run->sweep_point) << "a run of no sweep has no point";
  // The runs of a sweep stored before the point was kept get their points in creation order.
  EXPECT_EQ(store.GetRun(8)->sweep_point, 0);
  EXPECT_EQ(store.GetRun(9)->sweep_point, 1);
  EXPECT_GT(store.CreateRun(TestRun()), 9);
}

TEST(StorePieces, PiecesTogetherAreTheFramesOfTheRange) {
  TempDb temp;
  Store store(temp.path());
  const std::int64_t id = store.CreateRun(TestRun());
  store.AppendFrames(id, Frames(0, 100));
  for (const long stride : {1L, 3L, 7L}) {
    SCOPED_TRACE(stride);
    const auto expected = store.ReadFrames(id, 0.25, 8.05, stride);
    FrameCursor cursor = store.OpenFrames(id, 0.25, 8.05, stride);
    EXPECT_EQ(cursor.frames(), static_cast<std::int64_t>(expected.size()));
    std::vector<long> got;
    while (!cursor.done()) {
      for (const FrameRow& f : store.ReadPiece(cursor, 4)) got.push_back(f.index);
    }
    std::vector<long> want;
    for (const FrameRow& f : expected) want.push_back(f.index);
    EXPECT_EQ(got, want);
  }
  // The range is fixed when it opens: frames stored later are not in the answer.
  FrameCursor cursor = store.OpenFrames(id, -1e300, 1e300, 1);
  store.AppendFrames(id, Frames(100, 10));
  std::size_t read = 0;
  while (!cursor.done()) read += store.ReadPiece(cursor, 64).size();
  EXPECT_EQ(read, 100u);
}

TEST(StorePieces, NoReadSnapshotIsHeldBetweenPieces) {
  TempDb temp;
  Store writer(temp.path());
  const std::int64_t id = writer.CreateRun(TestRun());
  writer.AppendFrames(id, Frames(0, 2000));
  Store reader(temp.path());
  FrameCursor cursor = reader.OpenFrames(id, -1e300, 1e300, 1);
  ASSERT_EQ(reader.ReadPiece(cursor, 10).size(), 10u);
  // Between two pieces the reader holds nothing, so a checkpoint can take the whole WAL.
  writer.AppendFrames(id, Frames(2000, 10));
  int log = -1, checkpointed = -1;
  ASSERT_EQ(sqlite3_wal_checkpoint_v2(writer.db().handle(), nullptr, SQLITE_CHECKPOINT_TRUNCATE,
                                      &log, &checkpointed),
            SQLITE_OK);
  EXPECT_EQ(log, 0) << "a reader between pieces pinned the WAL";
}

TEST(StoreDelete, ARunIsHiddenAtOnceAndDeletedInSteps) {
  TempDb temp;
  // A step deletes whole blocks of sealed frames: here 100 frames each.
  StoreOptions options;
  options.frames_per_block = 100;
  Store store(temp.path(), options);
  const std::int64_t id = store.CreateRun(TestRun());
  store.AppendFrames(id, Frames(0, 1000));
  store.AddEvent(id, 0, "pause", "{}");
  ASSERT_TRUE(store.MarkRunDeleted(id));
  EXPECT_FALSE(store.GetRun(id));
  EXPECT_FALSE(store.RunExists(id));
  EXPECT_EQ(store.ListRuns(-1, 0).total, 0);
  EXPECT_FALSE(store.MarkRunDeleted(id)) << "deleted once";
  EXPECT_EQ(store.DeletedRuns().size(), 1u);
  EXPECT_EQ(store.DeleteSamplesPiece(id, 300), 300);
  EXPECT_EQ(store.DeleteSamplesPiece(id, 300), 300);
  EXPECT_EQ(store.DeleteSamplesPiece(id, 600), 400);
  EXPECT_EQ(store.DeleteSamplesPiece(id, 600), 0);
  EXPECT_TRUE(store.PurgeRun(id));
  EXPECT_TRUE(store.DeletedRuns().empty());
  EXPECT_EQ(store.CountEvents(id), 0);
}

TEST(StoreDelete, TheWriterDeletesStepByStepAndOtherWritesGoBetween) {
  TempDb temp;
  WriterOptions options;
  options.delete_step_bytes = 100 * 2 * kValuesPerRobot * 8;  // 100 frames of 2 robots a step
  options.store.frames_per_block = 100;                       // one sealed block a step
  StoreWriter writer(temp.path(), options);
  const std::int64_t big = SubmitAndWait(writer, [](Store& s) { return s.CreateRun(TestRun()); });
  writer.AppendFrames(big, Frames(0, 1000));
  writer.Flush();
  const auto transactions_before = writer.stats().transactions;
  EXPECT_TRUE(DeleteRunAndWait(writer, big));
  Store reader(temp.path());
  EXPECT_FALSE(reader.GetRun(big)) << "hidden once the deletion is answered";
  // Another write queued now is done before the deletion is through.
  const std::int64_t other = SubmitAndWait(writer, [](Store& s) { return s.CreateRun(TestRun()); });
  EXPECT_GT(other, big);
  for (int k = 0; k < 500 && !reader.DeletedRuns().empty(); ++k) {
    std::this_thread::sleep_for(std::chrono::milliseconds(10));
  }
  EXPECT_TRUE(reader.DeletedRuns().empty());
  EXPECT_GE(writer.stats().transactions - transactions_before, 10u) << "ten steps of 100 frames";
  EXPECT_FALSE(DeleteRunAndWait(writer, big));
}

TEST(StoreEvents, EventsAreCappedPerRunAndPaged) {
  TempDb temp;
  StoreOptions options;
  options.max_events_per_run = 5;
  Store store(temp.path(), options);
  const std::int64_t id = store.CreateRun(TestRun());
  for (int k = 0; k < 5; ++k) store.AddEvent(id, k, "step", "{}");
  EXPECT_THROW(store.AddEvent(id, 5, "step", "{}"), EventLimitReached);
  EXPECT_EQ(store.CountEvents(id), 5);
  const auto page = store.ListEvents(id, 2, 3);
  ASSERT_EQ(page.size(), 2u);
  EXPECT_EQ(page[0].t, 3);
  EXPECT_EQ(page[1].t, 4);
}

TEST(StoreFull, AFullDatabaseFailsTheRunBeingWrittenAndKeepsTheRest) {
  TempDb temp;
  std::int64_t kept = 0;
  {
    Store store(temp.path());
    kept = store.CreateRun(TestRun(2, "kept"));
    store.AppendFrames(kept, Frames(0, 50));
    store.FinishRun(kept, RunStatus::kCompleted, R"({"status": "completed"})", std::nullopt);
  }
  Store reader(temp.path());
  const auto kept_frames = reader.ReadFrames(kept);
  const std::int64_t used = reader.UsedBytes();
  WriterOptions options;
  options.max_db_bytes = used + 64 * 1024;  // room for a few hundred small frames
  std::vector<std::string> errors;
  options.on_error = [&errors](const std::string& message) { errors.push_back(message); };
  StoreWriter writer(temp.path(), options);
  const std::int64_t id = SubmitAndWait(writer, [](Store& s) { return s.CreateRun(TestRun(10)); });
  for (long k = 0; k < 400; k += 20) writer.AppendFrames(id, Frames(k, 20, 10));
  writer.Flush();
  ASSERT_TRUE(writer.RunFault(id)) << "the frames did not fill the database";
  EXPECT_NE(writer.RunFault(id)->find("full"), std::string::npos) << *writer.RunFault(id);
  EXPECT_TRUE(writer.health().degraded);
  EXPECT_FALSE(errors.empty());
  // The run ends failed with the reason, whatever the engine said.
  writer.FinishRun(id, RunStatus::kCompleted, R"({"status": "completed"})", std::nullopt);
  writer.Flush();
  const auto failed = reader.GetRun(id);
  ASSERT_TRUE(failed);
  EXPECT_EQ(failed->status, RunStatus::kFailed);
  ASSERT_TRUE(failed->error);
  EXPECT_NE(failed->error->find("storage: "), std::string::npos) << *failed->error;
  // What is stored of it is a prefix: no gaps.
  const auto stored = reader.ReadFrames(id);
  EXPECT_GE(stored.size(), 8u);
  for (std::size_t k = 0; k < stored.size(); ++k) EXPECT_EQ(stored[k].index, static_cast<long>(k));
  // Reads go on, and the run stored before is as it was.
  EXPECT_EQ(reader.ReadFrames(kept).size(), kept_frames.size());
  EXPECT_EQ(reader.GetRun(kept)->status, RunStatus::kCompleted);
  // Deleting frees room, and writes work again.
  EXPECT_TRUE(DeleteRunAndWait(writer, id));
  for (int k = 0; k < 500 && !reader.DeletedRuns().empty(); ++k) {
    std::this_thread::sleep_for(std::chrono::milliseconds(10));
  }
  EXPECT_FALSE(writer.health().degraded);
  const std::int64_t next =
      SubmitAndWait(writer, [](Store& s) { return s.CreateRun(TestRun(10)); });
  writer.AppendFrames(next, Frames(0, 8, 10));  // less than the deleted run had stored
  writer.Flush();
  EXPECT_FALSE(writer.RunFault(next)) << errors.back();
  EXPECT_EQ(reader.ReadFrames(next).size(), 8u);
}

// The file may not grow from here on, as on a full disk (the limit is the connection's, so it
// is not the writer's --max-db-bytes quota), and the filler run's frames take every free page.
void FillTheDisk(StoreWriter& writer, std::int64_t filler) {
  SubmitAndWait(writer, [](Store& s) {
    Statement pages(s.db(), "PRAGMA page_count");
    pages.Step();
    Statement size(s.db(), "PRAGMA page_size");
    size.Step();
    s.LimitBytes(pages.ColumnInt64(0) * size.ColumnInt64(0));
  });
  for (long k = 1000000; k < 1100000 && !writer.RunFault(filler); k += 20) {
    writer.AppendFrames(filler, Frames(k, 20, 10));
    writer.Flush();
  }
  ASSERT_TRUE(writer.RunFault(filler)) << "the database did not fill up";
}

std::int64_t FreePages(Store& store) {
  Statement free(store.db(), "PRAGMA freelist_count");
  free.Step();
  return free.ColumnInt64(0);
}

// A scenario document too large for a page: rewriting its row needs new overflow pages.
NewRun RunWithLargeScenario() {
  NewRun run = TestRun(2, "large");
  run.scenario = R"({"version": 1, "pad": ")" + std::string(100000, 'x') + "\"}";
  return run;
}

TEST(StoreFull, AnEndWithNoRoomForItsSummaryIsStoredAsFailedAtOnce) {
  TempDb temp;
  WriterOptions options;
  options.on_error = [](const std::string&) {};
  StoreWriter writer(temp.path(), options);
  const std::int64_t filler =
      SubmitAndWait(writer, [](Store& s) { return s.CreateRun(TestRun(10, "filler")); });
  const std::int64_t id = SubmitAndWait(writer, [](Store& s) { return s.CreateRun(TestRun()); });
  writer.AppendFrames(id, Frames(0, 10));
  writer.Flush();
  FillTheDisk(writer, filler);
  const std::string summary =
      R"({"status": "completed", "pad": ")" + std::string(200000, 'x') + "\"}";
  writer.FinishRun(id, RunStatus::kCompleted, summary, std::nullopt);
  writer.Flush();
  Store reader(temp.path());
  const auto run = reader.GetRun(id);
  ASSERT_TRUE(run);
  EXPECT_EQ(run->status, RunStatus::kFailed) << "the run stayed " << RunStatusName(run->status);
  EXPECT_FALSE(run->summary) << "the summary is what did not fit";
  ASSERT_TRUE(run->error);
  EXPECT_NE(run->error->find("storage: the end of the run (completed) could not be stored: the "
                             "database is full"),
            std::string::npos)
      << *run->error;
  EXPECT_TRUE(run->finished_at);
  EXPECT_EQ(writer.UnstoredEnds(), 0u);
  EXPECT_TRUE(writer.RunFault(id)) << "the run manager tells its viewers `failed`";
  EXPECT_TRUE(writer.health().degraded);
  EXPECT_EQ(reader.ReadFrames(id).size(), 10u) << "its frames are kept";
}

TEST(StoreFull, AnEndThatFindsNoRoomAtAllIsStoredAsFailedOnceADeletionFreesRoom) {
  TempDb temp;
  WriterOptions options;
  options.on_error = [](const std::string&) {};
  StoreWriter writer(temp.path(), options);
  const std::int64_t filler =
      SubmitAndWait(writer, [](Store& s) { return s.CreateRun(TestRun(10, "filler")); });
  writer.AppendFrames(filler, Frames(0, 200, 10));  // about 220 KB
  const std::int64_t id =
      SubmitAndWait(writer, [](Store& s) { return s.CreateRun(RunWithLargeScenario()); });
  writer.UpdateRunStatus(id, RunStatus::kRunning);
  writer.AppendFrames(id, Frames(0, 10));
  writer.Flush();
  Store reader(temp.path());
  FillTheDisk(writer, filler);
  ASSERT_LT(FreePages(reader), 20) << "the free pages would take the end";
  writer.FinishRun(id, RunStatus::kCompleted, R"({"status": "completed"})", std::nullopt);
  writer.Flush();
  // Not even the smallest end fits (its row is rewritten with its 100 KB scenario): it waits.
  EXPECT_EQ(reader.GetRun(id)->status, RunStatus::kRunning);
  EXPECT_EQ(writer.UnstoredEnds(), 1u);
  EXPECT_TRUE(writer.health().degraded);
  // Deleting the other run frees its pages, and the end is stored.
  EXPECT_TRUE(DeleteRunAndWait(writer, filler));
  for (int k = 0; k < 1000 && reader.GetRun(id)->status == RunStatus::kRunning; ++k) {
    std::this_thread::sleep_for(std::chrono::milliseconds(10));
  }
  const auto run = reader.GetRun(id);
  EXPECT_EQ(run->status, RunStatus::kFailed) << "still " << RunStatusName(run->status);
  ASSERT_TRUE(run->error);
  EXPECT_NE(run->error->find("storage: the end of the run (completed) could not be stored"),
            std::string::npos)
      << *run->error;
  EXPECT_EQ(writer.UnstoredEnds(), 0u);
  EXPECT_EQ(reader.ReadFrames(id).size(), 10u);
}

TEST(StoreFull, OurOwnQuotaMakesRoomForARunsEnd) {
  // With --max-db-bytes (not a full disk) the end may go past the quota by its row.
  TempDb temp;
  std::int64_t id = 0;
  {
    StoreWriter writer(temp.path());
    id = SubmitAndWait(writer, [](Store& s) { return s.CreateRun(RunWithLargeScenario()); });
    writer.Flush();
  }
  Store reader(temp.path());
  WriterOptions options;
  options.max_db_bytes = reader.UsedBytes();
  options.on_error = [](const std::string&) {};
  StoreWriter writer(temp.path(), options);
  writer.FinishRun(id, RunStatus::kCompleted, R"({"status": "completed"})", std::nullopt);
  writer.Flush();
  EXPECT_EQ(reader.GetRun(id)->status, RunStatus::kFailed);
  EXPECT_EQ(writer.UnstoredEnds(), 0u);
  // The quota holds again for everything else: the file may not grow past its size now (SQLite
  // does not lower the limit below it).
  const auto [max_pages, pages] = SubmitAndWait(writer, [](Store& s) {
    Statement max(s.db(), "PRAGMA max_page_count");
    max.Step();
    Statement count(s.db(), "PRAGMA page_count");
    count.Step();
    return std::pair{max.ColumnInt64(0), count.ColumnInt64(0)};
  });
  EXPECT_EQ(max_pages, pages);
}

TEST(StoreFull, AnEndStillWaitingWhenTheServerStopsIsInterruptedAtTheNextStart) {
  TempDb temp;
  std::int64_t id = 0;
  {
    WriterOptions options;
    options.on_error = [](const std::string&) {};
    StoreWriter writer(temp.path(), options);
    const std::int64_t filler =
        SubmitAndWait(writer, [](Store& s) { return s.CreateRun(TestRun(10, "filler")); });
    id = SubmitAndWait(writer, [](Store& s) { return s.CreateRun(RunWithLargeScenario()); });
    writer.UpdateRunStatus(id, RunStatus::kRunning);
    writer.Flush();
    FillTheDisk(writer, filler);
    writer.FinishRun(id, RunStatus::kCompleted, std::nullopt, std::nullopt);
    writer.Flush();
    ASSERT_EQ(writer.UnstoredEnds(), 1u);
  }  // the last try when the writer stops finds no room either
  Store store(temp.path());
  EXPECT_EQ(store.GetRun(id)->status, RunStatus::kRunning);
  EXPECT_EQ(store.MarkInterrupted(), 2) << "the filler and the run";
  EXPECT_EQ(store.GetRun(id)->status, RunStatus::kInterrupted);
}

}  // namespace
}  // namespace guk::storage
