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

#include <optional>
#include <string>

#include "engine/closest_pair.h"
#include "engine/frame.h"
#include "engine/frame_clock.h"
#include "engine/integrator.h"
#include "engine/metrics.h"
#include "engine/model.h"
#include "engine/scenario.h"
#include "engine/sim_warnings.h"
#include "engine/workspace.h"

namespace guk {

// What SetControls did: applied from t, or refused with the field and the reason.
struct ControlsVerdict {
  bool applied = false;
  double t = 0;         // the instant the new controls act from (the current frame's time)
  std::string path;     // the refused field ("/region/outer"), empty when applied
  std::string message;  // why it was refused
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
  bool Advance();

  // New controls from the current frame's time on: its instant is the next control instant.
  // Refused (nothing changes) when the new region is enforced and some robot is not strictly
  // inside its outer box where it is now: the region could not take over from there.
  ControlsVerdict SetControls(const Controls& controls);

  // Guards that fired so far (the tan-wrap guard of the region force).
  const SimWarnings& warnings() const { return warnings_; }
  // The region's on/off held from the newest control instant on (discrete state).
  bool region_active() const { return dynamics_.region_active; }

 private:
  void ComputeFrame(long index, double t);
  bool HandleOutcome(StepOutcome outcome);
  // The periodic event at a control instant: samples the region's on/off from the state there
  // and holds it until the next instant. True when it changed (integration restarts there).
  bool SampleRegionFlag(const State& x);

  Scenario scenario_;
  Model model_;
  Controls controls_;
  SimWarnings warnings_;
  Workspace ws_;
  Dynamics dynamics_;
  Integrator integrator_;
  SummaryAccumulator metrics_;
  FrameClock clock_;
  ClosestPairFinder closest_pair_;
  Frame frame_;
  State state_;  // (q, q̇) at the newest frame
  long last_frame_ = 0;
  long controls_per_frame_ = 1;
  bool restart_pending_ = false;
  RunStatus status_ = RunStatus::kRunning;
  std::string failure_;
  std::optional<Breach> breach_;
  double wall_seconds_ = 0;
};

}  // namespace guk
