#pragma once

// One run from the moment it is queued until it has finished: its scenario, the commands
// waiting for the worker, its live status and the viewers watching it (Beast's shared_state,
// one per run). The worker thread and the I/O threads meet here, under one mutex; a frame
// message is serialised once and shared by every viewer, newest wins.

#include <chrono>
#include <condition_variable>
#include <cstdint>
#include <deque>
#include <memory>
#include <mutex>
#include <optional>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "engine/diagnostics.h"
#include "engine/scenario.h"
#include "server/runs/run_command.h"
#include "server/runs/viewer.h"
#include "server/storage/store.h"

namespace guk::runs {

// Why a command was refused: an HTTP status and a snake_case code.
struct Refusal {
  int http_status = 409;
  std::string code;
  std::string message;
};

struct FrameSnapshot {
  std::uint64_t seq = 0;  // 0: no frame yet
  Message message;
};

struct RunSnapshot {
  storage::RunStatus status = storage::RunStatus::kQueued;
  double t = 0;      // the newest frame's time
  double speed = 1;  // live runs
  long frames = 0;   // frames computed
  int viewers = 0;
  long stored_frames = 0;  // frames handed to the writer
  double stored_t = 0;     // the newest of them
};

// A command a replay applies when the run reaches its time (a stored `set` event).
struct ScheduledCommand {
  double t = 0;
  RunCommand command;
};

struct ViewerJoin {
  RunSnapshot snapshot;
  bool finished = false;
  Message end;  // the `end` message when finished
};

class ActiveRun {
 public:
  ActiveRun(std::int64_t id, storage::RunMode mode, Scenario scenario, nlohmann::json document,
            double speed, std::vector<ScheduledCommand> schedule = {});

  std::int64_t id() const { return id_; }
  storage::RunMode mode() const { return mode_; }
  const Scenario& scenario() const { return scenario_; }
  const nlohmann::json& document() const { return document_; }
  const std::vector<ScheduledCommand>& schedule() const { return schedule_; }  // by t

  // Client side (I/O or API threads). Accepts the command for the worker, or says why not.
  std::optional<Refusal> Submit(RunCommand command);
  RunSnapshot Snapshot() const;
  ViewerJoin AddViewer(const std::shared_ptr<Viewer>& viewer);
  FrameSnapshot LatestFrame() const;
  int viewers() const;

  // Worker side.
  std::deque<RunCommand> TakeCommands();
  // True once after a viewer joined: the current frame should be published (a paused run
  // would otherwise show a new viewer nothing).
  bool TakeFrameRequest();
  // Waits until a command arrives or the deadline passes (none: until a command).
  void WaitForCommand(std::optional<std::chrono::steady_clock::time_point> deadline);
  void SetStatus(storage::RunStatus status, double t);  // tells the viewers
  void SetProgress(long frames, double t, double speed);
  void SetStored(long frames, double t);
  void PublishFrame(Message frame);
  // The run is over: viewers get `status` and `end`; later viewers get them on joining.
  void Finish(storage::RunStatus status, double t, Message end);
  void Broadcast(const Message& message);

  // The controls now (gains, region), as JSON: the scenario's until the worker sets them.
  nlohmann::json ControlsNow() const;
  void SetControlsNow(nlohmann::json controls);

  // The diagnostics of the scenario, computed once by whoever needs them first.
  std::shared_ptr<const guk::Diagnostics> Diagnostics();

  // For the run manager's shutdown: the worker stops the run as `interrupted`.
  void Interrupt();
  bool interrupted() const;

 private:
  std::vector<std::shared_ptr<Viewer>> LiveViewers();  // with mutex_ held

  const std::int64_t id_;
  const storage::RunMode mode_;
  const Scenario scenario_;
  const nlohmann::json document_;
  const std::vector<ScheduledCommand> schedule_;

  mutable std::mutex mutex_;
  std::condition_variable command_cv_;
  std::deque<RunCommand> commands_;
  bool frame_requested_ = false;
  bool expect_paused_ = false;  // as it will be once the queued commands are applied
  bool stop_queued_ = false;
  bool interrupted_ = false;
  RunSnapshot snapshot_;
  bool finished_ = false;
  Message end_;
  FrameSnapshot latest_;
  std::vector<std::weak_ptr<Viewer>> viewers_;
  nlohmann::json controls_;

  std::mutex diagnostics_mutex_;
  std::shared_ptr<const guk::Diagnostics> diagnostics_;
};

// {"type":"status","status":S,"t":T}
Message StatusMessage(storage::RunStatus status, double t);

}  // namespace guk::runs
