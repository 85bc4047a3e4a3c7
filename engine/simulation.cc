#include "engine/simulation.h"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <initializer_list>

#include "engine/constraint_stack.h"
#include "engine/plant.h"
#include "engine/region_geometry.h"
#include "engine/value_format.h"

namespace guk {

namespace {

State InitialState(const Scenario& scenario) {
  const int dof = 3 * scenario.nodes();
  State x(2 * dof, 0.0);
  for (int i = 0; i < scenario.nodes(); ++i) {
    const RobotInitial& r = scenario.robots[i];
    x[3 * i + 0] = r.x;
    x[3 * i + 1] = r.y;
    x[3 * i + 2] = r.theta;
    x[dof + 3 * i + 0] = r.vx;
    x[dof + 3 * i + 1] = r.vy;
    x[dof + 3 * i + 2] = r.omega;
  }
  return x;
}

// Why the state turned NaN or Inf when a reference expression is not finite at one of the times
// (the step's start and the end it tried): ": the d/dt of /formation/let/R (used by
// /formation/h/1/0) is inf at t = 0", or "" when every reference is finite there.
std::string NonFiniteReference(const References& references, References::Scratch& scratch,
                               std::initializer_list<double> times) {
  static constexpr const char* kParts[] = {"value", "d/dt", "d²/dt²"};
  for (const double t : times) {
    const auto found = references.FirstNonFiniteAt(t, scratch);
    if (!found) continue;
    const char* value = std::isnan(found->value) ? "NaN" : found->value > 0 ? "inf" : "-inf";
    std::string where = found->path;
    if (!found->used_by.empty()) where += " (used by " + found->used_by + ")";
    return std::string(": the ") + kParts[found->derivative] + " of " + where + " is " + value +
           " at t = " + FormatTime(t);
  }
  return "";
}

}  // namespace

Simulation::Simulation(const Scenario& scenario)
    : scenario_(scenario),
      model_(BuildModel(scenario_)),
      controls_(InitialControls(scenario_)),
      ws_(model_),
      dynamics_{&model_, &controls_, &ws_, false, &warnings_},
      integrator_(scenario_.sim.rtol, scenario_.sim.atol),
      metrics_(model_, controls_),
      clock_(scenario_.sim),
      state_(InitialState(scenario_)) {
  const auto start = std::chrono::steady_clock::now();
  if (!scenario_.constraints.empty()) {
    constraint_solver_ = std::make_unique<ConstraintSolver>(scenario_, model_);
    dynamics_.constraints = constraint_solver_.get();
  }
  frame_.robots.resize(model_.nodes);
  last_frame_ = scenario_.frame_count() - 1;
  controls_per_frame_ = scenario_.controls_per_frame();
  SampleRegionFlag(state_, 0.0);
  DrawHeldNoise(model_, ws_.plant);
  SampleSensing(model_, ws_.sensing, state_.data());
  integrator_.Restart(dynamics_, 0.0, state_);
  ComputeFrame(0, 0.0);
  if (status_ == RunStatus::kRunning && last_frame_ == 0) status_ = RunStatus::kCompleted;
  wall_seconds_ += std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
}

ControlsVerdict Simulation::SetControls(const Controls& controls) {
  ControlsVerdict verdict;
  verdict.t = frame_.t;
  if (controls.region) {
    if (auto misfit = RegionMisfit(*controls.region, state_.data(), model_.nodes)) {
      verdict.path = "/region/outer";
      verdict.message = *misfit;
      return verdict;
    }
  }
  controls_ = controls;
  restart_pending_ = true;
  verdict.applied = true;
  return verdict;
}

bool Simulation::SampleRegionFlag(const State& x, double t) {
  const bool active = RegionActive(model_, controls_, x.data());
  bool changed = active != dynamics_.region_active;
  dynamics_.region_active = active;
  changed = SampleGraph(t) || changed;
  if (constraint_solver_) {
    changed =
        constraint_solver_->SampleActivity(model_, t, x.data(), x.data() + model_.dof) || changed;
  }
  return changed;
}

bool Simulation::SampleGraph(double t) {
  if (!model_.switching) return false;
  CalcGraphActivity(*model_.switching, t, graph_scratch_, sampled_activity_);
  if (sampled_activity_ == graph_activity_) return false;
  graph_activity_.swap(sampled_activity_);
  model_.graph = ActiveGraph(*model_.switching, graph_activity_);
  return true;
}

bool Simulation::HandleOutcome(StepOutcome outcome) {
  switch (outcome) {
    case StepOutcome::kAccepted:
      return true;
    case StepOutcome::kLeftRegion: {
      const double t = integrator_.t_new();
      const int wrapped = constraint_solver_ ? constraint_solver_->last_wrap_constraint() : -1;
      const std::string name = wrapped >= 0
                                   ? constraint_solver_->constraints().constraints()[wrapped].name
                                   : std::string();
      const std::string bound = wrapped >= 0 ? "the outer bound of constraint '" + name + "'"
                                             : std::string("the outer box");
      RecordBreach(t, warnings_[WarningKind::kTanWrap].last_robot,
                   "leaves " + bound + " at t = " + FormatTime(t) +
                       ": no step of at least 1e-12 s stays inside",
                   true, name);
      return false;
    }
    case StepOutcome::kNonFinite:
      status_ = RunStatus::kFailed;
      failure_ = "the state became NaN or Inf after t = " + FormatTime(integrator_.t_new()) +
                 NonFiniteReference(model_.references, ws_.reference_scratch,
                                    {integrator_.t_new(), integrator_.t_tried()});
      return false;
    case StepOutcome::kStepUnderflow:
      status_ = RunStatus::kFailed;
      failure_ = "step size underflow at t = " + FormatTime(integrator_.t_new());
      return false;
    case StepOutcome::kStalled:
      status_ = RunStatus::kFailed;
      failure_ = "the integration stalled at t = " + FormatTime(integrator_.t_new()) + ": " +
                 std::to_string(kMaxStepsPerFrame) +
                 " steps within one frame interval (the dynamics are too stiff here)";
      return false;
  }
  return false;
}

namespace {

// How often the limits are looked at: rare enough to cost nothing, often enough that a check
// comes within a millisecond or so at any size the limits allow.
constexpr long kCheckEveryControls = 1024;
constexpr long kCheckEverySteps = 256;

std::optional<AdvanceResult> Interruption(const AdvanceLimits& limits) {
  if (limits.stop != nullptr && limits.stop->load(std::memory_order_relaxed)) {
    return AdvanceResult::kStopped;
  }
  if (limits.deadline && std::chrono::steady_clock::now() >= *limits.deadline) {
    return AdvanceResult::kOutOfBudget;
  }
  return std::nullopt;
}

}  // namespace

void Simulation::BeginFrame() {
  const double t_k = clock_.FrameTime(frame_.index);
  // Frame k's instant is a control instant, sampled when the frame was computed; new controls
  // act from here, so it is sampled again with them.
  if (restart_pending_) {
    SampleRegionFlag(state_, t_k);
    frame_.region_active = dynamics_.region_active;
    integrator_.Restart(dynamics_, t_k, state_);
    restart_pending_ = false;
  }
  // A stiff corner (a robot pressed against the barrier it cannot move away from, as with
  // `wheels`) would otherwise crawl on forever at the explicit method's stability limit.
  frame_step_limit_ = integrator_.steps() + kMaxStepsPerFrame;
  next_control_ = 1;
  within_frame_ = true;
}

std::optional<AdvanceResult> Simulation::IntegrateTo(double t, const AdvanceLimits& limits,
                                                     bool frame) {
  for (;;) {
    const long chunk_limit = std::min(frame_step_limit_, integrator_.steps() + kCheckEverySteps);
    const StepOutcome outcome = integrator_.AdvanceTo(dynamics_, t, chunk_limit, frame);
    if (outcome == StepOutcome::kAccepted) return std::nullopt;
    if (outcome != StepOutcome::kStalled || integrator_.steps() >= frame_step_limit_) {
      HandleOutcome(outcome);
      return AdvanceResult::kNoFrame;
    }
    if (auto cut = Interruption(limits)) return cut;
  }
}

AdvanceResult Simulation::Advance(const AdvanceLimits& limits) {
  if (done()) return AdvanceResult::kNoFrame;
  const auto start = std::chrono::steady_clock::now();
  const auto account = [this, start](AdvanceResult result) {
    wall_seconds_ +=
        std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
    if (result == AdvanceResult::kFrame || result == AdvanceResult::kNoFrame) {
      within_frame_ = false;
    }
    return result;
  };
  if (!within_frame_) BeginFrame();
  const long k = frame_.index;

  State& x = state_;
  if (controls_.region_enforced() || constraint_solver_ || HoldsNoise(model_) || model_.sensing ||
      model_.switching) {
    // Counted from this call, so that every call makes progress before it looks at the limits.
    long since_check = 0;
    for (; next_control_ < controls_per_frame_; ++next_control_) {
      if (++since_check % kCheckEveryControls == 0) {
        if (auto cut = Interruption(limits)) return account(*cut);
      }
      const double t_c = clock_.ControlTime(k, next_control_);
      if (auto cut = IntegrateTo(t_c, limits)) {
        if (*cut == AdvanceResult::kNoFrame) break;
        return account(*cut);
      }
      integrator_.StateAt(t_c, x);
      const bool flag_changed = SampleRegionFlag(x, t_c);
      const bool noise = DrawHeldNoise(model_, ws_.plant);
      const bool sensed = SampleSensing(model_, ws_.sensing, x.data());
      if (noise || sensed || flag_changed) integrator_.Restart(dynamics_, t_c, x);
    }
  }
  if (done()) return account(AdvanceResult::kNoFrame);
  const double t_next = clock_.FrameTime(k + 1);
  if (auto cut = IntegrateTo(t_next, limits, true)) return account(*cut);
  integrator_.StateAt(t_next, x);
  const bool flag_changed = SampleRegionFlag(x, t_next);
  const bool noise = DrawHeldNoise(model_, ws_.plant);
  const bool sensed = SampleSensing(model_, ws_.sensing, x.data());
  if (noise || sensed || flag_changed) integrator_.Restart(dynamics_, t_next, x);
  ComputeFrame(k + 1, t_next);
  if (status_ == RunStatus::kRunning && k + 1 == last_frame_) status_ = RunStatus::kCompleted;
  return account(AdvanceResult::kFrame);
}

void Simulation::ComputeFrame(long index, double t) {
  const int dof = model_.dof;
  const double* q = state_.data();
  const double* q_dot = state_.data() + dof;
  frame_.index = index;
  frame_.t = t;
  frame_.region_active = dynamics_.region_active;  // sampled at this instant by the caller
  if (constraint_solver_) {
    constraint_solver_->CalcAcceleration(model_, controls_, frame_.region_active, t, q, q_dot, ws_,
                                         nullptr, nullptr);
  } else {
    CalcAcceleration(model_, controls_, frame_.region_active, t, q, q_dot, ws_);
  }
  for (int i = 0; i < model_.nodes; ++i) {
    RobotSample& r = frame_.robots[i];
    r.x = q[3 * i];
    r.y = q[3 * i + 1];
    r.theta = q[3 * i + 2];
    r.vx = q_dot[3 * i];
    r.vy = q_dot[3 * i + 1];
    r.omega = q_dot[3 * i + 2];
  }
  CalcFormationError(model_, q, ws_, frame_);
  CalcTorques(model_, q, ws_, frame_);
  if (constraint_solver_) constraint_solver_->RecordFrame(model_, t, q, q_dot, frame_);
  if (metrics_.saturation) CopyAppliedTorques(ws_.plant, frame_);
  const ClosestPair closest = closest_pair_.Find(q, model_.nodes);
  frame_.min_robot_distance = closest.distance;
  frame_.closest_first = closest.first;
  frame_.closest_second = closest.second;
  metrics_.Add(frame_, controls_);

  for (double v : state_) {
    if (!std::isfinite(v)) {
      status_ = RunStatus::kFailed;
      failure_ = "the state became NaN or Inf at t = " + FormatTime(t) +
                 NonFiniteReference(model_.references, ws_.reference_scratch, {t});
      return;
    }
  }
  // A frame's breach: the first frame with a robot not inside the outer box. (The tan-wrap guard
  // refuses steps between frames; HandleOutcome reports when none is left.)
  const int outside = controls_.region && !breach_
                          ? FirstRobotOutsideOuterBox(controls_.region->outer, q, model_.nodes)
                          : -1;
  if (outside >= 0) {
    RecordBreach(t, outside, "is outside the outer box at t = " + FormatTime(t),
                 controls_.region_enforced());
  }
  if (constraint_solver_ && !breach_) {
    if (const auto found = constraint_solver_->FindBreach(model_, t, q, q_dot)) {
      const std::string& name =
          constraint_solver_->constraints().constraints()[found->constraint].name;
      RecordBreach(
          t, found->robot,
          "is outside the outer bound of constraint '" + name + "' at t = " + FormatTime(t), true,
          name);
    }
  }
}

void Simulation::RecordBreach(double t, int robot, const std::string& how, bool ends_run,
                              const std::string& constraint) {
  if (!breach_) breach_ = Breach{t, robot, constraint};
  if (!ends_run) return;
  status_ = RunStatus::kBreached;
  failure_ = "robot " + std::to_string(robot) + " " + how;
}

}  // namespace guk
