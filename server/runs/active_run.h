#pragma once

// One run from the moment it is queued until it has finished: a state machine advanced by
// short tasks on the worker pool (DESIGN §4). Everything that changes the run happens
// on its strand: computing frames (a slice of about 20 ms, then the task yields), a live run's
// next frame (an Asio timer at its pace deadline), commands, viewers joining and leaving. A
// paused run has no task at all. After each change the strand publishes one immutable
// RunSnapshot, and every reader (REST, the WebSocket hello, the history list) reads that.
// Nothing here sleeps a thread; the engine is told when to stop through AdvanceLimits.

#include <atomic>
#include <chrono>
#include <cstdint>
#include <deque>
#include <functional>
#include <memory>
#include <mutex>
#include <optional>
#include <string>
#include <string_view>
#include <utility>
#include <vector>

#include <boost/asio/steady_timer.hpp>
#include <boost/asio/strand.hpp>
#include <boost/asio/thread_pool.hpp>
#include <nlohmann/json.hpp>

#include "engine/diagnostics.h"
#include "engine/scenario_config.h"
#include "engine/simulation.h"
#include "server/process/heap_policy.h"
#include "server/runs/run_command.h"
#include "server/runs/viewer.h"
#include "server/storage/store.h"
#include "server/storage/writer.h"

namespace guk::runs {

// Why a command was refused: an HTTP status and a snake_case code.
struct Refusal {
  int http_status = 409;
  std::string code;
  std::string message;
  std::string path;
};

// What became of a command, told on the run's strand: applied at t, held until the run
// starts (a queued run), or refused.
struct CommandVerdict {
  std::optional<Refusal> refusal;
  bool pending = false;  // held for a queued run
  double t = 0;          // applied at this simulated time
};
using VerdictHandler = std::function<void(const CommandVerdict&)>;

// The state every reader sees, replaced as a whole on each change.
struct RunSnapshot {
  storage::RunStatus status = storage::RunStatus::kQueued;
  double t = 0;      // the newest frame's time
  double speed = 1;  // live runs: × real time
  long frames = 0;   // frames computed
  int viewers = 0;
  long stored_frames = 0;                          // frames handed to the writer
  double stored_t = 0;                             // the newest of them
  std::shared_ptr<const nlohmann::json> controls;  // ControlsJson of the controls now

  bool finished() const { return storage::IsFinished(status); }
};

// How a run ended, from its final state: told to the run manager before anyone hears of the
// end (the published snapshot may still be one taken before the last frames).
struct RunEnd {
  storage::RunStatus status = storage::RunStatus::kCompleted;
  long frames = 0;  // frames computed, the last one included
  double t = 0;     // the last frame's time
};

// A command a replay applies when the run reaches its time (a stored event).
struct ScheduledCommand {
  double t = 0;
  RunCommand command;
};

// What a joining viewer starts from, decided on the run's strand: the store holds frames
// [0, history_frames) once the writer is flushed, and first_frame is frame history_frames in
// the viewer's format (null when the run has none yet: its first frame comes live).
struct ViewerJoin {
  std::shared_ptr<const RunSnapshot> snapshot;
  long history_frames = 0;
  double history_t = 0;  // t of frame history_frames - 1
  Message first_frame;
  bool finished = false;
  Message end;  // the `end` message when finished
};

// What every run of one manager shares.
struct RunOptions {
  std::size_t batch_frames = 256;  // frames per hand-over to the writer
  // A live run hands its frames to the writer at least this often (and when paused, joined,
  // or finished) rather than one job per frame: 500 live runs at 10 frames/s each, one job
  // per frame, filled the writer's queue and blocked the workers behind it.
  std::chrono::milliseconds live_store_interval{1000};
  std::chrono::milliseconds slice{20};        // compute before a task yields
  double max_frame_seconds = 60;              // compute for one frame before the run fails
  std::chrono::milliseconds live_idle_timeout{// no viewer, no command: `abandoned`
                                              std::chrono::minutes(30)};
  std::size_t max_pending_commands = 64;  // sent, not yet applied (a queued run holds them)
  // Events a run stores (--max-events-per-run); past them a command is refused, the last place
  // kept for a stop (dropping one silently would make a replay inexact).
  std::int64_t max_events = storage::kMaxEventsPerRun;
};

using Executor = boost::asio::thread_pool::executor_type;

class ActiveRun : public std::enable_shared_from_this<ActiveRun> {
 public:
  ActiveRun(std::int64_t id, storage::RunMode mode, Scenario scenario, nlohmann::json document,
            double speed, std::vector<ScheduledCommand> schedule, storage::StoreWriter& writer,
            Executor executor, const RunOptions& options,
            std::function<void(ActiveRun&, const RunEnd&)> on_finished);
  ~ActiveRun();

