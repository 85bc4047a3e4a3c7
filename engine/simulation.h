#pragma once

// A run, advanced one output frame at a time by its owner (the CLI or a server worker): the
// engine has no threads, so pausing is not calling Advance and a live `set` is SetControls
// between two calls.
//
// Time is counted in ticks (DESIGN §2 "Switching"): frame k is at k·dt_out, control instant c of
// frame interval k at k·dt_out + c·control_dt, each the double nearest the decimal where dt_out
// is a ratio of small integers (FrameClock). The region's on/off is decided at control
// instants and held until the next one; integration restarts where the flag or the controls
// change, and runs straight through otherwise.

#include <atomic>
#include <chrono>
#include <memory>
#include <optional>
#include <string>

#include "engine/closest_pair.h"
#include "engine/frame.h"
#include "engine/frame_clock.h"
#include "engine/integrator.h"
#include "engine/metrics.h"
#include "engine/model.h"
#include "engine/run_status.h"
#include "engine/scenario_config.h"
#include "engine/sim_warnings.h"
#include "engine/user_constraints.h"
#include "engine/workspace.h"

namespace guk {

// What SetControls did: applied from t, or refused with the field and the reason.
struct ControlsVerdict {
  bool applied = false;
  double t = 0;         // the instant the new controls act from (the current frame's time)
  std::string path;     // the refused field ("/region/outer"), empty when applied
  std::string message;  // why it was refused
};

// What may cut a frame short, checked inside it every few thousand control instants or
// integrator steps (a frame of 10¹⁵ control instants must still end when asked). The engine
// has no threads or timers of its own: the owner reads the clock and sets the flag.
struct AdvanceLimits {
  std::optional<std::chrono::steady_clock::time_point> deadline;  // out of budget after this
  const std::atomic<bool>* stop = nullptr;                        // stopped once it is true
};

enum class AdvanceResult {
  kFrame,        // the next frame was computed
  kNoFrame,      // done already, or failed or breached before the next frame
  kOutOfBudget,  // the deadline passed inside the frame: Advance again to go on from there
  kStopped,      // the stop flag was set inside the frame: Advance again to go on from there
};

class Simulation {
 public:
  // More accepted steps than this between two frames end the run as failed ("stalled").
  static constexpr long kMaxStepsPerFrame = 200000;

  explicit Simulation(const Scenario& scenario);

  const Scenario& scenario() const { return scenario_; }
  const Model& model() const { return model_; }
  const Controls& controls() const { return controls_; }
  const Frame& frame() const { return frame_; }  // the newest frame
  RunStatus status() const { return status_; }
  bool done() const { return status_ != RunStatus::kRunning; }
  long steps() const { return integrator_.steps(); }
  double wall_seconds() const { return wall_seconds_; }
  const SummaryAccumulator& metrics() const { return metrics_; }
  const std::string& failure() const { return failure_; }  // why the run failed or breached
  const std::optional<Breach>& breach() const { return breach_; }

  // Integrates to the next frame and computes it. False when no new frame came: the run was
  // done already, or failed or breached before reaching the next frame.
  bool Advance() { return Advance(AdvanceLimits{}) == AdvanceResult::kFrame; }
  // The same, cut short by the limits; a frame cut short is resumed exactly where it was, so
  // the frames computed do not depend on where the cuts fell.
  AdvanceResult Advance(const AdvanceLimits& limits);
  // True while a frame is begun and not finished (cut short by the limits).
  bool within_frame() const { return within_frame_; }

  // New controls from the current frame's time on: its instant is the next control instant.
  // Refused (nothing changes) when the new region is enforced and some robot is not strictly
  // inside its outer box where it is now: the region could not take over from there.
  ControlsVerdict SetControls(const Controls& controls);

  // Guards that fired so far (the tan-wrap guard of the region force).
  const SimWarnings& warnings() const { return warnings_; }
  // The region's on/off held from the newest control instant on (discrete state).
  bool region_active() const { return dynamics_.region_active; }
  // Constraints given as data (their activity, figures and conflicts); nullptr without any.
  const ConstraintSolver* constraints() const { return constraint_solver_.get(); }
  // Which topology entries (edges, then leader links) are active from the newest control
  // instant on; empty when the graph is fixed.
  const GraphActivity& graph_activity() const { return graph_activity_; }

 private:
  void ComputeFrame(long index, double t);
  bool HandleOutcome(StepOutcome outcome);
  // The one place a breach is recorded, from either way of finding one: a frame with a robot
  // not inside the outer box (ComputeFrame), or no step between frames that stays inside
  // (kLeftRegion). The first is kept; `ends_run` makes the run breached, "robot R " + `how`.
  // `constraint`: the name of the constraint given as data whose bound it is (empty: the box).
  void RecordBreach(double t, int robot, const std::string& how, bool ends_run,
                    const std::string& constraint = {});
  // The periodic event at a control instant t: samples the region's on/off (and the activity of
  // the constraints given as data) from the state there
  // and holds it until the next instant. True when it changed (integration restarts there).
  bool SampleRegionFlag(const State& x, double t);
  // The periodic event of a switching topology at control instant t: the entries active there
  // give the graph held until the next instant. True when it changed.
  bool SampleGraph(double t);
  void BeginFrame();
  // Integrates to t in chunks of steps, checking the limits between chunks; the chunks do not
  // change the steps taken. nullopt when t was reached, else why not (kNoFrame: failed).
  // `frame`: t is the next frame's instant, where ComputeFrame evaluates the dynamics.
  std::optional<AdvanceResult> IntegrateTo(double t, const AdvanceLimits& limits,
                                           bool frame = false);

  Scenario scenario_;
  Model model_;
  Controls controls_;
  std::unique_ptr<ConstraintSolver> constraint_solver_;  // nullptr: no `constraints`
  SimWarnings warnings_;
  Workspace ws_;
  Dynamics dynamics_;
  Integrator integrator_;
  SummaryAccumulator metrics_;
  FrameClock clock_;
  ClosestPairFinder closest_pair_;
  Frame frame_;
  State state_;                           // (q, q̇) at the newest frame
  GraphActivity graph_activity_;          // held from the newest control instant; switching only
  GraphActivity sampled_activity_;        // the activity just computed, compared with it
  ExpressionSet::Scratch graph_scratch_;  // for the topology's conditions
  long last_frame_ = 0;
  long controls_per_frame_ = 1;
  bool restart_pending_ = false;
  bool within_frame_ = false;  // a frame begun by Advance and cut short by its limits
  long next_control_ = 1;      // the control instant of the frame interval to reach next
  long frame_step_limit_ = 0;  // the integrator's step count at which this frame stalls
  RunStatus status_ = RunStatus::kRunning;
  std::string failure_;
  std::optional<Breach> breach_;
  double wall_seconds_ = 0;
};

}  // namespace guk
