#include "server/runs/active_run.h"

#include "engine/diagnostics.h"
#include "server/request_log.h"
#include "server/runs/frame_codec.h"

namespace guk::runs {

using storage::RunStatus;

Message StatusMessage(RunStatus status, double t) {
  std::string out = R"({"type":"status","status":")";
  out += storage::RunStatusName(status);
  out += R"(","t":)";
  AppendJsonNumber(out, t);
  out += '}';
  return std::make_shared<const std::string>(std::move(out));
}

ActiveRun::ActiveRun(std::int64_t id, storage::RunMode mode, Scenario scenario,
                     nlohmann::json document, double speed, std::vector<ScheduledCommand> schedule)
    : id_(id),
      mode_(mode),
      scenario_(std::move(scenario)),
      document_(std::move(document)),
      schedule_(std::move(schedule)) {
  snapshot_.speed = speed;
  controls_ = ControlsJson(InitialControls(scenario_));
}

nlohmann::json ActiveRun::ControlsNow() const {
  std::lock_guard lock(mutex_);
  return controls_;
}

void ActiveRun::SetControlsNow(nlohmann::json controls) {
  std::lock_guard lock(mutex_);
  controls_ = std::move(controls);
}

std::optional<Refusal> ActiveRun::Submit(RunCommand command) {
  std::lock_guard lock(mutex_);
  const char* name = CommandName(command.kind);
  if (finished_ || stop_queued_) {
    return Refusal{
        409, "run_finished",
        "run " + std::to_string(id_) + " is " +
            std::string(finished_ ? storage::RunStatusName(snapshot_.status) : "stopping") +
            "; it takes no more commands"};
  }
  // A batch run goes as fast as it can: a speed means nothing to it and is let pass.
  if (mode_ == storage::RunMode::kBatch && command.kind == CommandKind::kSpeed) return std::nullopt;
  if (mode_ == storage::RunMode::kBatch && command.kind != CommandKind::kStop) {
    return Refusal{
        409, "not_live",
        "run " + std::to_string(id_) + " is a batch run: it takes only stop, not " + name};
  }
  if (command.kind == CommandKind::kStep && !expect_paused_) {
    return Refusal{409, "not_paused", "step advances a paused run by one frame; pause it first"};
  }
  if (command.kind == CommandKind::kPause) expect_paused_ = true;
  if (command.kind == CommandKind::kResume) expect_paused_ = false;
  if (command.kind == CommandKind::kStop) stop_queued_ = true;
  commands_.push_back(std::move(command));
  command_cv_.notify_all();
  return std::nullopt;
}

RunSnapshot ActiveRun::Snapshot() const {
  std::lock_guard lock(mutex_);
  RunSnapshot out = snapshot_;
  out.viewers = 0;
  for (const auto& viewer : viewers_) out.viewers += viewer.expired() ? 0 : 1;
  return out;
}

ViewerJoin ActiveRun::AddViewer(const std::shared_ptr<Viewer>& viewer) {
  std::lock_guard lock(mutex_);
  std::erase_if(viewers_, [](const std::weak_ptr<Viewer>& v) { return v.expired(); });
  if (!finished_) {
    viewers_.push_back(viewer);
    frame_requested_ = true;
    command_cv_.notify_all();
  }
  return {snapshot_, finished_, end_};
}

FrameSnapshot ActiveRun::LatestFrame() const {
  std::lock_guard lock(mutex_);
  return latest_;
}

int ActiveRun::viewers() const {
  std::lock_guard lock(mutex_);
  int count = 0;
  for (const auto& viewer : viewers_) count += viewer.expired() ? 0 : 1;
  return count;
}

bool ActiveRun::TakeFrameRequest() {
  std::lock_guard lock(mutex_);
  return std::exchange(frame_requested_, false);
}

std::deque<RunCommand> ActiveRun::TakeCommands() {
  std::lock_guard lock(mutex_);
  return std::exchange(commands_, {});
}

void ActiveRun::WaitForCommand(std::optional<std::chrono::steady_clock::time_point> deadline) {
  std::unique_lock lock(mutex_);
  const auto ready = [this] { return !commands_.empty() || interrupted_ || frame_requested_; };
  if (deadline) {
    command_cv_.wait_until(lock, *deadline, ready);
  } else {
    command_cv_.wait(lock, ready);
  }
}

std::vector<std::shared_ptr<Viewer>> ActiveRun::LiveViewers() {
  std::vector<std::shared_ptr<Viewer>> out;
  std::erase_if(viewers_, [&out](const std::weak_ptr<Viewer>& weak) {
    if (auto viewer = weak.lock()) {
      out.push_back(std::move(viewer));
      return false;
    }
    return true;
  });
  return out;
}

void ActiveRun::Broadcast(const Message& message) {
  std::vector<std::shared_ptr<Viewer>> viewers;
  {
    std::lock_guard lock(mutex_);
    viewers = LiveViewers();
  }
  for (const auto& viewer : viewers) viewer->Deliver(message, false);
}

void ActiveRun::SetStatus(RunStatus status, double t) {
  {
    std::lock_guard lock(mutex_);
    snapshot_.status = status;
    snapshot_.t = t;
  }
  log::RunStatus(id_, storage::RunStatusName(status), t);  // the server log (request_log.h)
  Broadcast(StatusMessage(status, t));
}

void ActiveRun::SetProgress(long frames, double t, double speed) {
  std::lock_guard lock(mutex_);
  snapshot_.frames = frames;
  snapshot_.t = t;
  snapshot_.speed = speed;
}

void ActiveRun::SetStored(long frames, double t) {
  std::lock_guard lock(mutex_);
  snapshot_.stored_frames = frames;
  snapshot_.stored_t = t;
}

void ActiveRun::PublishFrame(Message frame) {
  std::lock_guard lock(mutex_);
  latest_.seq += 1;
  latest_.message = std::move(frame);
}

void ActiveRun::Finish(RunStatus status, double t, Message end) {
  std::vector<std::shared_ptr<Viewer>> viewers;
  {
    std::lock_guard lock(mutex_);
    snapshot_.status = status;
    snapshot_.t = t;
    finished_ = true;
    end_ = end;
    viewers = LiveViewers();
    viewers_.clear();
  }
  log::RunStatus(id_, storage::RunStatusName(status), t);
  const Message status_message = StatusMessage(status, t);
  for (const auto& viewer : viewers) {
    viewer->Deliver(status_message, false);
    viewer->Deliver(end, true);
  }
}

std::shared_ptr<const guk::Diagnostics> ActiveRun::Diagnostics() {
  std::lock_guard lock(diagnostics_mutex_);
  if (!diagnostics_) diagnostics_ = std::make_shared<const guk::Diagnostics>(Diagnose(scenario_));
  return diagnostics_;
}

void ActiveRun::Interrupt() {
  std::lock_guard lock(mutex_);
  interrupted_ = true;
  command_cv_.notify_all();
}

bool ActiveRun::interrupted() const {
  std::lock_guard lock(mutex_);
  return interrupted_;
}

}  // namespace guk::runs
