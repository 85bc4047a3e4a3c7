// The run manager with a real writer on a temporary database: the log line of a finished run
// tells its final frame count and t, the ones stored, not those of an earlier snapshot; a run
// seen finished is deleted, not cancelled, even before the manager has forgotten it.

#include "server/runs/run_manager.h"

#include <chrono>
#include <condition_variable>
#include <future>
#include <iostream>
#include <memory>
#include <mutex>
#include <optional>
#include <sstream>
#include <thread>
#include <variant>

#include <gtest/gtest.h>
#include <boost/asio/thread_pool.hpp>

#include "engine/scenario/scenario_json.h"
#include "engine/scenario_config.h"
#include "server/api/api_common.h"
#include "server/request_log.h"
#include "server/storage/write_and_wait.h"
#include "tests/server/temp_db.h"
#include "tests/support/cycle_scenario.h"
#include "tests/support/small_scenario.h"

namespace guk::runs {
namespace {

using namespace std::chrono_literals;

// The shared two robots, 2 s at dt_out 0.1: 21 frames, computed well within one 20 ms slice,
// so the run's only snapshot before its end is the one of frame 0.
const std::string kScenario = test_support::SmallScenarioDocument().dump();

// std::cerr into a string while it lives (the server log writes there).
class CaptureStderr {
 public:
  CaptureStderr() : previous_(std::cerr.rdbuf(text_.rdbuf())) {}
  ~CaptureStderr() { std::cerr.rdbuf(previous_); }
  std::string text() const { return text_.str(); }

 private:
  std::ostringstream text_;
  std::streambuf* previous_;
};

// std::cerr into a buffer that holds the thread writing a line with `hold_at` until released:
// the finishing run's thread, paused in the manager's log line of its end, which comes after
// the end is stored and before the manager forgets the run.
class HoldAtLine : public std::streambuf {
 public:
  explicit HoldAtLine(std::string hold_at)
      : hold_at_(std::move(hold_at)), previous_(std::cerr.rdbuf(this)) {}
  // Destroyed once nothing writes to std::cerr any more (the manager's pool joined).
  ~HoldAtLine() override { std::cerr.rdbuf(previous_); }
  bool WaitHeld(std::chrono::seconds timeout) {
    std::unique_lock lock(mutex_);
    return changed_.wait_for(lock, timeout, [this] { return held_; });
  }
  void Release() {
    std::lock_guard lock(mutex_);
    released_ = true;
    changed_.notify_all();
  }

 protected:
  int overflow(int c) override {
    if (c != traits_type::eof()) Add(std::string(1, static_cast<char>(c)));
    return traits_type::not_eof(c);
  }
  std::streamsize xsputn(const char* s, std::streamsize n) override {
    Add(std::string(s, static_cast<std::size_t>(n)));
    return n;
  }

 private:
  void Add(const std::string& piece) {
    std::unique_lock lock(mutex_);
    text_ += piece;
    if (held_ || text_.find(hold_at_) == std::string::npos) return;
    held_ = true;
    changed_.notify_all();
    changed_.wait(lock, [this] { return released_; });
  }

