// RunManager::Execute: one run on a worker thread, from `running` to its end. Batch runs go as
// fast as the engine goes; live runs are paced at real time × speed and take commands between
// frames. Frames go to the StoreWriter in batches; viewers get a frame message serialised once.

#include <algorithm>
#include <chrono>
#include <cmath>

#include "engine/simulation.h"
#include "engine/summary.h"
#include "server/runs/frame_codec.h"
#include "server/runs/run_manager.h"

namespace guk::runs {

namespace {

using Clock = std::chrono::steady_clock;
using storage::RunStatus;

// How often a batch run with viewers serialises a frame for them (they pull at their own fps).
constexpr auto kBatchPublishInterval = std::chrono::milliseconds(5);

class RunLoop {
 public:
  RunLoop(const std::shared_ptr<ActiveRun>& run, storage::StoreWriter& writer,
          std::size_t batch_frames)
      : run_(*run),
        writer_(writer),
        batch_frames_(run->mode() == storage::RunMode::kLive ? 1 : batch_frames),
        live_(run->mode() == storage::RunMode::kLive),
        simulation_(run->scenario()) {
    speed_ = run->Snapshot().speed;
  }

  void Go() {
    run_.SetStatus(RunStatus::kRunning, 0);
    writer_.UpdateRunStatus(run_.id(), RunStatus::kRunning);
    Store(simulation_.frame());
    run_.SetProgress(1, 0, speed_);
    Publish(true);
    Anchor();
    while (!simulation_.done() && !stopped_ && !storage_failed_) {
      ApplyCommands();
      if (stopped_) break;
      if (run_.TakeFrameRequest()) Publish(true);  // a new viewer sees where the run is
      if (run_.interrupted()) {
        interrupted_ = true;
        break;
      }
      if (paused_ && steps_ == 0) {
        run_.WaitForCommand(std::nullopt);
        continue;
      }
      if (live_ && !paused_) {
        const auto deadline = anchor_wall_ + Seconds((NextFrameTime() - anchor_t_) / speed_);
        if (Clock::now() < deadline) {
          run_.WaitForCommand(deadline);
          if (Clock::now() < deadline) continue;  // woken by a command
        }
      }
      if (steps_ > 0) --steps_;
      if (simulation_.Advance()) Store(simulation_.frame());
      run_.SetProgress(simulation_.frame().index + 1, simulation_.frame().t, speed_);
      Publish(simulation_.done());
    }
    Finish();
  }

 private:
  static Clock::duration Seconds(double s) {
    return std::chrono::duration_cast<Clock::duration>(std::chrono::duration<double>(s));
  }
  double NextFrameTime() const {
    return static_cast<double>(simulation_.frame().index + 1) * simulation_.scenario().sim.dt_out;
  }
  void Anchor() {
    anchor_wall_ = Clock::now();
    anchor_t_ = simulation_.frame().t;
  }

  void Store(const Frame& frame) {
    pending_.push_back(ToFrameRow(frame));
    if (pending_.size() >= batch_frames_) HandOver();
  }
  void HandOver() {
    if (pending_.empty()) return;
    const long frames = pending_.back().index + 1;
    const double t = pending_.back().t;
    writer_.AppendFrames(run_.id(), std::move(pending_));
    pending_.clear();
    run_.SetStored(frames, t);
    // The database refused an earlier batch of this run (full disk): computing on is useless.
    if (writer_.RunFault(run_.id())) storage_failed_ = true;
  }

  void Publish(bool force) {
    if (run_.viewers() == 0 || simulation_.frame().index == last_published_) return;
    const auto now = Clock::now();
    if (!force && !live_ && now - last_publish_ < kBatchPublishInterval) return;
    last_publish_ = now;
    last_published_ = simulation_.frame().index;
    run_.PublishFrame(std::make_shared<const std::string>(FrameMessage(simulation_.frame())));
  }

  void Event(const RunCommand& command) {
    writer_.AddEvent(run_.id(), simulation_.frame().t, CommandName(command.kind),
                     command.params.dump());
  }

  // A set, applied from this frame's instant: the next control instant of the integration, so
  // the event's t is the time the engine applies it (DESIGN §2 "Switching"). False when its
  // region cannot hold the robots where they are.
  bool ApplySetCommand(const RunCommand& command) {
    const Controls next = ApplySet(simulation_.controls(), command);
    const double t = simulation_.frame().t;
    if (next.region) {
      if (auto misfit = RegionMisfit(*next.region, simulation_.frame())) {
        if (command.outcome) command.outcome->set_value({t, *misfit});
        run_.Broadcast(std::make_shared<const std::string>(nlohmann::json{
            {"type", "error"},
            {"code", "invalid_command"},
            {"path", "/region/outer"},
            {"message", "set not applied at t = " + std::to_string(simulation_.frame().t) + ": " +
                            *misfit}}.dump()));
        return false;
      }
    }
    simulation_.SetControls(next);
    run_.SetControlsNow(ControlsJson(next));
    if (command.outcome) command.outcome->set_value({t, std::nullopt});
    return true;
  }

