// A run's frames sealed in blocks (store_samples.cc) read exactly as frames stored one row each,
// the format every database before blocks holds.

#include <sqlite3.h>

#include <bit>
#include <cmath>
#include <cstdint>
#include <string>
#include <vector>

#include <gtest/gtest.h>

#include "server/storage/schema.h"
#include "server/storage/store.h"
#include "server/storage/write_and_wait.h"
#include "server/storage/writer.h"
#include "tests/server/temp_db.h"

namespace guk::storage {
namespace {

NewRun ThreeRobotRun() {
  NewRun run;
  run.name = "three robots";
  run.scenario = R"({"version": 1})";
  run.engine_version = "0.1.0";
  run.robots = 3;
  return run;
}

// Frame k at t = k · 0.1 (as a run writes it), with trajectory-like values and the region on
// between frames 40 and 90.
std::vector<FrameRow> Trajectory(long first, long count) {
  std::vector<FrameRow> frames;
  for (long k = first; k < first + count; ++k) {
    FrameRow& frame = frames.emplace_back();
    frame.index = k;
    frame.t = static_cast<double>(k) * 0.1;
    frame.region_active = k >= 40 && k < 90;
    for (int j = 0; j < 3 * kValuesPerRobot; ++j) {
      frame.values.push_back(j % 5 == 0 ? 0.0 : std::cos(frame.t * (j + 1) / 7.0) / (j + 1));
    }
  }
  return frames;
}

std::int64_t Count(Store& store, const std::string& sql) {
  Statement s(store.db(), sql);
  s.Step();
  return s.ColumnInt64(0);
}

void ExpectSameFrames(const std::vector<FrameRow>& got, const std::vector<FrameRow>& want,
                      const std::string& what) {
  ASSERT_EQ(got.size(), want.size()) << what;
  for (std::size_t i = 0; i < want.size(); ++i) {
    ASSERT_EQ(got[i].index, want[i].index) << what << ", frame " << i;
    ASSERT_EQ(std::bit_cast<std::uint64_t>(got[i].t), std::bit_cast<std::uint64_t>(want[i].t));
    ASSERT_EQ(got[i].region_active, want[i].region_active) << what << ", frame " << i;
    ASSERT_EQ(got[i].values.size(), want[i].values.size());
    for (std::size_t j = 0; j < want[i].values.size(); ++j) {
      ASSERT_EQ(std::bit_cast<std::uint64_t>(got[i].values[j]),
                std::bit_cast<std::uint64_t>(want[i].values[j]))
          << what << ", frame " << i << ", value " << j;
    }
  }
}

// The frames a reader of every range and stride gets, piece by piece.
std::vector<FrameRow> ReadInPieces(Store& store, std::int64_t run, double from, double to,
                                   long stride, std::size_t piece) {
  std::vector<FrameRow> frames;
  FrameCursor cursor = store.OpenFrames(run, from, to, stride);
  while (!cursor.done()) {
    const auto got = store.ReadPiece(cursor, piece);
    if (got.empty()) break;
    frames.insert(frames.end(), got.begin(), got.end());
  }
  return frames;
}

TEST(StoreSamples, FullBlocksAreSealedAndTheRestWaitsForTheEnd) {
  TempDb temp;
  StoreOptions options;
  options.frames_per_block = 16;
  Store store(temp.path(), options);
  const std::int64_t run = store.CreateRun(ThreeRobotRun());
  for (long k = 0; k < 70; k += 10) store.AppendFrames(run, Trajectory(k, 10));  // 70 frames
  EXPECT_EQ(Count(store, "SELECT COUNT(*) FROM sample_blocks"), 4);
  EXPECT_EQ(Count(store, "SELECT SUM(frames) FROM sample_blocks"), 64);
  EXPECT_EQ(Count(store, "SELECT COUNT(*) FROM samples"), 6);
  EXPECT_EQ(Count(store, "SELECT MIN(frame) FROM samples"), 64);
  ExpectSameFrames(store.ReadFrames(run), Trajectory(0, 70), "sealed and unsealed");
  EXPECT_EQ(store.SealFrames(run), 6);
  EXPECT_EQ(Count(store, "SELECT COUNT(*) FROM samples"), 0);
  EXPECT_EQ(store.SealFrames(run), 0);
  ExpectSameFrames(store.ReadFrames(run), Trajectory(0, 70), "all sealed");
  EXPECT_EQ(store.GetRun(run)->frames, 70);
}

TEST(StoreSamples, EveryRangeStrideAndPieceReadsAsUnsealedFrames) {
  // The same run stored twice: sealed in blocks of 16 (with an unsealed tail) and one row per
  // frame (blocks larger than the run): each read must return the same frames.
  TempDb temp;
  StoreOptions sealed_options, unsealed_options;
  sealed_options.frames_per_block = 16;
  unsealed_options.frames_per_block = 1 << 20;
  Store sealed(temp.path(), sealed_options);
  Store unsealed(temp.path(), unsealed_options);
  const std::int64_t a = sealed.CreateRun(ThreeRobotRun());
  const std::int64_t b = unsealed.CreateRun(ThreeRobotRun());
  sealed.AppendFrames(a, Trajectory(0, 100));
  unsealed.AppendFrames(b, Trajectory(0, 100));
  ASSERT_EQ(Count(sealed, "SELECT COUNT(*) FROM samples WHERE run_id = " + std::to_string(b)), 100);
  ASSERT_EQ(Count(sealed, "SELECT COUNT(*) FROM samples WHERE run_id = " + std::to_string(a)), 4);
  for (const auto& [from, to] : std::vector<std::pair<double, double>>{{-1e300, 1e300},
                                                                       {0, 0},
                                                                       {0.3, 0.3},
                                                                       {1.55, 1.65},
                                                                       {1.6, 3.2},
                                                                       {3.15, 3.17},
                                                                       {3.2, 9.9},
                                                                       {9.6, 20},
                                                                       {5, 1},
                                                                       {20, 30},
                                                                       {0.05, 0.06}}) {
    for (long stride : {1L, 2L, 3L, 16L, 17L, 1000L}) {
      const std::string what = "from " + std::to_string(from) + " to " + std::to_string(to) +
                               " stride " + std::to_string(stride);
      const auto want = unsealed.ReadFrames(b, from, to, stride);
      ExpectSameFrames(sealed.ReadFrames(a, from, to, stride), want, what);
      for (std::size_t piece : {1u, 5u, 16u, 40u}) {
        ExpectSameFrames(ReadInPieces(sealed, a, from, to, stride, piece), want,
                         what + " pieces of " + std::to_string(piece));
      }
    }
  }
}

TEST(StoreSamples, AFrameAtOrBelowASealedBlockIsRefusedAndNothingIsWritten) {
  TempDb temp;
  StoreOptions options;
  options.frames_per_block = 16;
  Store store(temp.path(), options);
  const std::int64_t run = store.CreateRun(ThreeRobotRun());
  store.AppendFrames(run, Trajectory(0, 20));
  try {
    store.AppendFrames(run, Trajectory(20, 2));
    store.AppendFrames(run, Trajectory(10, 1));
    FAIL() << "stored frame 10 twice";
  } catch (const DbError& e) {
    EXPECT_EQ(e.code(), SQLITE_CONSTRAINT_PRIMARYKEY);
    EXPECT_NE(std::string(e.what()).find("frame 10 of run " + std::to_string(run) +
                                         " is at or below frame 15, the last one sealed"),
              std::string::npos)
        << e.what();
  }
  EXPECT_THROW(store.AppendFrames(run, Trajectory(21, 1)), DbError) << "unsealed duplicate";
  ExpectSameFrames(store.ReadFrames(run), Trajectory(0, 22), "after the refusals");
  EXPECT_EQ(store.GetRun(run)->frames, 22);
}

TEST(StoreSamples, ADatabaseWrittenBeforeBlocksReadsAndTakesNewFrames) {
  // A version-4 file: every frame one row of little-endian doubles in samples.
  TempDb temp;
  std::int64_t run = 0;
  {
    StoreOptions options;
    options.frames_per_block = 1 << 20;
    Store store(temp.path(), options);
    run = store.CreateRun(ThreeRobotRun());
    store.AppendFrames(run, Trajectory(0, 600));
  }
  {
    Db db(temp.path());
    db.Exec("DROP TABLE sample_blocks; PRAGMA user_version=4");
  }
  Store store(temp.path());  // migrates to 5; blocks of 512
  EXPECT_EQ(SchemaVersion(store.db()), 5);
  EXPECT_EQ(Count(store, "SELECT COUNT(*) FROM samples"), 600);
  ExpectSameFrames(store.ReadFrames(run), Trajectory(0, 600), "old rows");
  ExpectSameFrames(
      store.ReadFrames(run, 10, 20, 7),
      [] {
        std::vector<FrameRow> every7;
        for (long k = 100; k <= 200; k += 7) every7.push_back(Trajectory(k, 1)[0]);
        return every7;
      }(),
      "old rows, a range");
  // Appending to the old run seals its oldest 512 rows together with nothing new lost.
  store.AppendFrames(run, Trajectory(600, 5));
  EXPECT_EQ(Count(store, "SELECT COUNT(*) FROM sample_blocks"), 1);
  EXPECT_EQ(Count(store, "SELECT COUNT(*) FROM samples"), 93);
  ExpectSameFrames(store.ReadFrames(run), Trajectory(0, 605), "old rows and a block");
}

TEST(StoreSamples, TheWriterSealsTheLastFramesWhenTheRunEnds) {
  TempDb temp;
  WriterOptions options;
  options.store.frames_per_block = 64;
  StoreWriter writer(temp.path(), options);
  const std::int64_t run =
      SubmitAndWait(writer, [](Store& store) { return store.CreateRun(ThreeRobotRun()); });
  for (const FrameRow& frame : Trajectory(0, 150)) writer.AppendFrame(run, frame);
  writer.Flush();
  Store reader(temp.path());
  EXPECT_EQ(Count(reader, "SELECT COUNT(*) FROM samples"), 22);
  writer.FinishRun(run, RunStatus::kCompleted, std::nullopt, std::nullopt);
  writer.Flush();
  EXPECT_EQ(Count(reader, "SELECT COUNT(*) FROM samples"), 0);
  EXPECT_EQ(Count(reader, "SELECT COUNT(*) FROM sample_blocks"), 3);
  EXPECT_EQ(reader.GetRun(run)->status, RunStatus::kCompleted);
  ExpectSameFrames(reader.ReadFrames(run), Trajectory(0, 150), "after the end");
}

TEST(StoreSamples, DeletingARunDeletesItsBlocks) {
  TempDb temp;
  StoreOptions options;
  options.frames_per_block = 16;
  Store store(temp.path(), options);
  const std::int64_t run = store.CreateRun(ThreeRobotRun());
  const std::int64_t kept = store.CreateRun(ThreeRobotRun());
  store.AppendFrames(run, Trajectory(0, 50));
  store.AppendFrames(kept, Trajectory(0, 20));
  ASSERT_TRUE(store.DeleteRun(run));
  EXPECT_EQ(
      Count(store, "SELECT COUNT(*) FROM sample_blocks WHERE run_id = " + std::to_string(run)), 0);
  EXPECT_EQ(Count(store, "SELECT COUNT(*) FROM samples WHERE run_id = " + std::to_string(run)), 0);
  ExpectSameFrames(store.ReadFrames(kept), Trajectory(0, 20), "the other run");
}

}  // namespace
}  // namespace guk::storage