  std::string hold_at_;
  std::streambuf* previous_;
  std::mutex mutex_;
  std::condition_variable changed_;
  std::string text_;
  bool held_ = false;
  bool released_ = false;
};

RunSpec SmallRun() {
  ParseResult parsed = ParseScenario(nlohmann::json::parse(kScenario));
  RunSpec spec;
  spec.row.name = "small";
  spec.row.scenario = kScenario;
  spec.row.robots = 2;
  spec.scenario = std::move(*parsed.scenario);
  spec.document = nlohmann::json::parse(kScenario);
  return spec;
}

// The run of `spec` once the manager has created it (its completion handler runs on a pool of
// the test's own, and the test waits for it).
std::shared_ptr<ActiveRun> Create(RunManager& manager, Reservation reservation, RunSpec spec) {
  static boost::asio::thread_pool pool(1);
  std::promise<std::shared_ptr<ActiveRun>> created;
  auto run = created.get_future();
  std::vector<RunSpec> specs;
  specs.push_back(std::move(spec));
  manager.Submit(
      std::move(reservation), std::move(specs), pool.get_executor(),
      [&created](std::exception_ptr error, std::vector<std::shared_ptr<ActiveRun>> runs) {
        if (error) return created.set_exception(error);
        created.set_value(runs.at(0));
      });
  return run.get();
}

// Waits up to 30 s for the manager to forget the run; true when it has.
bool Forgotten(const RunManager& manager, std::int64_t id) {
  for (int k = 0; k < 3000 && manager.Find(id); ++k) std::this_thread::sleep_for(10ms);
  return !manager.Find(id);
}

// The run's row as stored now (nullopt once deleted).
std::optional<storage::RunRow> Stored(storage::StoreWriter& writer, std::int64_t id) {
  return storage::SubmitAndWait(writer, [id](storage::Store& s) { return s.GetRun(id); });
}

// A run of SmallRun() on a fresh database, its thread held at the first log line with
// `hold_at`. Members go in reverse order: the destructor releases the thread (whatever failed),
// then the manager joins its pool, and only then are std::cerr and the log restored.
struct HeldRun {
  explicit HeldRun(std::string hold_at, ManagerOptions options = {})
      : hold(std::move(hold_at)), manager(options, writer) {}
  ~HeldRun() { hold.Release(); }
  void Start(storage::RunMode mode = storage::RunMode::kBatch) {
    auto reservation = manager.ReserveFor(mode);
    ASSERT_TRUE(std::holds_alternative<Reservation>(reservation));
    RunSpec spec = SmallRun();
    spec.row.mode = mode;
    spec.speed = 100;  // a live run's 2 s in 20 ms
    run = Create(manager, std::get<Reservation>(std::move(reservation)), std::move(spec));
  }
  // Start(mode), held at the manager's log line of its end (hold_at ") completed:"): the end
  // is stored, and the manager has not forgotten the run yet.
  void StartAndHoldAtTheStoredEnd(storage::RunMode mode = storage::RunMode::kBatch) {
    ASSERT_NO_FATAL_FAILURE(Start(mode));
    ASSERT_TRUE(hold.WaitHeld(30s)) << "the run did not finish within 30 s";
    ASSERT_TRUE(manager.Find(run->id())) << "the manager forgot the run before its end was logged";
    const auto stored = Stored(writer, run->id());
    ASSERT_TRUE(stored);
    ASSERT_EQ(stored->status, storage::RunStatus::kCompleted);
  }