  // A replay's stored sets, each at the frame whose time it was recorded with.
  void ApplySchedule() {
    const auto& schedule = run_.schedule();
    const double t = simulation_.frame().t;
    while (next_scheduled_ < schedule.size() &&
           schedule[next_scheduled_].t <= t + 1e-9 * std::max(1.0, std::abs(t))) {
      const RunCommand& command = schedule[next_scheduled_++].command;
      if (ApplySetCommand(command)) Event(command);
    }
  }

  void ApplyCommands() {
    ApplySchedule();
    for (RunCommand& command : run_.TakeCommands()) {
      const double t = simulation_.frame().t;
      switch (command.kind) {
        case CommandKind::kPause:
          if (paused_) continue;
          paused_ = true;
          run_.SetStatus(RunStatus::kPaused, t);
          writer_.UpdateRunStatus(run_.id(), RunStatus::kPaused);
          break;
        case CommandKind::kResume:
          if (!paused_) continue;
          paused_ = false;
          steps_ = 0;
          Anchor();
          run_.SetStatus(RunStatus::kRunning, t);
          writer_.UpdateRunStatus(run_.id(), RunStatus::kRunning);
          break;
        case CommandKind::kStep:
          if (!paused_) continue;
          ++steps_;
          break;
        case CommandKind::kSpeed:
          speed_ = command.speed;
          Anchor();
          run_.SetProgress(simulation_.frame().index + 1, t, speed_);
          break;
        case CommandKind::kSet:
          if (!ApplySetCommand(command)) continue;
          break;
        case CommandKind::kStop:
          stopped_ = true;
          break;
      }
      Event(command);
    }
  }

  void Finish() {
    HandOver();
    RunStatus status;
    if (interrupted_) {
      status = RunStatus::kInterrupted;
    } else if (stopped_) {
      status = RunStatus::kCancelled;
    } else {
      status = storage::ParseRunStatus(ToString(simulation_.status())).value_or(RunStatus::kFailed);
    }
    nlohmann::json summary = SummaryJson(simulation_, *run_.Diagnostics());
    if (interrupted_ || stopped_) summary["status"] = storage::RunStatusName(status);
    std::optional<std::string> error;
    if (!simulation_.failure().empty()) error = simulation_.failure();
    if (interrupted_) error = "the server stopped during the run";
    writer_.Flush();  // a fault of the last frames is known before the end is told
    if (auto fault = writer_.RunFault(run_.id())) {
      status = RunStatus::kFailed;
      summary["status"] = "failed";
      error = "storage: " + *fault;
    }
    writer_.FinishRun(run_.id(), status, summary.dump(), error);
    writer_.Flush();  // a viewer or reader that comes after Forget() finds the end stored
    nlohmann::json end = {{"type", "end"},
                          {"status", storage::RunStatusName(status)},
                          {"summary", std::move(summary)}};
    if (run_.viewers() > 0) Publish(true);
    run_.Finish(status, simulation_.frame().t, std::make_shared<const std::string>(end.dump()));
  }

  ActiveRun& run_;
  storage::StoreWriter& writer_;
  const std::size_t batch_frames_;
  const bool live_;
  Simulation simulation_;
  std::vector<storage::FrameRow> pending_;
  double speed_ = 1;
  bool paused_ = false;
  bool stopped_ = false;
  bool interrupted_ = false;
  bool storage_failed_ = false;
  long steps_ = 0;
  std::size_t next_scheduled_ = 0;
  Clock::time_point anchor_wall_;
  double anchor_t_ = 0;
  Clock::time_point last_publish_{};
  long last_published_ = -1;  // the frame index last handed to the viewers
};

}  // namespace

void RunManager::Execute(const std::shared_ptr<ActiveRun>& run) {
  try {
    RunLoop(run, writer_, options_.batch_frames).Go();
  } catch (const std::exception& e) {
    const std::string message = std::string("the run failed: ") + e.what();
    writer_.FinishRun(run->id(), RunStatus::kFailed, std::nullopt, message);
    writer_.Flush();
    run->Finish(RunStatus::kFailed, 0,
                std::make_shared<const std::string>(nlohmann::json{
                    {"type", "end"}, {"status", "failed"}, {"summary", nullptr}, {"error", message}}
                                                        .dump()));
  }
}

}  // namespace guk::runs