  std::int64_t id() const { return id_; }
  storage::RunMode mode() const { return mode_; }
  bool live() const { return mode_ == storage::RunMode::kLive; }
  const Scenario& scenario() const { return scenario_; }
  const nlohmann::json& document() const { return document_; }

  // Any thread.
  std::shared_ptr<const RunSnapshot> Snapshot() const;
  // Refused at once when the run has finished or has too many commands waiting; otherwise
  // the verdict comes from the strand (through on_verdict, if given).
  std::optional<Refusal> Submit(RunCommand command, VerdictHandler on_verdict = {});
  void Join(const std::shared_ptr<Viewer>& viewer, std::function<void(ViewerJoin)> joined);
  void Leave(const Viewer* viewer);
  std::shared_ptr<const guk::Diagnostics> Diagnostics();
  storage::RunStatus status() const { return status_.load(); }

  // The run manager's.
  void Start();
  bool started() const { return started_.load(); }  // Start() was called
  // Its end is decided: from here on it is being stored and told, and no longer counts as
  // running or as holding a live place.
  bool ending() const { return storage::IsFinished(status_.load()); }
  void CancelQueued();  // never started: stored as cancelled
  void Interrupt();     // the server stops: ends `interrupted` within a slice

 private:
  // On the strand (run_worker.cc).
  bool paused() const { return status_.load() == storage::RunStatus::kPaused; }
  bool ended() const { return storage::IsFinished(status_.load()); }
  void OnStart();
  void OnCommand(RunCommand command, const VerdictHandler& on_verdict);
  CommandVerdict Apply(RunCommand& command, bool scheduled = false);  // scheduled: a replay's
  std::optional<Refusal> EventCapRefusal(const RunCommand& command, std::int64_t events) const;
  bool TrySet(const RunCommand& command, CommandVerdict& verdict);
  void ApplySchedule();
  void ApplyHeld();
  void Compute();
  void ScheduleNext();
  void OnIdleCheck(std::uint64_t generation);
  void ArmIdleTimer();
  void StoreFrame();
  void HandOver();
  void PublishFrame(bool force);
  void Publish();
  void Event(const RunCommand& command);
  // The only writer of the run's status. Every change is stored, logged, published in the
  // snapshot and broadcast to the viewers here. An end (whatever ends the run: a status of the
  // engine, a command, an interrupt, an exception) also stores the summary and tells the
  // manager, the viewers and the held commands, once; a transition to an end after the end is
  // nothing. Any other step outside AllowedTransition is a programming error (std::logic_error).
  // `error` is the run's error of an end; `reason` the summary's reason ("abandoned").
  void Transition(storage::RunStatus to, std::optional<std::string> error = std::nullopt,
                  std::optional<std::string> reason = std::nullopt);
  // An end on its way: stored (StoreEnd), then told (TellEnd), each step a completion handler
  // of the writer on the strand.
  struct End {
    storage::RunStatus status;
    std::optional<nlohmann::json> summary;  // the engine's; TellEnd gives it the final status
    std::optional<std::string> error;
  };
  void StoreEnd(End end) noexcept;
  void TellEnd(End end) noexcept;
  // A fault of the run's frames (RunFault) makes the end a failure that says so.
  void TakeFault(End& end) const;
  // `then` on the strand once every write queued so far has been committed (or has failed).
  void AfterQueuedWrites(std::function<void()> then) noexcept;
  void AnswerFinishedJoin(const std::function<void(ViewerJoin)>& joined) noexcept;
  // The one boundary of the run's life: every task on the strand runs inside it, and an
  // exception that escapes a task ends the run through Transition(failed) with its message.
  template <class Task>
  void Guarded(Task&& task) noexcept {
    try {
      std::forward<Task>(task)();
    } catch (const std::exception& e) {
      Fail(e.what());
    } catch (...) {
      Fail("an exception that is not a std::exception");
    }
  }
  void Fail(std::string_view what) noexcept;
  void OnJoin(const std::shared_ptr<Viewer>& viewer, const std::function<void(ViewerJoin)>& joined);
  void OnLeave(const Viewer* viewer);
  std::vector<std::shared_ptr<Viewer>> LiveViewers();
  void Broadcast(const Message& message);