  struct LogOn {
    LogOn() { log::Enable(true); }
    ~LogOn() { log::Enable(false); }
  };
  storage::TempDb db;
  storage::StoreWriter writer{db.path()};
  LogOn log_on;
  HoldAtLine hold;
  RunManager manager;
  std::shared_ptr<ActiveRun> run;
};

TEST(RunManager, TheFinishedLineTellsTheFinalFramesAndTime) {
  storage::TempDb db;
  storage::StoreWriter writer(db.path());
  CaptureStderr captured;
  log::Enable(true);
  std::int64_t id = 0;
  {  // the manager's pool is joined at the end of this block: nothing writes to the log after
    RunManager manager(ManagerOptions{}, writer);
    auto reservation = manager.Reserve(1);
    ASSERT_TRUE(reservation);
    id = Create(manager, std::move(*reservation), SmallRun())->id();
    // The line is written before the manager forgets the run.
    ASSERT_TRUE(Forgotten(manager, id)) << "the run did not finish within 30 s";
  }
  log::Enable(false);
  const std::string expected =
      "run " + std::to_string(id) + " (batch) completed: 21 frames to t = 2";
  EXPECT_NE(captured.text().find(expected), std::string::npos) << captured.text();
}

// The runs.status column is a run's one status: the stored summary has no "status", and the
// run object of the API (RunJson) puts the row's status into the summary it serves, so that the
// answer is the engine's summary as before.
TEST(RunManager, TheStoredSummaryHasNoStatusAndTheServedOneHasTheRunsStatus) {
  storage::TempDb db;
  storage::StoreWriter writer(db.path());
  std::int64_t id = 0;
  {
    RunManager manager(ManagerOptions{}, writer);
    auto reservation = manager.Reserve(1);
    ASSERT_TRUE(reservation);
    id = Create(manager, std::move(*reservation), SmallRun())->id();
    ASSERT_TRUE(Forgotten(manager, id)) << "the run did not finish within 30 s";
    const auto row = Stored(writer, id);
    ASSERT_TRUE(row && row->summary);
    const nlohmann::json stored = nlohmann::json::parse(*row->summary);
    ASSERT_TRUE(stored.is_object());
    EXPECT_FALSE(stored.contains("status")) << *row->summary;
    EXPECT_EQ(stored["frames"], 21);

    api::ApiContext context;
    context.db_path = db.path();
    context.writer = &writer;
    context.manager = &manager;
    const nlohmann::json served = api::RunJson(*row, false, context)["summary"];
    EXPECT_EQ(served["status"], "completed");
    nlohmann::json without_status = served;
    without_status.erase("status");
    EXPECT_EQ(without_status, stored);
  }
}

// DELETE of a run a client has seen completed: its end is stored before the manager forgets
// it, and in between Cancel once answered "stopping" (a 202 that deleted nothing; seen under
// load in ApiTest.WithATokenEveryChangeNeedsIt). Now it says the run ended on its own, and
// DELETE, finding the end stored, deletes it.
TEST(RunManager, ARunWhoseEndIsStoredIsNotCancelledButDeletable) {
  HeldRun held(") completed:");
  ASSERT_NO_FATAL_FAILURE(held.StartAndHoldAtTheStoredEnd());
  const std::int64_t id = held.run->id();
  EXPECT_EQ(held.manager.Cancel(id), CancelOutcome::kEnded);
  EXPECT_TRUE(storage::DeleteRunAndWait(held.writer, id));
  held.hold.Release();
  EXPECT_TRUE(Forgotten(held.manager, id));
  EXPECT_FALSE(Stored(held.writer, id));
}

// A client that has seen a run's end stored (GET /api/runs/ID) no longer counts it: health's
// `running` is 0 and the live place is free, while the manager still holds the run (once seen
// under load in ApiTest.AnyRunEndsSoonAfterDeleteEvenInsideAFrameThatTakesMinutes).
TEST(RunManager, ARunWhoseEndIsStoredNoLongerCountsAsRunning) {
  for (const storage::RunMode mode : {storage::RunMode::kBatch, storage::RunMode::kLive}) {
    SCOPED_TRACE(storage::RunModeName(mode));
    ManagerOptions one_live;
    one_live.max_live_runs = 1;
    HeldRun held(") completed:", one_live);
    ASSERT_NO_FATAL_FAILURE(held.StartAndHoldAtTheStoredEnd(mode));
    EXPECT_EQ(held.manager.running(), 0u);
    EXPECT_EQ(held.manager.live_runs(), 0u);
    EXPECT_TRUE(
        std::holds_alternative<Reservation>(held.manager.ReserveFor(storage::RunMode::kLive)))
        << "the one live place is still taken";
    held.hold.Release();
    EXPECT_TRUE(Forgotten(held.manager, held.run->id()));
  }
}

// A run with as many commands waiting as it holds (64) still takes the DELETE's stop: held at
// its start, the run gets 64 speed commands and refuses the 65th, and then ends cancelled, not
// completed (the stop used to be refused like the 65th, and the run ran to its end).
TEST(RunManager, ARunFloodedWithCommandsCanStillBeCancelled) {
  HeldRun held(" running t=0");
  ASSERT_NO_FATAL_FAILURE(held.Start());
  const std::int64_t id = held.run->id();
  ASSERT_TRUE(held.hold.WaitHeld(30s)) << "the run did not start within 30 s";
  RunCommand speed;
  speed.kind = CommandKind::kSpeed;
  speed.speed = 2;
  const std::size_t waiting = ManagerOptions{}.run.max_pending_commands;
  for (std::size_t k = 0; k < waiting; ++k) ASSERT_FALSE(held.run->Submit(speed)) << k;
  const std::optional<Refusal> refused = held.run->Submit(speed);
  ASSERT_TRUE(refused);
  EXPECT_EQ(refused->http_status, 429);
  EXPECT_EQ(held.manager.Cancel(id), CancelOutcome::kStopping);
  held.hold.Release();
  ASSERT_TRUE(Forgotten(held.manager, id)) << "the run did not end within 30 s";
  const auto stored = Stored(held.writer, id);
  ASSERT_TRUE(stored);
  EXPECT_EQ(stored->status, storage::RunStatus::kCancelled);
}

// A command that arrives while the run's end is being stored is refused without naming a
// status the run no longer has (it said "run N is running" of a run that had completed).
TEST(RunManager, ACommandRefusedAtTheEndNamesNoStatusTheRunLeft) {
  HeldRun held(") completed:");
  ASSERT_NO_FATAL_FAILURE(held.StartAndHoldAtTheStoredEnd());
  RunCommand stop;
  stop.kind = CommandKind::kStop;
  const std::optional<Refusal> refused = held.run->Submit(stop);
  ASSERT_TRUE(refused);
  EXPECT_EQ(refused->code, "run_finished");
  EXPECT_EQ(refused->message,
            "run " + std::to_string(held.run->id()) + " is ending; it takes no more commands");
  held.hold.Release();
  for (int k = 0; k < 3000 && !held.run->Snapshot()->finished(); ++k) {
    std::this_thread::sleep_for(10ms);
  }
  ASSERT_TRUE(held.run->Snapshot()->finished());
  const std::optional<Refusal> after = held.run->Submit(stop);
  ASSERT_TRUE(after);
  EXPECT_EQ(after->message,
            "run " + std::to_string(held.run->id()) + " is completed; it takes no more commands");
}

// A viewer that takes frames and the end but whose status delivery throws: the exception
// escapes a task of the run's life (its start, which tells the viewers it runs).
class ThrowingViewer : public Viewer {
 public:
  StreamFormat format() const override { return StreamFormat{}; }
  void DeliverFrame(Message) override {}
  void Deliver(Message message, bool last) override {
    if (!last) throw std::runtime_error("the viewer's queue broke");
    std::lock_guard lock(mutex);
    end = *message;
  }
  std::string End() {
    std::lock_guard lock(mutex);
    return end;
  }

