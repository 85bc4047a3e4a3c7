// ActiveRun, the side other threads call: each call either reads the published snapshot or
// posts its work onto the run's strand. The strand's side is in run_worker.cc.

#include "server/runs/active_run.h"

#include <boost/asio/post.hpp>

#include "engine/diagnostics.h"
#include "engine/scenario/diagnostics_json.h"
#include "server/runs/frame_codec.h"
#include "server/runs/run_transitions.h"

namespace guk::runs {

namespace net = boost::asio;
using storage::RunStatus;

namespace {

std::vector<std::string> ConstraintNames(const Scenario& scenario) {
  std::vector<std::string> names;
  for (const ConstraintConfig& c : scenario.constraints) names.push_back(c.name);
  return names;
}

}  // namespace

Message StatusMessage(RunStatus status, double t) {
  std::string out = R"({"type":"status","status":")";
  out += storage::RunStatusName(status);
  out += R"(","t":)";
  AppendJsonNumber(out, t);
  out += '}';
  return std::make_shared<const std::string>(std::move(out));
}

ActiveRun::ActiveRun(std::int64_t id, storage::RunMode mode, Scenario scenario,
                     nlohmann::json document, double speed, std::vector<ScheduledCommand> schedule,
                     storage::StoreWriter& writer, Executor executor, const RunOptions& options,
                     std::function<void(ActiveRun&, const RunEnd&)> on_finished)
    : id_(id),
      mode_(mode),
      scenario_(std::move(scenario)),
      constraint_names_(ConstraintNames(scenario_)),
      document_(std::move(document)),
      schedule_(std::move(schedule)),
      writer_(writer),
      options_(options),
      on_finished_(std::move(on_finished)),
      strand_(net::make_strand(executor)),
      pace_timer_(strand_),
      idle_timer_(strand_) {
  state_.speed = speed;
  state_.controls =
      std::make_shared<const nlohmann::json>(ControlsJson(InitialControls(scenario_)));
  snapshot_ = std::make_shared<const RunSnapshot>(state_);
  last_activity_ = Clock::now();
}

ActiveRun::~ActiveRun() = default;

std::shared_ptr<const RunSnapshot> ActiveRun::Snapshot() const {
  std::lock_guard lock(snapshot_mutex_);
  return snapshot_;
}

std::optional<Refusal> ActiveRun::Submit(RunCommand command, VerdictHandler on_verdict) {
  if (ended()) {
    // Its end is decided but may not be published yet: the snapshot's status is then the one
    // before the end, which the run no longer has.
    const auto snapshot = Snapshot();
    const std::string state = snapshot->finished()
                                  ? "is " + std::string(storage::RunStatusName(snapshot->status))
                                  : "is ending";
    return Refusal{409, "run_finished",
                   "run " + std::to_string(id_) + " " + state + "; it takes no more commands", ""};
  }
  // A client flooding commands faster than the run applies them is refused, not queued:
  // each waiting command holds memory until the strand gets to it. The first
  // stop is taken whatever waits before it, so that such a run can still be cancelled.
  const bool first_stop = command.kind == CommandKind::kStop && !stop_.load();
  if (pending_commands_.fetch_add(1) >= options_.max_pending_commands && !first_stop) {
    pending_commands_.fetch_sub(1);
    return Refusal{429, "too_many_commands",
                   "run " + std::to_string(id_) + " has " +
                       std::to_string(options_.max_pending_commands) +
                       " commands waiting to be applied; send the next one after those",
                   ""};
  }
  // A stop must end a frame that takes long: the engine looks at this flag inside it.
  if (command.kind == CommandKind::kStop) stop_.store(true);
  net::post(strand_, [self = shared_from_this(), command = std::move(command),
                      on_verdict = std::move(on_verdict)]() mutable {
    self->pending_commands_.fetch_sub(1);
    // The sender hears of its command however the strand's work on it ends.
    auto answered = std::make_shared<bool>(false);
    const VerdictHandler answer = [answered, on_verdict](const CommandVerdict& verdict) {
      *answered = true;
      if (on_verdict) on_verdict(verdict);
    };
    self->Guarded([&] { self->OnCommand(std::move(command), answer); });
    if (!*answered && self->ended()) {
      CommandVerdict verdict;
      verdict.refusal =
          Refusal{409, "run_finished",
                  "run " + std::to_string(self->id_) + " ended before the command", ""};
      answer(verdict);
    }
  });
  return std::nullopt;
}

void ActiveRun::Join(const std::shared_ptr<Viewer>& viewer,
                     std::function<void(ViewerJoin)> joined) {
  net::post(strand_, [self = shared_from_this(), viewer, joined = std::move(joined)] {
    // The viewer starts from the end when joining ended the run.
    bool told = false;
    self->Guarded([&] {
      self->OnJoin(viewer, [&](ViewerJoin join) {
        told = true;
        joined(std::move(join));
      });
    });
    if (told) return;
    ViewerJoin join;
    join.finished = true;
    join.end = self->end_;
    join.snapshot = self->Snapshot();
    joined(std::move(join));
  });
}

void ActiveRun::Leave(const Viewer* viewer) {
  net::post(strand_,
            [self = shared_from_this(), viewer] { self->Guarded([&] { self->OnLeave(viewer); }); });
}

std::shared_ptr<const guk::Diagnostics> ActiveRun::Diagnostics() {
  std::lock_guard lock(diagnostics_mutex_);
  if (!diagnostics_) diagnostics_ = std::make_shared<const guk::Diagnostics>(Diagnose(scenario_));
  return diagnostics_;
}

void ActiveRun::Start() {
  started_.store(true);
  net::post(strand_, [self = shared_from_this()] { self->Guarded([&] { self->OnStart(); }); });
}

void ActiveRun::CancelQueued() {
  net::post(strand_, [self = shared_from_this()] {
    self->Guarded([&] { self->Transition(RunStatus::kCancelled, "cancelled before it started"); });
  });
}

void ActiveRun::Interrupt() {
  stop_.store(true);
  net::post(strand_, [self = shared_from_this()] {
    self->Guarded([&] {
      self->Transition(RunStatus::kInterrupted, self->simulation_
                                                    ? "the server stopped during the run"
                                                    : "the server stopped before the run started");
    });
  });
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
  for (const auto& viewer : LiveViewers()) viewer->Deliver(message, false);
}

}  // namespace guk::runs
