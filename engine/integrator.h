#pragma once

// Adaptive Dormand–Prince 5(4) (Boost.Odeint) with dense output and a per-robot planar error
// measure (engine/planar_error_checker.h), driven step by step so that a step can be refused
// after the fact: while the region acts, a step one of whose stages lands outside the outer box
// is retried smaller (tan(·) would have wrapped, DESIGN §2 "Numerics"). The right-hand side
// records such a stage as a kTanWrap warning; a step during which the count rose is refused
// whatever its error estimate said. A step whose stages reach other pieces of the references
// (engine/switching_time.h) is retried to end at the switching time, and the next one starts
// from the derivative on the new pieces.

#include <memory>
#include <optional>
#include <utility>
#include <vector>

#include "engine/dynamics.h"
#include "engine/switching_time.h"

namespace guk {

enum class StepOutcome {
  kAccepted,
  kLeftRegion,  // no step of at least kMinStep stays inside the outer box: longer ones left it
                // and shorter ones shrink below the smallest step (the last kTanWrap warning
                // names the robot)
  kNonFinite,   // NaN or Inf in the state
  kStepUnderflow,
  kStalled,  // the step budget ran out before t was reached
};

class Integrator {
 public:
  Integrator(double rtol, double atol);
  ~Integrator();

  // Starts afresh at (t, x): the right-hand side may have changed at t.
  void Restart(Dynamics& dynamics, double t, const State& x);

  // Takes one accepted step from t_new(); the dense output then covers [t_old(), t_new()].
  // `then_at`: a time the caller evaluates the dynamics at after the step (a frame's), announced
  // with the stage times when the step reaches it (Dynamics::ExpectStep).
  StepOutcome Step(Dynamics& dynamics, std::optional<double> then_at = std::nullopt);

  // Integrates until t_new() ≥ t (no-op when already there).
  // Stops with kStalled once steps() reaches step_limit. `evaluated_at_t`: the caller evaluates
  // the dynamics at t afterwards (a frame), so the step that reaches t announces it.
  StepOutcome AdvanceTo(Dynamics& dynamics, double t, long step_limit, bool evaluated_at_t = false);

  // The state at t ∈ [t_old(), t_new()] from the dense output.
  void StateAt(double t, State& out) const;

  double t_old() const { return t_old_; }
  double t_new() const { return t_new_; }
  // The end of the last step tried from t_new() (its last stage's time).
  double t_tried() const { return t_new_ + dt_; }
  long steps() const { return steps_; }

  static constexpr double kMinStep = 1e-12;

 private:
  // The step just accepted ended at a switching time of the references: the next one starts
  // from the derivative on the new pieces.
  void LeaveSwitchingTime(Dynamics& dynamics);
  // With a torque limit: the commanded wheel modes at (t, x), the true clamp's.
  void SampleWheelModes(Dynamics& dynamics, double t, const State& x,
                        std::vector<WheelMode>& modes);
  // After a trial step to t1 one of whose stages left the held wheel modes: the last time
  // still on them (from the trial's dense output) and the modes just after, or nothing when
  // the dense output stays on them.
  std::optional<std::pair<double, std::vector<WheelMode>>> FindWheelSwitch(Dynamics& dynamics,
                                                                           double t1);

  struct Stepper;
  std::unique_ptr<Stepper> stepper_;
  SwitchingTimeFinder switching_;  // the references' pieces at t_new_ (after a switch: just after)
  bool at_switching_time_ = false;
  State x_old_, x_new_, dxdt_old_, dxdt_new_, x_try_, dxdt_try_;
  State x_probe_;                         // a state of the dense output, probed for modes
  std::vector<WheelMode> probe_modes_;    // its wheel modes
  std::vector<WheelMode> pending_modes_;  // the modes after the step's end (a wheel switch)
  double t_old_ = 0, t_new_ = 0;
  double dt_ = 1e-3;
  long steps_ = 0;
};

}  // namespace guk
