// ActiveRun on its strand: the state machine of one run. A task computes frames for at most a
// slice (RunOptions::slice) and yields; a live run computes one frame per task, the next one
// scheduled by the pace timer at its deadline; a paused run has no task. Commands are applied
// between frames (a live frame cut by the slice holds them until it is done), except a stop,
// which the engine sees inside the frame through the stop flag.

#include <algorithm>
#include <cmath>
#include <map>

#include <boost/asio/post.hpp>

#include "engine/scenario/summary.h"
#include "engine/value_format.h"
#include "server/request_log.h"
#include "server/runs/active_run.h"
#include "server/runs/frame_codec.h"
#include "server/runs/run_transitions.h"
#include "server/storage/stored_summary.h"

namespace guk::runs {

namespace net = boost::asio;
using storage::RunStatus;

namespace {

// How often a batch run with viewers encodes a frame for them (they pull at their own fps).
constexpr auto kBatchPublishInterval = std::chrono::milliseconds(5);
// A pace deadline further away than this is as good as never (and stays inside the clock's
// range whatever t and speed are).
constexpr double kMaxWaitSeconds = 1e6;

std::chrono::steady_clock::duration Seconds(double s) {
  return std::chrono::duration_cast<std::chrono::steady_clock::duration>(
      std::chrono::duration<double>(std::clamp(s, 0.0, kMaxWaitSeconds)));
}

}  // namespace

void ActiveRun::OnStart() {
  if (ended()) return;  // cancelled while it was queued
  simulation_ = std::make_unique<Simulation>(scenario_);
  StoreFrame();
  Transition(RunStatus::kRunning);
  PublishFrame(true);
  anchor_wall_ = Clock::now();
  anchor_t_ = simulation_->frame().t;
  ApplySchedule();
  ApplyHeld();  // what was sent while it was queued, in order
  if (!ended() && simulation_->done()) {
    return Transition(simulation_->status(), std::nullopt);
  }
  Publish();
  ArmIdleTimer();
  ScheduleNext();
}

void ActiveRun::ScheduleNext() {
  if (ended() || task_pending_ || !simulation_) return;
  if (live() && paused() && steps_ == 0 && !simulation_->within_frame()) {
    return HandOver();  // no task: what a paused run has computed is stored now
  }
  const std::uint64_t generation = ++pace_generation_;
  task_pending_ = true;
  const auto go = [self = shared_from_this(), generation] {
    if (generation != self->pace_generation_) return;  // cancelled by a pause or the end
    self->task_pending_ = false;
    self->Guarded([&] { self->Compute(); });
  };
  const bool paced = live() && !paused() && !simulation_->within_frame();
  const double next_t = static_cast<double>(simulation_->frame().index + 1) * scenario_.sim.dt_out;
  const Clock::time_point deadline = anchor_wall_ + Seconds((next_t - anchor_t_) / state_.speed);
  if (!paced || deadline <= Clock::now()) {
    net::post(strand_, go);
    return;
  }
  // A slow pace (a low speed) would keep the frames computed so far from the store longer.
  if (!pending_.empty() && deadline > pending_since_ + options_.live_store_interval) HandOver();
  pace_timer_.expires_at(deadline);
  pace_timer_.async_wait([go](const boost::system::error_code& ec) {
    if (!ec) go();
  });
}

void ActiveRun::Compute() {
  if (ended()) return;
  {
    const Clock::time_point slice_end = Clock::now() + options_.slice;
    for (;;) {
      const Clock::time_point start = Clock::now();
      const Clock::time_point deadline =
          std::min(slice_end, start + Seconds(options_.max_frame_seconds - frame_compute_s_));
      const AdvanceResult result = simulation_->Advance(AdvanceLimits{deadline, &stop_});
      frame_compute_s_ += std::chrono::duration<double>(Clock::now() - start).count();
      switch (result) {
        case AdvanceResult::kFrame:
          frame_compute_s_ = 0;
          if (steps_ > 0) --steps_;
          StoreFrame();
          // The database refused an earlier batch of this run (a full disk): computing on is
          // useless, and the frames stored stay a gap-free prefix.
          if (auto fault = writer_.RunFault(id_)) {
            return Transition(RunStatus::kFailed, "storage: " + *fault);
          }
          PublishFrame(simulation_->done());
          ApplySchedule();
          ApplyHeld();
          if (ended()) return;
          if (simulation_->done()) return Transition(simulation_->status(), std::nullopt);
          if (live()) {
            Publish();
            return ScheduleNext();
          }
          break;
        case AdvanceResult::kNoFrame:
          return Transition(simulation_->status(), std::nullopt);
        case AdvanceResult::kStopped:
          return;  // the stop (or the interrupt) posted behind this task ends the run
        case AdvanceResult::kOutOfBudget:
          if (frame_compute_s_ >= options_.max_frame_seconds) {
            const long next = simulation_->frame().index + 1;
            return Transition(RunStatus::kFailed,
                              "frame " + std::to_string(next) + " (t = " +
                                  FormatTime(static_cast<double>(next) * scenario_.sim.dt_out) +
                                  ") took more than " + FormatTime(options_.max_frame_seconds) +
                                  " s of compute (--max-frame-seconds); the run stops at t = " +
                                  FormatTime(simulation_->frame().t));
          }
          break;
      }
      if (Clock::now() >= slice_end) {
        // Yield: what is due on the pool (live frames first among them) runs before the rest.
        Publish();
        return ScheduleNext();
      }
    }
  }
}

void ActiveRun::OnCommand(RunCommand command, const VerdictHandler& on_verdict) {
  last_activity_ = Clock::now();
  CommandVerdict verdict;
  if (ended()) {
    verdict.refusal = Refusal{409, "run_finished",
                              "run " + std::to_string(id_) + " is " +
                                  std::string(storage::RunStatusName(state_.status)) +
                                  "; it takes no more commands",
                              ""};
  } else if (held_.size() >= options_.max_pending_commands) {
    // A queued run holds what it is sent until it starts: a bounded list.
    verdict.refusal =
        Refusal{429, "too_many_commands",
                "run " + std::to_string(id_) + " holds " + std::to_string(held_.size()) +
                    " commands until it starts; send more once it runs",
                ""};
  } else if (auto refusal =
                 simulation_ ? std::nullopt : EventCapRefusal(command, std::ssize(held_))) {
    verdict.refusal = std::move(refusal);  // a queued run's held commands become its events
  } else if (!simulation_) {
    // Queued: applied when it starts, in the order sent.
    held_.emplace_back(std::move(command), VerdictHandler{});
    verdict.pending = true;
  } else if (live() && simulation_->within_frame() && command.kind != CommandKind::kStop) {
    // Between two frames only: its event's t must be the frame's (DESIGN §2 "Switching").
    held_.emplace_back(std::move(command), on_verdict);
    return;
  } else {
    verdict = Apply(command);
  }
  // The snapshot first: a client that reads the run after the answer sees the command's effect.
  if (!ended()) {
    ArmIdleTimer();
    Publish();
    ScheduleNext();
  }
  if (on_verdict) on_verdict(verdict);
}

void ActiveRun::ApplyHeld() {
  while (!held_.empty() && !ended()) {
    auto [command, on_verdict] = std::move(held_.front());
    held_.pop_front();
    const CommandVerdict verdict = Apply(command);
    if (on_verdict) on_verdict(verdict);
  }
}

// Every applied command is stored as an event that a replay applies again, so one past the
// cap is refused, not dropped; the last place is a stop's, so a run can always be stopped.
std::optional<Refusal> ActiveRun::EventCapRefusal(const RunCommand& command,
                                                  std::int64_t events) const {
  if (command.kind == CommandKind::kStop || events + 1 < options_.max_events) return std::nullopt;
  return Refusal{409, "too_many_events",
                 "run " + std::to_string(id_) + " has " + std::to_string(events) +
                     " events, the most it keeps besides a stop (--max-events-per-run " +
                     std::to_string(options_.max_events) + "); it takes only stop now",
                 ""};
}

CommandVerdict ActiveRun::Apply(RunCommand& command, bool scheduled) {
  CommandVerdict verdict;
  const double t = simulation_->frame().t;
  verdict.t = t;
  const char* name = CommandName(command.kind);
  // A batch run goes as fast as it can: a speed means nothing to it and is let pass.
  if (!live() && command.kind == CommandKind::kSpeed) return verdict;
  if (!live() && command.kind != CommandKind::kStop) {
    verdict.refusal = Refusal{
        409, "not_live",
        "run " + std::to_string(id_) + " is a batch run: it takes only stop, not " + name, ""};
    return verdict;
  }
  if (!scheduled) {
    if (auto refusal = EventCapRefusal(command, events_)) {
      verdict.refusal = std::move(refusal);
      return verdict;
    }
  }
  switch (command.kind) {
    case CommandKind::kPause:
      if (paused()) return verdict;
      ++pace_generation_;  // no task while paused
      pace_timer_.cancel();
      task_pending_ = false;
      Transition(RunStatus::kPaused);
      break;
    case CommandKind::kResume:
      if (!paused()) return verdict;
      steps_ = 0;
      anchor_wall_ = Clock::now();
      anchor_t_ = t;
      Transition(RunStatus::kRunning);
      break;
    case CommandKind::kStep:
      if (!paused()) {
        verdict.refusal = Refusal{409, "not_paused",
                                  "step advances a paused run by one frame; pause it first", ""};
        return verdict;
      }
      ++steps_;
      break;
    case CommandKind::kSpeed:
      state_.speed = command.speed;
      anchor_wall_ = Clock::now();
      anchor_t_ = t;
      break;
    case CommandKind::kSet:
      if (!TrySet(command, verdict)) return verdict;
      break;
    case CommandKind::kStop:
      Event(command);
      Transition(RunStatus::kCancelled, std::nullopt);
      return verdict;
  }
  Event(command);
  return verdict;
}

// A set, applied from this frame's instant: the next control instant of the integration, so
// the event's t is the time the engine applies it (DESIGN §2 "Switching"). False when its
// region cannot hold the robots where they are.
bool ActiveRun::TrySet(const RunCommand& command, CommandVerdict& verdict) {
  const Controls next = guk::runs::ApplySet(simulation_->controls(), command);
  // The engine decides: a region that cannot hold the robots where they are is refused.
  const ControlsVerdict set = simulation_->SetControls(next);
  if (!set.applied) {
    const std::string message =
        "set not applied at t = " + FormatTime(verdict.t) + ": " + set.message;
    verdict.refusal = Refusal{409, "invalid_command", message, set.path};
    Broadcast(std::make_shared<const std::string>(nlohmann::json{
        {"type", "error"}, {"code", "invalid_command"}, {"path", set.path}, {"message", message}}
                                                      .dump()));
    return false;
  }
  state_.controls = std::make_shared<const nlohmann::json>(ControlsJson(next));
  return true;
}

// A replay's stored events, each at the frame whose time it was recorded with: a set changes
// the controls, a stop ends the run there, a speed paces a live replay as the original was.
// Pause, resume and step (and a speed in a batch replay) are recorded at their t and change
// nothing else: a run's frames are the same whether it stood still or not, and an event holds
// no wall time to stand still for. So the replay's events are the original's.
void ActiveRun::ApplySchedule() {
  const double t = simulation_->frame().t;
  while (!ended() && next_scheduled_ < schedule_.size() &&
         schedule_[next_scheduled_].t <= t + 1e-9 * std::max(1.0, std::abs(t))) {
    RunCommand command = schedule_[next_scheduled_++].command;
    if (command.kind == CommandKind::kSet) {
      // A batch replay takes the sets a live run took: not through Apply, which refuses them.
      CommandVerdict verdict;
      verdict.t = t;
      if (TrySet(command, verdict)) Event(command);
    } else if (command.kind == CommandKind::kStop ||
               (command.kind == CommandKind::kSpeed && live())) {
      Apply(command, /*scheduled=*/true);
    } else {
      Event(command);
    }
  }
}

void ActiveRun::ArmIdleTimer() {
  if (!live() || ended()) return;
  const std::uint64_t generation = ++idle_generation_;
  idle_timer_.cancel();
  if (!LiveViewers().empty()) return;  // watched: not idle
  idle_timer_.expires_at(last_activity_ + options_.live_idle_timeout);
  idle_timer_.async_wait(
      [self = shared_from_this(), generation](const boost::system::error_code& ec) {
        if (!ec) self->Guarded([&] { self->OnIdleCheck(generation); });
      });
}

void ActiveRun::OnIdleCheck(std::uint64_t generation) {
  if (generation != idle_generation_ || ended() || !LiveViewers().empty()) return;
  if (Clock::now() < last_activity_ + options_.live_idle_timeout) return ArmIdleTimer();
  const double seconds = std::chrono::duration<double>(options_.live_idle_timeout).count();
  Transition(
      RunStatus::kCancelled,
      "abandoned: no viewer and no command for " + FormatTime(seconds) + " s (--live-idle-timeout)",
      "abandoned");
}

void ActiveRun::StoreFrame() {
  const Frame& frame = simulation_->frame();
  if (pending_.empty()) pending_since_ = Clock::now();
  pending_.push_back(ToFrameRow(frame));
  previous_t_ = state_.t;
  state_.frames = frame.index + 1;
  state_.t = frame.t;
  // A live run's frames wait at most live_store_interval (ScheduleNext hands them over before
  // a pace wait that would keep them longer); a batch run's go in batches of batch_frames.
  if (pending_.size() >= options_.batch_frames ||
      (live() && Clock::now() - pending_since_ >= options_.live_store_interval)) {
    HandOver();
  }
}

void ActiveRun::HandOver() {
  if (pending_.empty()) return;
  state_.stored_frames = pending_.back().index + 1;
  state_.stored_t = pending_.back().t;
  writer_.AppendFrames(id_, std::move(pending_));
  pending_.clear();
}

void ActiveRun::PublishFrame(bool force) {
  const std::vector<std::shared_ptr<Viewer>> viewers = LiveViewers();
  if (viewers.empty() || !simulation_) return;
  const Frame& frame = simulation_->frame();
  if (frame.index == last_published_) return;
  const auto now = Clock::now();
  if (!force && !live() && now - last_publish_ < kBatchPublishInterval) return;
  last_publish_ = now;
  last_published_ = frame.index;
  // Once per format in use, shared by every viewer of that format.
  std::map<StreamFormat, Message> encoded;
  for (const auto& viewer : viewers) {
    Message& message = encoded[viewer->format()];
    if (!message) {
      message = std::make_shared<const std::string>(
          EncodeFrame(frame, id_, viewer->format(), constraint_names_));
    }
    viewer->DeliverFrame(message);
  }
}

void ActiveRun::Publish() {
  state_.status = status_.load();
  state_.viewers = static_cast<int>(LiveViewers().size());
  auto snapshot = std::make_shared<const RunSnapshot>(state_);
  std::lock_guard lock(snapshot_mutex_);
  snapshot_ = std::move(snapshot);
}

void ActiveRun::Event(const RunCommand& command) {
  ++events_;
  writer_.AddEvent(id_, simulation_->frame().t, CommandName(command.kind), command.params.dump());
}

// `failed` is a step from every status but an end, and a step to an end after the end is
// nothing (run_transitions.h): the exception path goes through the table like any other end.
void ActiveRun::Fail(std::string_view what) noexcept {
  Transition(RunStatus::kFailed, "the run failed: " + std::string(what));
}

void ActiveRun::Transition(RunStatus to, std::optional<std::string> error,
                           std::optional<std::string> reason) {
  const RunStatus from = status_.load();
  if (storage::IsFinished(from) && storage::IsFinished(to)) return;  // it has ended already
  if (!AllowedTransition(from, to)) {
    throw std::logic_error("run " + std::to_string(id_) + ": " +
                           std::string(storage::RunStatusName(from)) + " -> " +
                           std::string(storage::RunStatusName(to)) + " is not a transition");
  }
  if (!storage::IsFinished(to)) {
    const double t = simulation_ ? simulation_->frame().t : 0;
    status_.store(to);
    writer_.UpdateRunStatus(id_, to);
    log::RunStatus(id_, storage::RunStatusName(to), t);
    Broadcast(StatusMessage(to, t));
    Publish();
    return;
  }
  // The end: decided first (from here on the run counts as ending; only the strand writes the
  // status, so nothing comes between the look above and this store), then stored, then told.
  status_.store(to);
  if (!simulation_ && !error) error = "the run failed";
  ++pace_generation_;
  ++idle_generation_;
  boost::system::error_code ignored;
  pace_timer_.cancel(ignored);
  idle_timer_.cancel(ignored);
  std::optional<nlohmann::json> summary;
  if (simulation_) {
    try {
      HandOver();
      summary = SummaryJson(*simulation_, *Diagnostics());
      if (reason) (*summary)["reason"] = *reason;
      if (!error && !simulation_->failure().empty()) error = simulation_->failure();
    } catch (const std::exception& e) {
      // The end is told all the same, as a failure that says what could not be made of it.
      to = RunStatus::kFailed;
      error = (error ? *error + "; " : std::string()) +
              "the run's summary could not be made: " + e.what();
      summary.reset();
    }
  }
  StoreEnd(End{to, std::move(summary), std::move(error)});
}

// Each step is a completion handler of the writer on the strand: no worker waits on the disk.
void ActiveRun::StoreEnd(End end) noexcept {
  auto shared = std::make_shared<End>(std::move(end));
  // After the run's last frames: a fault of theirs (a full disk) makes the end a failure.
  AfterQueuedWrites([this, shared] {
    TakeFault(*shared);
    try {
      writer_.FinishRun(
          id_, shared->status,
          shared->summary ? std::optional(storage::StoredSummary(*shared->summary)) : std::nullopt,
          shared->error);
    } catch (const std::exception& e) {
      shared->status = RunStatus::kFailed;
      shared->error = std::string("storage: ") + e.what();
      return TellEnd(std::move(*shared));
    }
    // After the end: a reader that comes once the run is forgotten finds it stored, and an end
    // that found no room (stored as failed once it fits) is told as a failure now.
    AfterQueuedWrites([this, shared] {
      TakeFault(*shared);
      TellEnd(std::move(*shared));
    });
  });
}

void ActiveRun::TakeFault(End& end) const {
  if (auto fault = writer_.RunFault(id_); fault && end.status != RunStatus::kFailed) {
    end.status = RunStatus::kFailed;
    end.error = "storage: " + *fault;
  }
}

void ActiveRun::AfterQueuedWrites(std::function<void()> then) noexcept {
  try {
    writer_.AfterQueued(strand_, [self = shared_from_this(), then] { then(); });
  } catch (const std::exception&) {
    then();  // nothing more can be waited for: the end is told as it is
  }
}

void ActiveRun::TellEnd(End told) noexcept {
  const RunStatus status = told.status;
  std::optional<nlohmann::json>& summary = told.summary;
  const std::optional<std::string>& error = told.error;
  const double t = simulation_ ? simulation_->frame().t : 0;
  // Forgotten before anyone hears of the end: a client told `end` may start the next run at
  // once, and must find the live place free.
  on_finished_(*this, RunEnd{status, state_.frames, state_.t});
  try {
    PublishFrame(true);
  } catch (const std::exception&) {
    // The last frame is in the store; the viewers still get the end below.
  }
  status_.store(status);
  if (summary) (*summary)["status"] = storage::RunStatusName(status);
  nlohmann::json end = {{"type", "end"},
                        {"status", storage::RunStatusName(status)},
                        {"summary", summary ? std::move(*summary) : nlohmann::json(nullptr)}};
  if (error) end["error"] = *error;
  end_ = std::make_shared<const std::string>(
      end.dump(-1, ' ', false, nlohmann::json::error_handler_t::replace));
  log::RunStatus(id_, storage::RunStatusName(status), t);
  const Message status_message = StatusMessage(status, t);
  // A viewer that cannot take a message is dropped like one that left; the others still hear.
  const auto deliver = [](Viewer& viewer, const Message& message, bool last) noexcept {
    try {
      viewer.Deliver(message, last);
    } catch (const std::exception&) {
    }
  };
  for (const auto& viewer : LiveViewers()) {
    deliver(*viewer, status_message, false);
    deliver(*viewer, end_, true);
  }
  viewers_.clear();
  for (const auto& joined : joins_at_end_) AnswerFinishedJoin(joined);
  joins_at_end_.clear();
  for (auto& [command, on_verdict] : held_) {
    if (!on_verdict) continue;
    CommandVerdict verdict;
    verdict.refusal = Refusal{409, "run_finished",
                              "run " + std::to_string(id_) + " ended before the command", ""};
    try {
      on_verdict(verdict);
    } catch (const std::exception&) {
      // The sender is gone; the others are still told.
    }
  }
  held_.clear();
  Publish();
}

void ActiveRun::OnJoin(const std::shared_ptr<Viewer>& viewer,
                       const std::function<void(ViewerJoin)>& joined) {
  if (ended()) {
    // Between the decided end and the told one the end is being stored: the viewer hears it
    // with the others.
    if (!end_) return joins_at_end_.push_back(joined);
    return AnswerFinishedJoin(joined);
  }
  ViewerJoin join;
  viewers_.push_back(viewer);
  last_activity_ = Clock::now();
  ArmIdleTimer();
  if (simulation_) {
    // Every frame before the current one goes to the writer now; the current one is this
    // viewer's first live frame, so history and live meet with no gap and no overlap.
    HandOver();
    const Frame& frame = simulation_->frame();
    join.history_frames = frame.index;
    join.history_t = previous_t_;
    join.first_frame = std::make_shared<const std::string>(
        EncodeFrame(frame, id_, viewer->format(), constraint_names_));
  }
  Publish();
  join.snapshot = Snapshot();
  joined(std::move(join));
}

void ActiveRun::AnswerFinishedJoin(const std::function<void(ViewerJoin)>& joined) noexcept {
  ViewerJoin join;
  join.finished = true;
  join.end = end_;
  join.snapshot = Snapshot();
  try {
    joined(std::move(join));
  } catch (const std::exception&) {
  }
}

void ActiveRun::OnLeave(const Viewer* viewer) {
  std::erase_if(viewers_, [viewer](const std::weak_ptr<Viewer>& weak) {
    const auto locked = weak.lock();
    return !locked || locked.get() == viewer;
  });
  if (ended()) return;
  last_activity_ = Clock::now();
  ArmIdleTimer();
  Publish();
}

}  // namespace guk::runs