  // First, so that it ends after everything else the run holds (server/process/heap_policy.h).
  const HeapInUse heap_in_use_;
  const std::int64_t id_;
  const storage::RunMode mode_;
  const Scenario scenario_;
  const std::vector<std::string> constraint_names_;  // of scenario_.constraints, in order
  const nlohmann::json document_;
  const std::vector<ScheduledCommand> schedule_;
  storage::StoreWriter& writer_;
  const RunOptions& options_;
  const std::function<void(ActiveRun&, const RunEnd&)> on_finished_;
  boost::asio::strand<Executor> strand_;
  boost::asio::steady_timer pace_timer_;
  boost::asio::steady_timer idle_timer_;

  // Any thread.
  mutable std::mutex snapshot_mutex_;
  std::shared_ptr<const RunSnapshot> snapshot_;
  std::atomic<bool> stop_{false};  // the engine looks at it inside a frame
  // Written by Transition alone (on the strand); read anywhere. The snapshot holds a copy.
  std::atomic<storage::RunStatus> status_{storage::RunStatus::kQueued};
  std::atomic<bool> started_{false};
  std::atomic<std::size_t> pending_commands_{0};
  std::mutex diagnostics_mutex_;
  std::shared_ptr<const guk::Diagnostics> diagnostics_;

  // The strand's own.
  using Clock = std::chrono::steady_clock;
  std::unique_ptr<Simulation> simulation_;  // from the start on
  RunSnapshot state_;                       // what the next Publish() makes a snapshot of
  std::deque<std::pair<RunCommand, VerdictHandler>> held_;  // until started / frame ends
  std::vector<storage::FrameRow> pending_;
  Clock::time_point pending_since_;  // when the oldest of pending_ was computed
  std::vector<std::weak_ptr<Viewer>> viewers_;
  long steps_ = 0;           // paused: frames still to compute for `step`
  std::int64_t events_ = 0;  // events handed to the writer
  std::size_t next_scheduled_ = 0;
  Clock::time_point anchor_wall_;
  double anchor_t_ = 0;
  double frame_compute_s_ = 0;  // compute spent on the frame being made
  std::uint64_t pace_generation_ = 0;
  std::uint64_t idle_generation_ = 0;
  bool task_pending_ = false;  // a Compute is posted or its timer armed
  Clock::time_point last_activity_;
  double previous_t_ = 0;  // the t of the frame before the newest
  Message end_;            // once finished
  // Viewers that joined while the end was being stored: they are answered when it is told.
  std::vector<std::function<void(ViewerJoin)>> joins_at_end_;
  Clock::time_point last_publish_{};
  long last_published_ = -1;
};

// {"type":"status","status":S,"t":T}
Message StatusMessage(storage::RunStatus status, double t);

}  // namespace guk::runs