 private:
  std::mutex mutex;
  std::string end;
};

// Any exception in a run's life ends that run failed with its message: its worker goes to the
// next run, its viewers hear the end and the manager forgets it. The second run is joined by
// the throwing viewer while it waits for the one worker, and throws as it starts.
TEST(RunManager, AnExceptionInARunsLifeEndsItFailedAndTheNextRunGoesOn) {
  ManagerOptions one_worker;
  one_worker.workers = 1;
  HeldRun held(" running t=0", one_worker);
  ASSERT_NO_FATAL_FAILURE(held.Start());
  ASSERT_TRUE(held.hold.WaitHeld(30s)) << "the first run did not start within 30 s";
  auto reservation = held.manager.Reserve(1);
  auto next_reservation = held.manager.Reserve(1);
  ASSERT_TRUE(reservation && next_reservation);
  const std::shared_ptr<ActiveRun> throwing =
      Create(held.manager, std::move(*reservation), SmallRun());
  // Joined on the run's strand before its start, which the one worker posts after the first.
  const auto viewer = std::make_shared<ThrowingViewer>();
  throwing->Join(viewer, [](ViewerJoin) {});
  const std::int64_t next = Create(held.manager, std::move(*next_reservation), SmallRun())->id();
  held.hold.Release();
  ASSERT_TRUE(Forgotten(held.manager, throwing->id())) << "the failed run was never forgotten";
  const auto stored = Stored(held.writer, throwing->id());
  ASSERT_TRUE(stored);
  EXPECT_EQ(stored->status, storage::RunStatus::kFailed);
  EXPECT_EQ(stored->error, "the run failed: the viewer's queue broke");
  const nlohmann::json end = nlohmann::json::parse(viewer->End());
  EXPECT_EQ(end["status"], "failed");
  EXPECT_EQ(end["error"], "the run failed: the viewer's queue broke");
  ASSERT_TRUE(Forgotten(held.manager, next)) << "the next run did not get the worker";
  EXPECT_EQ(Stored(held.writer, next)->status, storage::RunStatus::kCompleted);
}

// A viewer whose frame delivery throws: the exception escapes the task computing the frames.
class FrameThrowingViewer : public ThrowingViewer {
 public:
  void DeliverFrame(Message) override { throw std::runtime_error("the viewer's socket broke"); }
  void Deliver(Message message, bool last) override {
    if (last) ThrowingViewer::Deliver(std::move(message), last);
  }
};

// An exception while the run computes ends it through the same end as any other: failed, with
// the message as its error, and the frames computed so far stored with their summary. The
// viewer joins while the start is held, so the first frame it is handed after the join (frame
// 1, computed by the task after the start) throws.
TEST(RunManager, AnExceptionWhileComputingEndsTheRunFailedWithItsFramesAndError) {
  HeldRun held(" running t=0");
  ASSERT_NO_FATAL_FAILURE(held.Start());
  ASSERT_TRUE(held.hold.WaitHeld(30s)) << "the run did not start within 30 s";
  const auto viewer = std::make_shared<FrameThrowingViewer>();
  held.run->Join(viewer, [](ViewerJoin) {});
  held.hold.Release();
  ASSERT_TRUE(Forgotten(held.manager, held.run->id())) << "the failed run was never forgotten";
  const auto stored = Stored(held.writer, held.run->id());
  ASSERT_TRUE(stored && stored->summary);
  EXPECT_EQ(stored->status, storage::RunStatus::kFailed);
  EXPECT_EQ(stored->error, "the run failed: the viewer's socket broke");
  EXPECT_EQ(stored->frames, 2);
  EXPECT_EQ(nlohmann::json::parse(*stored->summary)["frames"], 2) << *stored->summary;
  const nlohmann::json end = nlohmann::json::parse(viewer->End());
  EXPECT_EQ(end["status"], "failed");
  EXPECT_EQ(end["error"], "the run failed: the viewer's socket broke");
}

// Weights whose spectrum cannot be computed (two edges of 1e308 into robot 1 of a cycle: the
// eigenvalue iteration does not converge) reach a run past validation: the run still ends
// failed, and its worker goes to the next run (it stayed `running` at 0 % CPU for good).
TEST(RunManager, ARunWhoseDiagnosticsCannotBeComputedStillEnds) {
  const nlohmann::json document = test_support::CycleScenarioDocument(1);
  ParseResult parsed = ParseScenario(document);
  ASSERT_TRUE(parsed.scenario) << parsed.errors.size();
  RunSpec spec;
  spec.row.name = "huge weights";
  spec.row.scenario = document.dump();
  spec.row.robots = 4;
  spec.scenario = std::move(*parsed.scenario);
  spec.scenario.edges[0].weight = 1e308;
  spec.scenario.edges[1].weight = 1e308;
  spec.document = document;
  storage::TempDb db;
  storage::StoreWriter writer(db.path());
  ManagerOptions one_worker;
  one_worker.workers = 1;
  RunManager manager(one_worker, writer);
  auto reservation = manager.Reserve(1);
  auto next_reservation = manager.Reserve(1);
  ASSERT_TRUE(reservation && next_reservation);
  const std::int64_t id = Create(manager, std::move(*reservation), std::move(spec))->id();
  const std::int64_t next = Create(manager, std::move(*next_reservation), SmallRun())->id();
  ASSERT_TRUE(Forgotten(manager, id)) << "the run was never forgotten";
  const auto stored = Stored(writer, id);
  ASSERT_TRUE(stored);
  EXPECT_EQ(stored->status, storage::RunStatus::kFailed);
  ASSERT_TRUE(Forgotten(manager, next)) << "the next run did not get the worker";
  EXPECT_EQ(Stored(writer, next)->status, storage::RunStatus::kCompleted);
}

}  // namespace
}  // namespace guk::runs
