#include "server/storage/writer.h"
#include "server/storage/write_and_wait.h"

#include <sqlite3.h>

#include <atomic>
#include <chrono>
#include <future>
#include <mutex>
#include <string>
#include <thread>
#include <vector>

#include <gtest/gtest.h>
#include <boost/asio/post.hpp>
#include <boost/asio/thread_pool.hpp>

#include "tests/server/temp_db.h"

namespace guk::storage {
namespace {

using std::chrono::milliseconds;

NewRun OneRobotRun() {
  NewRun run;
  run.name = "one robot";
  run.scenario = R"({"version": 1})";
  run.engine_version = "test";
  run.robots = 1;
  return run;
}

FrameRow MakeFrame(long k) {
  FrameRow frame;
  frame.index = k;
  frame.t = static_cast<double>(k) * 0.01;
  frame.region_active = k % 3 == 0;
  for (int j = 0; j < kValuesPerRobot; ++j) {
    frame.values.push_back(static_cast<double>(k) * 0.1 + static_cast<double>(j) * 1e-17);
  }
  return frame;
}

std::int64_t CreateRun(StoreWriter& writer) {
  return SubmitAndWait(writer, [](Store& store) { return store.CreateRun(OneRobotRun()); });
}

TEST(StoreWriter, AReaderConnectionSeesEveryFrameAfterFlush) {
  TempDb temp;
  StoreWriter writer(temp.path());
  const auto id = CreateRun(writer);
  constexpr long kFrames = 2000;
  for (long k = 0; k < kFrames; ++k) writer.AppendFrame(id, MakeFrame(k));
  writer.UpdateRunStatus(id, RunStatus::kRunning);
  writer.Flush();

  Store reader(temp.path());
  const auto frames = reader.ReadFrames(id);
  ASSERT_EQ(frames.size(), static_cast<std::size_t>(kFrames));
  for (long k = 0; k < kFrames; ++k) {
    const FrameRow expected = MakeFrame(k);
    EXPECT_EQ(frames[k].index, k);
    EXPECT_EQ(frames[k].t, expected.t);
    EXPECT_EQ(frames[k].region_active, expected.region_active);
    EXPECT_EQ(frames[k].values, expected.values);
  }
  EXPECT_EQ(reader.GetRun(id)->frames, kFrames);
  EXPECT_EQ(reader.GetRun(id)->status, RunStatus::kRunning);

  const auto stats = writer.stats();
  EXPECT_EQ(stats.frames_written, static_cast<std::uint64_t>(kFrames));
  EXPECT_EQ(stats.errors, 0u);
  // Batched: far fewer transactions than frames (at most 512 frames each by default).
  EXPECT_LT(stats.transactions, 50u);
}

TEST(StoreWriter, SubmittedWriteIsVisibleToAReaderOnceItsFutureIsReady) {
  TempDb temp;
  StoreWriter writer(temp.path());
  Store reader(temp.path());
  for (int k = 0; k < 20; ++k) {
    const auto id = CreateRun(writer);
    ASSERT_TRUE(reader.GetRun(id).has_value()) << "run " << id;
  }
}

TEST(StoreWriter, SubmitCarriesTheExceptionAndUndoesThePartialWrite) {
  TempDb temp;
  StoreWriter writer(temp.path());
  EXPECT_THROW(SubmitAndWait(writer,
                             [](Store& store) {
                               NewRun run = OneRobotRun();
                               run.scenario_id = 99;
                               return store.CreateRun(run);
                             }),
               DbError);
  EXPECT_THROW(SubmitAndWait(writer,
                             [](Store& store) {
                               store.CreateScenario("half", "{}");
                               throw std::runtime_error("changed my mind");
                             }),
               std::runtime_error);
  writer.Flush();
  Store reader(temp.path());
  EXPECT_TRUE(reader.ListScenarios().empty());
  EXPECT_EQ(reader.CountRuns(), 0);
}

// The completion handler form: the handler runs on the caller's executor (never the writer
// thread), after the commit, so a reader it opens sees the write; an error comes as the
// handler's exception_ptr with a value-initialised result.
TEST(StoreWriter, ACompletionHandlerRunsOnTheCallersExecutorOnceTheWriteHasCommitted) {
  TempDb temp;
  StoreWriter writer(temp.path());
  boost::asio::thread_pool caller(1);
  std::promise<std::thread::id> caller_thread;
  boost::asio::post(caller, [&] { caller_thread.set_value(std::this_thread::get_id()); });
  const std::thread::id caller_id = caller_thread.get_future().get();

  struct Seen {
    std::thread::id thread;
    bool visible = false;
    std::int64_t id = 0;
  };
  std::promise<Seen> seen;
  writer.Submit([](Store& store) { return store.CreateRun(OneRobotRun()); }, caller.get_executor(),
                [&](std::exception_ptr error, std::int64_t id) {
                  Seen out{std::this_thread::get_id(), false, id};
                  out.visible = !error && Store(temp.path()).GetRun(id).has_value();
                  seen.set_value(out);
                });
  const Seen created = seen.get_future().get();
  EXPECT_EQ(created.thread, caller_id);
  EXPECT_GT(created.id, 0);
  EXPECT_TRUE(created.visible);

  std::promise<std::pair<bool, std::int64_t>> failed;
  writer.Submit(
      [](Store& store) {
        NewRun run = OneRobotRun();
        run.scenario_id = 99;  // no such scenario: the foreign key refuses it
        return store.CreateRun(run);
      },
      caller.get_executor(),
      [&](std::exception_ptr error, std::int64_t id) {
        failed.set_value({error != nullptr, id});
      });
  EXPECT_EQ(failed.get_future().get(), std::make_pair(true, std::int64_t{0}));

  std::promise<bool> deleted;
  writer.DeleteRun(created.id, caller.get_executor(), [&](std::exception_ptr error, bool found) {
    deleted.set_value(!error && found);
  });
  EXPECT_TRUE(deleted.get_future().get());
  caller.join();
}

// AfterQueued waits for the writes queued before it without queuing one of its own: the
// frames are visible when `then` runs on the caller's executor, and no transaction was added.
TEST(StoreWriter, AfterQueuedRunsOnceEarlierWritesHaveCommittedAndWritesNothing) {
  TempDb temp;
  StoreWriter writer(temp.path());
  const auto id = CreateRun(writer);
  for (long k = 0; k < 10; ++k) writer.AppendFrame(id, MakeFrame(k));
  boost::asio::thread_pool caller(1);
  std::promise<std::size_t> seen;
  writer.AfterQueued(caller.get_executor(),
                     [&] { seen.set_value(Store(temp.path()).ReadFrames(id).size()); });
  EXPECT_EQ(seen.get_future().get(), 10u);
  const std::uint64_t transactions = writer.stats().transactions;
  std::promise<void> again;
  writer.AfterQueued(caller.get_executor(), [&] { again.set_value(); });
  again.get_future().get();
  EXPECT_EQ(writer.stats().transactions, transactions) << "nothing queued: nothing written";
  caller.join();
}

TEST(StoreWriter, WritesApplyInQueueOrder) {
  TempDb temp;
  StoreWriter writer(temp.path());
  const auto id = CreateRun(writer);
  writer.UpdateRunStatus(id, RunStatus::kRunning);
  writer.AppendFrame(id, MakeFrame(0));
  writer.AddEvent(id, 0.0, "pause", "{}");
  writer.UpdateRunStatus(id, RunStatus::kPaused);
  writer.AddEvent(id, 0.0, "resume", "{}");
  writer.UpdateRunStatus(id, RunStatus::kRunning);
  writer.AppendFrame(id, MakeFrame(1));
  writer.FinishRun(id, RunStatus::kCompleted, R"({"status": "completed"})", std::nullopt);
  writer.Flush();

  Store reader(temp.path());
  const auto run = reader.GetRun(id);
  EXPECT_EQ(run->status, RunStatus::kCompleted);
  EXPECT_EQ(run->frames, 2);
  EXPECT_TRUE(run->started_at.has_value());
  EXPECT_TRUE(run->finished_at.has_value());
  const auto events = reader.ListEvents(id);
  ASSERT_EQ(events.size(), 2u);
  EXPECT_EQ(events[0].cmd, "pause");
  EXPECT_EQ(events[1].cmd, "resume");
  EXPECT_THROW(writer.FinishRun(id, RunStatus::kRunning, std::nullopt, std::nullopt),
               std::invalid_argument);
}

TEST(StoreWriter, DestructorWritesEverythingStillQueued) {
  TempDb temp;
  std::int64_t id = 0;
  {
    WriterOptions options;
    options.max_delay = milliseconds(10000);  // only the shutdown makes it write
    StoreWriter writer(temp.path(), options);
    id = CreateRun(writer);
    for (long k = 0; k < 100; ++k) writer.AppendFrame(id, MakeFrame(k));
  }
  Store reader(temp.path());
  EXPECT_EQ(reader.ReadFrames(id).size(), 100u);
}

TEST(StoreWriter, AFrameIsVisibleWithinTheBatchDelayWithoutFlush) {
  TempDb temp;
  WriterOptions options;
  options.max_delay = milliseconds(50);
  StoreWriter writer(temp.path(), options);
  const auto id = CreateRun(writer);
  Store reader(temp.path());
  const auto start = std::chrono::steady_clock::now();
  writer.AppendFrame(id, MakeFrame(0));
  while (reader.ReadFrames(id).empty()) {
    ASSERT_LT(std::chrono::steady_clock::now() - start, milliseconds(2000));
    std::this_thread::sleep_for(milliseconds(5));
  }
}

TEST(StoreWriter, ReaderSeesWholeBatchesOnly) {
  TempDb temp;
  WriterOptions options;
  options.max_batch_frames = 64;
  options.max_delay = milliseconds(1);
  StoreWriter writer(temp.path(), options);
  const auto id = CreateRun(writer);
  std::atomic<bool> done = false;
  std::thread producer([&] {
    for (long k = 0; k < 3000; ++k) writer.AppendFrame(id, MakeFrame(k));
    writer.Flush();
    done = true;
  });
  Store reader(temp.path());
  int reads = 0;
  while (!done || reads < 3) {
    // One snapshot: the frame rows and runs.frames were committed together.
    Transaction snapshot(reader.db(), TransactionKind::kDeferred);
    const auto frames = reader.ReadFrames(id);
    const auto counted = reader.GetRun(id)->frames;
    snapshot.Commit();
    ASSERT_EQ(static_cast<std::int64_t>(frames.size()), counted);
    for (std::size_t k = 0; k < frames.size(); ++k) ASSERT_EQ(frames[k].index, (long)k);
    ++reads;
  }
  producer.join();
  EXPECT_EQ(reader.ReadFrames(id).size(), 3000u);
}

TEST(StoreWriter, ManyProducersFillTheirOwnRuns) {
  TempDb temp;
  StoreWriter writer(temp.path());
  std::vector<std::int64_t> ids;
  for (int p = 0; p < 3; ++p) ids.push_back(CreateRun(writer));
  std::vector<std::thread> producers;
  for (int p = 0; p < 3; ++p) {
    producers.emplace_back([&writer, id = ids[p]] {
      for (long k = 0; k < 500; k += 5) {
        std::vector<FrameRow> batch;
        for (long j = k; j < k + 5; ++j) batch.push_back(MakeFrame(j));
        writer.AppendFrames(id, std::move(batch));
      }
    });
  }
  for (auto& producer : producers) producer.join();
  writer.Flush();
  Store reader(temp.path());
  for (const auto id : ids) {
    const auto frames = reader.ReadFrames(id);
    ASSERT_EQ(frames.size(), 500u);
    for (long k = 0; k < 500; ++k) EXPECT_EQ(frames[k].values, MakeFrame(k).values);
  }
}

TEST(StoreWriter, AFullQueueHoldsProducersBackWithoutLosingWrites) {
  TempDb temp;
  WriterOptions options;
  options.max_queued_jobs = 2;
  options.max_queued_bytes = 1;  // every frames job is "too big": one at a time
  options.max_delay = milliseconds(10000);
  StoreWriter writer(temp.path(), options);
  const auto id = CreateRun(writer);
  for (long k = 0; k < 200; ++k) writer.AppendFrame(id, MakeFrame(k));
  writer.Flush();
  Store reader(temp.path());
  EXPECT_EQ(reader.ReadFrames(id).size(), 200u);
}

TEST(StoreWriter, WritesForADeletedRunAreDroppedAndBadFramesReported) {
  TempDb temp;
  std::mutex mutex;
  std::vector<std::string> reported;
  WriterOptions options;
  options.on_error = [&](const std::string& message) {
    std::lock_guard lock(mutex);
    reported.push_back(message);
  };
  StoreWriter writer(temp.path(), options);
  const auto deleted = CreateRun(writer);
  const auto kept = CreateRun(writer);
  SubmitAndWait(writer, [deleted](Store& store) { return store.DeleteRun(deleted); });
  writer.AppendFrame(deleted, MakeFrame(0));
  writer.AddEvent(deleted, 0.0, "stop", "{}");
  writer.UpdateRunStatus(deleted, RunStatus::kCancelled);
  FrameRow bad = MakeFrame(0);
  bad.values.resize(3);
  writer.AppendFrame(kept, bad);
  writer.AppendFrame(kept, MakeFrame(1));  // batched with the bad one, yet written
  writer.Flush();

  const auto stats = writer.stats();
  EXPECT_EQ(stats.dropped, 3u);
  EXPECT_EQ(stats.errors, 1u);
  ASSERT_EQ(reported.size(), 1u);
  EXPECT_EQ(reported[0], "cannot write frames 0..0 of run " + std::to_string(kept) +
                             ": frame 0 of run " + std::to_string(kept) +
                             " has 3 values, expected 1 robots x 14 = 14");
  EXPECT_EQ(stats.last_error, reported[0]);
  Store reader(temp.path());
  EXPECT_EQ(reader.ReadFrames(kept).size(), 1u);
  EXPECT_EQ(reader.ReadFrames(kept).at(0).index, 1);
}

TEST(StoreWriter, BadPathThrowsInTheConstructor) {
  TempDb temp;
  EXPECT_THROW(StoreWriter((temp.dir() / "no" / "such" / "folder.db").string()), DbError);
}

}  // namespace
}  // namespace guk::storage
