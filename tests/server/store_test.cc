#include "server/storage/store.h"

#include <sqlite3.h>

#include <bit>
#include <cstdint>
#include <limits>
#include <regex>
#include <string>
#include <vector>

#include <gtest/gtest.h>

#include "tests/server/temp_db.h"

namespace guk::storage {
namespace {

constexpr const char* kScenario = R"({"version": 1, "name": "two robots"})";

NewRun TwoRobotRun(RunStatus status = RunStatus::kQueued) {
  NewRun run;
  run.name = "two robots";
  run.mode = RunMode::kBatch;
  run.status = status;
  run.scenario = kScenario;
  run.engine_version = "0.1.0";
  run.robots = 2;
  return run;
}

// Frame k at t = k · 0.1 with values that identify it: frame k, value j is k + j / 1000.
FrameRow MakeFrame(long k, std::int64_t robots = 2) {
  FrameRow frame;
  frame.index = k;
  frame.t = static_cast<double>(k) * 0.1;
  frame.region_active = k % 2 == 1;
  for (std::int64_t j = 0; j < robots * kValuesPerRobot; ++j) {
    frame.values.push_back(static_cast<double>(k) + static_cast<double>(j) / 1000.0);
  }
  return frame;
}

std::vector<FrameRow> MakeFrames(long count, std::int64_t robots = 2) {
  std::vector<FrameRow> frames;
  for (long k = 0; k < count; ++k) frames.push_back(MakeFrame(k, robots));
  return frames;
}

std::vector<long> Indices(const std::vector<FrameRow>& frames) {
  std::vector<long> indices;
  for (const auto& frame : frames) indices.push_back(frame.index);
  return indices;
}

std::int64_t Count(Store& store, const char* sql, std::int64_t run_id) {
  Statement s(store.db(), sql);
  s.BindInt64(1, run_id);
  s.Step();
  return s.ColumnInt64(0);
}

// ---------------------------------------------------------------------------------------------
// Scenarios

TEST(Store, ScenarioRoundTripsAndListsNewestFirst) {
  TempDb temp;
  Store store(temp.path());
  const auto first = store.CreateScenario("first", kScenario);
  const auto second = store.CreateScenario("second", "{}");
  const auto row = store.GetScenario(first);
  ASSERT_TRUE(row.has_value());
  EXPECT_EQ(row->name, "first");
  EXPECT_EQ(row->document, kScenario);
  const auto list = store.ListScenarios();
  ASSERT_EQ(list.size(), 2u);
  EXPECT_EQ(list[0].id, second);
  EXPECT_EQ(list[1].id, first);
  EXPECT_EQ(store.ListScenarios(1, 1).at(0).id, first);
  EXPECT_EQ(store.CountScenarios(), 2);
  EXPECT_FALSE(store.GetScenario(second + 1).has_value());
}

TEST(Store, NamesWithQuotesRoundTripAndCannotInjectSql) {
  TempDb temp;
  Store store(temp.path());
  const std::string name = "Robert'); DROP TABLE runs; -- \"x\" `y` \\ ?1 :a";
  const auto scenario_id = store.CreateScenario(name, kScenario);
  NewRun run = TwoRobotRun();
  run.name = name;
  run.scenario_id = scenario_id;
  const auto run_id = store.CreateRun(run);
  EXPECT_EQ(store.GetScenario(scenario_id)->name, name);
  EXPECT_EQ(store.GetRun(run_id)->name, name);
  EXPECT_EQ(store.ListEvents(run_id).size(), 0u);
  store.AddEvent(run_id, 1.0, name, "{}");
  EXPECT_EQ(store.ListEvents(run_id).at(0).cmd, name);
  EXPECT_EQ(store.CountRuns(), 1);  // the runs table is still there
  EXPECT_TRUE(store.RunExists(run_id));
  EXPECT_FALSE(store.RunExists(run_id + 1));
}

// ---------------------------------------------------------------------------------------------
// Runs

TEST(Store, RunKeepsTheExactScenarioAndItsFields) {
  TempDb temp;
  Store store(temp.path());
  const auto scenario_id = store.CreateScenario("saved", kScenario);
  NewRun run = TwoRobotRun();
  run.scenario_id = scenario_id;
  run.mode = RunMode::kLive;
  const auto id = store.CreateRun(run);
  const auto row = store.GetRun(id);
  ASSERT_TRUE(row.has_value());
  EXPECT_EQ(row->id, id);
  EXPECT_EQ(row->scenario_id, scenario_id);
  EXPECT_FALSE(row->sweep_id.has_value());
  EXPECT_EQ(row->name, "two robots");
  EXPECT_EQ(row->mode, RunMode::kLive);
  EXPECT_EQ(row->status, RunStatus::kQueued);
  EXPECT_EQ(row->scenario, kScenario);
  EXPECT_EQ(row->engine_version, "0.1.0");
  EXPECT_FALSE(row->started_at.has_value());
  EXPECT_FALSE(row->finished_at.has_value());
  EXPECT_FALSE(row->summary.has_value());
  EXPECT_FALSE(row->error.has_value());
  EXPECT_EQ(row->frames, 0);
  EXPECT_EQ(row->robots, 2);
  EXPECT_FALSE(store.GetRun(id + 1).has_value());
}

TEST(Store, TimestampsAreIsoUtcWithMilliseconds) {
  TempDb temp;
  Store store(temp.path());
  const auto id = store.CreateRun(TwoRobotRun());
  const std::regex iso(R"(\d{4}-\d\d-\d\dT\d\d:\d\d:\d\d\.\d{3}Z)");
  EXPECT_TRUE(std::regex_match(store.GetRun(id)->created_at, iso)) << store.GetRun(id)->created_at;
  EXPECT_TRUE(std::regex_match(UtcTimestamp(), iso));
}

TEST(Store, RunWithAnUnknownScenarioIdViolatesTheForeignKey) {
  TempDb temp;
  Store store(temp.path());
  NewRun run = TwoRobotRun();
  run.scenario_id = 42;
  try {
    store.CreateRun(run);
    FAIL() << "a run referenced a scenario that does not exist";
  } catch (const DbError& e) {
    EXPECT_EQ(e.code(), SQLITE_CONSTRAINT_FOREIGNKEY);
  }
}

TEST(Store, ListRunsPagesNewestFirstWithTheTotal) {
  TempDb temp;
  Store store(temp.path());
  std::vector<std::int64_t> ids;
  for (int k = 0; k < 5; ++k) ids.push_back(store.CreateRun(TwoRobotRun()));
  const RunPage page = store.ListRuns(2, 1);
  EXPECT_EQ(page.total, 5);
  ASSERT_EQ(page.runs.size(), 2u);
  EXPECT_EQ(page.runs[0].id, ids[3]);
  EXPECT_EQ(page.runs[1].id, ids[2]);
  EXPECT_EQ(page.runs[0].scenario, "");  // not loaded unless asked for
  EXPECT_EQ(store.ListRuns(1, 0, /*with_scenario=*/true).runs.at(0).scenario, kScenario);
  EXPECT_EQ(store.ListRuns(-1, 0).runs.size(), 5u);
  EXPECT_TRUE(store.ListRuns(10, 5).runs.empty());
}

TEST(Store, StatusSetsStartedAtOnceAndFinishedAtAtTheEnd) {
  TempDb temp;
  Store store(temp.path());
  const auto id = store.CreateRun(TwoRobotRun());
  EXPECT_TRUE(store.UpdateRunStatus(id, RunStatus::kRunning, "2024-01-01T00:00:01.000Z"));
  EXPECT_TRUE(store.UpdateRunStatus(id, RunStatus::kPaused, "2024-01-01T00:00:02.000Z"));
  EXPECT_TRUE(store.UpdateRunStatus(id, RunStatus::kRunning, "2024-01-01T00:00:03.000Z"));
  auto row = store.GetRun(id);
  EXPECT_EQ(row->status, RunStatus::kRunning);
  EXPECT_EQ(row->started_at, "2024-01-01T00:00:01.000Z");
  EXPECT_FALSE(row->finished_at.has_value());
  EXPECT_TRUE(store.UpdateRunStatus(id, RunStatus::kCancelled, "2024-01-01T00:00:04.000Z"));
  row = store.GetRun(id);
  EXPECT_EQ(row->status, RunStatus::kCancelled);
  EXPECT_EQ(row->finished_at, "2024-01-01T00:00:04.000Z");
  EXPECT_FALSE(store.UpdateRunStatus(id + 1, RunStatus::kRunning));
}

TEST(Store, FinishRunStoresStatusSummaryAndError) {
  TempDb temp;
  Store store(temp.path());
  const auto done = store.CreateRun(TwoRobotRun(RunStatus::kRunning));
  const auto failed = store.CreateRun(TwoRobotRun(RunStatus::kRunning));
  const std::string summary = R"({"status": "completed", "frames": 3})";
  EXPECT_TRUE(store.FinishRun(done, RunStatus::kCompleted, summary, std::nullopt));
  EXPECT_TRUE(store.FinishRun(failed, RunStatus::kFailed, std::nullopt, "NaN in robot 2 at t = 3"));
  EXPECT_EQ(store.GetRun(done)->status, RunStatus::kCompleted);
  EXPECT_EQ(store.GetRun(done)->summary, summary);
  EXPECT_FALSE(store.GetRun(done)->error.has_value());
  EXPECT_TRUE(store.GetRun(done)->finished_at.has_value());
  EXPECT_EQ(store.GetRun(failed)->status, RunStatus::kFailed);
  EXPECT_EQ(store.GetRun(failed)->error, "NaN in robot 2 at t = 3");
  EXPECT_FALSE(store.GetRun(failed)->summary.has_value());
  EXPECT_THROW(store.FinishRun(done, RunStatus::kRunning, std::nullopt, std::nullopt),
               std::invalid_argument);
  EXPECT_FALSE(store.FinishRun(failed + 1, RunStatus::kCompleted, std::nullopt, std::nullopt));
}

TEST(Store, StatusNamesAreDesignWords) {
  const std::vector<std::string> names = {"queued", "running",  "paused",    "completed",
                                          "failed", "breached", "cancelled", "interrupted"};
  for (const auto& name : names) {
    const auto status = ParseRunStatus(name);
    ASSERT_TRUE(status.has_value()) << name;
    EXPECT_EQ(RunStatusName(*status), name);
  }
  EXPECT_FALSE(ParseRunStatus("done").has_value());
  EXPECT_EQ(ParseRunMode("live"), RunMode::kLive);
  EXPECT_FALSE(ParseRunMode("Batch").has_value());
}

TEST(Store, MarkInterruptedChangesExactlyTheUnfinishedRuns) {
  TempDb temp;
  Store store(temp.path());
  std::vector<std::pair<std::int64_t, RunStatus>> runs;
  for (int k = 0; k < 8; ++k) {
    const auto status = static_cast<RunStatus>(k);
    runs.emplace_back(store.CreateRun(TwoRobotRun(status)), status);
  }
  EXPECT_EQ(store.MarkInterrupted(), 3);  // queued, running, paused
  for (const auto& [id, before] : runs) {
    const RunRow row = *store.GetRun(id);
    if (IsFinished(before)) {
      EXPECT_EQ(row.status, before) << RunStatusName(before);
      EXPECT_FALSE(row.error.has_value());
    } else {
      EXPECT_EQ(row.status, RunStatus::kInterrupted) << RunStatusName(before);
      EXPECT_EQ(row.error, "the server stopped before the run finished");
      EXPECT_TRUE(row.finished_at.has_value());
    }
  }
  EXPECT_EQ(store.MarkInterrupted(), 0);
}

// ---------------------------------------------------------------------------------------------
// Samples

TEST(Store, FrameDoublesRoundTripBitExactly) {
  TempDb temp;
  Store store(temp.path());
  NewRun run = TwoRobotRun();
  run.robots = 1;
  const auto id = store.CreateRun(run);
  using limits = std::numeric_limits<double>;
  FrameRow frame;
  frame.index = 0;
  frame.t = 0.1 + 0.2;
  frame.region_active = true;
  frame.values = {-0.0,
                  1e-308,
                  0.1 + 0.2,
                  limits::denorm_min(),
                  limits::max(),
                  -limits::min(),
                  limits::infinity(),
                  -limits::infinity(),
                  1.0 / 3.0,
                  2.0 / 3.0,
                  -1e300,
                  123456789.123456789,
                  0.0,
                  limits::quiet_NaN()};
  store.AppendFrames(id, {&frame, 1});
  const auto back = store.ReadFrames(id);
  ASSERT_EQ(back.size(), 1u);
  EXPECT_EQ(back[0].index, 0);
  EXPECT_EQ(std::bit_cast<std::uint64_t>(back[0].t), std::bit_cast<std::uint64_t>(0.1 + 0.2));
  EXPECT_TRUE(back[0].region_active);
  ASSERT_EQ(back[0].values.size(), frame.values.size());
  for (std::size_t k = 0; k < frame.values.size(); ++k) {
    EXPECT_EQ(std::bit_cast<std::uint64_t>(back[0].values[k]),
              std::bit_cast<std::uint64_t>(frame.values[k]))
        << "value " << k;
  }
}

TEST(Store, OneRowPerFrameAndTheRunCountsItsFrames) {
  TempDb temp;
  Store store(temp.path());
  const auto id = store.CreateRun(TwoRobotRun());
  const auto frames = MakeFrames(10);
  store.AppendFrames(id, frames);
  EXPECT_EQ(Count(store, "SELECT COUNT(*) FROM samples WHERE run_id = ?1", id), 10);
  EXPECT_EQ(Count(store, "SELECT MIN(length(data)) FROM samples WHERE run_id = ?1", id),
            2 * 14 * 8);
  EXPECT_EQ(store.GetRun(id)->frames, 10);
  const auto back = store.ReadFrames(id);
  ASSERT_EQ(back.size(), 10u);
  for (std::size_t k = 0; k < back.size(); ++k) {
    EXPECT_EQ(back[k].index, frames[k].index);
    EXPECT_EQ(back[k].t, frames[k].t);
    EXPECT_EQ(back[k].region_active, frames[k].region_active);
    EXPECT_EQ(back[k].values, frames[k].values);
  }
}

TEST(Store, AppendFramesWritesTheWholeBatchOrNothing) {
  TempDb temp;
  Store store(temp.path());
  const auto id = store.CreateRun(TwoRobotRun());
  std::vector<FrameRow> frames = MakeFrames(3);
  frames[2].values.pop_back();
  try {
    store.AppendFrames(id, frames);
    FAIL() << "stored a frame with 27 values for 2 robots";
  } catch (const std::invalid_argument& e) {
    EXPECT_STREQ(e.what(), "frame 2 of run 1 has 27 values, expected 2 robots x 14 = 28");
  }
  EXPECT_TRUE(store.ReadFrames(id).empty());
  EXPECT_EQ(store.GetRun(id)->frames, 0);

  store.AppendFrames(id, MakeFrames(2));
  std::vector<FrameRow> again = {MakeFrame(2), MakeFrame(1)};  // 1 is already stored
  EXPECT_THROW(store.AppendFrames(id, again), DbError);
  EXPECT_EQ(Indices(store.ReadFrames(id)), (std::vector<long>{0, 1}));
  EXPECT_EQ(store.GetRun(id)->frames, 2);
}

TEST(Store, AppendFramesToAMissingRunThrowsRunNotFound) {
  TempDb temp;
  Store store(temp.path());
  const auto frames = MakeFrames(1);
  EXPECT_THROW(store.AppendFrames(7, frames), RunNotFound);
  EXPECT_THROW(store.AddEvent(7, 0.0, "pause", "{}"), RunNotFound);
}

TEST(Store, ReadFramesFromAndToAreInclusiveSimulatedSeconds) {
  TempDb temp;
  Store store(temp.path());
  const auto id = store.CreateRun(TwoRobotRun());
  const auto other = store.CreateRun(TwoRobotRun());
  store.AppendFrames(id, MakeFrames(20));  // t = 0, 0.1, ..., 1.9
  store.AppendFrames(other, MakeFrames(20));
  EXPECT_EQ(Indices(store.ReadFrames(id, 0.5, 0.8)), (std::vector<long>{5, 6, 7, 8}));
  EXPECT_EQ(Indices(store.ReadFrames(id, 1.85)), (std::vector<long>{19}));
  EXPECT_EQ(Indices(store.ReadFrames(id, -1, 0.2)), (std::vector<long>{0, 1, 2}));
  EXPECT_EQ(store.ReadFrames(id).size(), 20u);
  EXPECT_TRUE(store.ReadFrames(id, 0.8, 0.5).empty());
  EXPECT_TRUE(store.ReadFrames(id, 5, 10).empty());
  EXPECT_TRUE(store.ReadFrames(other + 1).empty());
}

TEST(Store, ReadFramesFindsTheFrameAtADecimalTimeDespiteRounding) {
  TempDb temp;
  Store store(temp.path());
  const auto id = store.CreateRun(TwoRobotRun());
  store.AppendFrames(id, MakeFrames(5));
  ASSERT_NE(3 * 0.1, 0.3);  // frame 3 is stored at 0.30000000000000004
  EXPECT_EQ(Indices(store.ReadFrames(id, 0.3, 0.3)), (std::vector<long>{3}));
  EXPECT_EQ(Indices(store.ReadFrames(id, 0.1, 0.3)), (std::vector<long>{1, 2, 3}));
}

TEST(Store, ReadFramesStrideCountsFramesFromTheFirstInRange) {
  TempDb temp;
  Store store(temp.path());
  const auto id = store.CreateRun(TwoRobotRun());
  store.AppendFrames(id, MakeFrames(20));
  EXPECT_EQ(Indices(store.ReadFrames(id, -1e9, 1e9, 5)), (std::vector<long>{0, 5, 10, 15}));
  EXPECT_EQ(Indices(store.ReadFrames(id, 0.3, 1.2, 4)), (std::vector<long>{3, 7, 11}));
  EXPECT_EQ(Indices(store.ReadFrames(id, 0.3, 0.5, 100)), (std::vector<long>{3}));
  EXPECT_EQ(store.ReadFrames(id, -1e9, 1e9, 1).size(), 20u);
}

TEST(Store, ReadFramesRejectsAStrideBelowOneAndNaNBounds) {
  TempDb temp;
  Store store(temp.path());
  const auto id = store.CreateRun(TwoRobotRun());
  try {
    store.ReadFrames(id, 0, 1, 0);
    FAIL() << "accepted stride 0";
  } catch (const std::invalid_argument& e) {
    EXPECT_STREQ(e.what(), "stride must be >= 1, got 0");
  }
  EXPECT_THROW(store.ReadFrames(id, std::numeric_limits<double>::quiet_NaN()),
               std::invalid_argument);
}

TEST(Store, ForEachFrameStopsWhenTheVisitorSaysSo) {
  TempDb temp;
  Store store(temp.path());
  const auto id = store.CreateRun(TwoRobotRun());
  store.AppendFrames(id, MakeFrames(10));
  std::vector<long> seen;
  const auto visited = store.ForEachFrame(id, 0.2, 10, 2, [&](const FrameRow& frame) {
    seen.push_back(frame.index);
    return seen.size() < 3;
  });
  EXPECT_EQ(visited, 3);
  EXPECT_EQ(seen, (std::vector<long>{2, 4, 6}));
  // The statement was reset: the next read sees everything again.
  EXPECT_EQ(store.ReadFrames(id).size(), 10u);
}

TEST(Store, DeletingARunCascadesToSamplesAndEvents) {
  TempDb temp;
  Store store(temp.path());
  const auto id = store.CreateRun(TwoRobotRun());
  const auto kept = store.CreateRun(TwoRobotRun());
  store.AppendFrames(id, MakeFrames(5));
  store.AppendFrames(kept, MakeFrames(2));
  store.AddEvent(id, 0.5, "pause", "{}");
  store.AddEvent(kept, 0.1, "pause", "{}");
  EXPECT_TRUE(store.DeleteRun(id));
  EXPECT_FALSE(store.GetRun(id).has_value());
  EXPECT_EQ(Count(store, "SELECT COUNT(*) FROM samples WHERE run_id = ?1", id), 0);
  EXPECT_EQ(Count(store, "SELECT COUNT(*) FROM events WHERE run_id = ?1", id), 0);
  EXPECT_EQ(store.ReadFrames(kept).size(), 2u);
  EXPECT_EQ(store.ListEvents(kept).size(), 1u);
  EXPECT_FALSE(store.DeleteRun(id));
}

TEST(Store, OperationsInsideAnUncommittedTransactionAreRolledBack) {
  TempDb temp;
  Store store(temp.path());
  const auto id = store.CreateRun(TwoRobotRun());
  {
    Transaction transaction(store.db());
    store.AppendFrames(id, MakeFrames(3));  // nests as a savepoint
    store.AddEvent(id, 0.1, "stop", "{}");
    EXPECT_EQ(store.ReadFrames(id).size(), 3u);
  }
  EXPECT_TRUE(store.ReadFrames(id).empty());
  EXPECT_TRUE(store.ListEvents(id).empty());
  EXPECT_EQ(store.GetRun(id)->frames, 0);
}

TEST(Store, RestartKeepsRunsAndSamples) {
  TempDb temp;
  std::int64_t id = 0;
  const auto frames = MakeFrames(7);
  {
    Store store(temp.path());
    id = store.CreateRun(TwoRobotRun(RunStatus::kRunning));
    store.AppendFrames(id, frames);
    store.AddEvent(id, 0.3, "set", R"({"alpha": 2})");
    store.FinishRun(id, RunStatus::kCompleted, R"({"frames": 7})", std::nullopt);
  }
  Store store(temp.path());
  EXPECT_EQ(store.MarkInterrupted(), 0);
  const auto run = store.GetRun(id);
  ASSERT_TRUE(run.has_value());
  EXPECT_EQ(run->status, RunStatus::kCompleted);
  EXPECT_EQ(run->summary, R"({"frames": 7})");
  EXPECT_EQ(run->frames, 7);
  const auto back = store.ReadFrames(id);
  ASSERT_EQ(back.size(), frames.size());
  for (std::size_t k = 0; k < back.size(); ++k) EXPECT_EQ(back[k].values, frames[k].values);
  EXPECT_EQ(store.ListEvents(id).at(0).params, R"({"alpha": 2})");
}

TEST(Store, RestartMarksRunsThatWereInFlightInterrupted) {
  TempDb temp;
  std::int64_t id = 0;
  {
    Store store(temp.path());
    id = store.CreateRun(TwoRobotRun(RunStatus::kRunning));
    store.AppendFrames(id, MakeFrames(3));
  }
  Store store(temp.path());
  EXPECT_EQ(store.MarkInterrupted(), 1);
  EXPECT_EQ(store.GetRun(id)->status, RunStatus::kInterrupted);
  EXPECT_EQ(store.ReadFrames(id).size(), 3u);  // what was written is kept
}

// ---------------------------------------------------------------------------------------------
// Events and sweeps

TEST(Store, EventsComeBackInSimulatedTimeOrder) {
  TempDb temp;
  Store store(temp.path());
  const auto id = store.CreateRun(TwoRobotRun());
  store.AddEvent(id, 2.0, "resume", "{}");
  store.AddEvent(id, 1.0, "pause", "{}");
  store.AddEvent(id, 2.0, "set", R"({"alpha": 3, "beta": 0.5})");
  const auto events = store.ListEvents(id);
  ASSERT_EQ(events.size(), 3u);
  EXPECT_EQ(events[0].cmd, "pause");
  EXPECT_EQ(events[1].cmd, "resume");
  EXPECT_EQ(events[2].cmd, "set");
  EXPECT_EQ(events[2].t, 2.0);
  EXPECT_EQ(events[2].params, R"({"alpha": 3, "beta": 0.5})");
  EXPECT_EQ(events[2].run_id, id);
  EXPECT_THROW(store.AddEvent(id, 1.0, "set", "{alpha: 3}"), DbError);  // not JSON
}

TEST(Store, SweepListsItsRunsInCreationOrder) {
  TempDb temp;
  Store store(temp.path());
  const std::string points = R"([{"alpha": 2, "beta": 1}, {"alpha": 4, "beta": 0.5}])";
  const auto sweep = store.CreateSweep("fig9", kScenario, points);
  store.CreateRun(TwoRobotRun());  // not part of it
  std::vector<std::int64_t> ids;
  for (int k = 0; k < 2; ++k) {
    NewRun run = TwoRobotRun();
    run.sweep_id = sweep;
    run.name = "fig9 point " + std::to_string(k);
    ids.push_back(store.CreateRun(run));
  }
  const auto row = store.GetSweep(sweep);
  ASSERT_TRUE(row.has_value());
  EXPECT_EQ(row->name, "fig9");
  EXPECT_EQ(row->scenario, kScenario);
  EXPECT_EQ(row->points, points);
  const auto runs = store.ListSweepRuns(sweep);
  ASSERT_EQ(runs.size(), 2u);
  EXPECT_EQ(runs[0].id, ids[0]);
  EXPECT_EQ(runs[1].id, ids[1]);
  EXPECT_EQ(runs[1].sweep_id, sweep);
  EXPECT_FALSE(store.GetSweep(sweep + 1).has_value());
}

TEST(Store, SweepsAreListedNewestFirstWithoutTheirScenario) {
  TempDb temp;
  Store store(temp.path());
  EXPECT_EQ(store.CountSweeps(), 0);
  const auto a = store.CreateSweep("a", kScenario, "[{\"alpha\": 1}]");
  const auto b = store.CreateSweep("b", kScenario, "[{\"alpha\": 2}]");
  EXPECT_EQ(store.CountSweeps(), 2);
  const auto all = store.ListSweeps(-1, 0);
  ASSERT_EQ(all.size(), 2u);
  EXPECT_EQ(all[0].id, b);
  EXPECT_EQ(all[0].name, "b");
  EXPECT_EQ(all[0].points, "[{\"alpha\": 2}]");
  EXPECT_EQ(all[0].scenario, "");
  EXPECT_EQ(all[1].id, a);
  const auto second = store.ListSweeps(1, 1);
  ASSERT_EQ(second.size(), 1u);
  EXPECT_EQ(second[0].id, a);
}

TEST(Store, ReadOnlyStoreRefusesWrites) {
  TempDb temp;
  Store writer(temp.path());
  const auto id = writer.CreateRun(TwoRobotRun());
  StoreOptions read_only;
  read_only.read_only = true;
  Store reader(temp.path(), read_only);
  EXPECT_EQ(reader.GetRun(id)->name, "two robots");
  EXPECT_THROW(reader.CreateRun(TwoRobotRun()), DbError);
  EXPECT_THROW(reader.DeleteRun(id), DbError);
}

}  // namespace
}  // namespace guk::storage
