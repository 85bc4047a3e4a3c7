#include "engine/integrator.h"

#include <algorithm>
#include <bit>
#include <cmath>
#include <cstdint>

#include <boost/numeric/odeint.hpp>

#include "engine/constraint_stack.h"
#include "engine/planar_error_checker.h"
#include "engine/region_geometry.h"
#include "engine/user_constraints.h"

namespace guk {

namespace odeint = boost::numeric::odeint;

void Dynamics::operator()(const State& x, State& dxdt, double t) const {
  const int dof = model->dof;
  if (region_active && warnings != nullptr && controls->region) {
    const int robot = FirstRobotOutsideOuterBox(controls->region->outer, x.data(), model->nodes);
    if (robot >= 0) warnings->Record(WarningKind::kTanWrap, t, robot);
  }
  const WheelMode* held = ws->plant.held.empty() ? nullptr : ws->plant.held.data();
  if (constraints != nullptr) {
    constraints->CalcAcceleration(*model, *controls, region_active, t, x.data(), x.data() + dof,
                                  *ws, dxdt.data() + dof, warnings, held);
  } else {
    CalcAcceleration(*model, *controls, region_active, t, x.data(), x.data() + dof, *ws,
                     dxdt.data() + dof, held);
  }
  std::copy(x.begin() + dof, x.end(), dxdt.begin());  // d/dt q = q̇
}

void Dynamics::ExpectStep(double t, double dt, std::optional<double> then_at) const {
  // runge_kutta_dopri5::do_step_impl's stage times, formed as it forms them (t + dt·a_i with
  // a_i = 1/5, 3/10, 4/5, 8/9, then t + dt for the last stage and the next step's first).
  const double end = t + dt;
  double times[] = {t + dt * (1.0 / 5.0),
                    t + dt * (3.0 / 10.0),
                    t + dt * (4.0 / 5.0),
                    t + dt * (8.0 / 9.0),
                    end,
                    0.0};
  const bool reached = then_at && *then_at > t && *then_at < end;
  if (reached) times[5] = *then_at;
  model->references.Expect(times, reached ? 6 : 5, ws->reference_scratch);
}

struct Integrator::Stepper {
  using ErrorStepper = odeint::runge_kutta_dopri5<State>;
  using Controlled = odeint::controlled_runge_kutta<ErrorStepper, PlanarErrorChecker,
                                                    odeint::default_step_adjuster<double, double>>;
  Controlled controlled;
};

Integrator::Integrator(double rtol, double atol)
    : stepper_(
          std::make_unique<Stepper>(Stepper{Stepper::Controlled(PlanarErrorChecker(atol, rtol))})) {
}

Integrator::~Integrator() = default;

void Integrator::Restart(Dynamics& dynamics, double t, const State& x) {
  if (!dynamics.ws->plant.held.empty()) {
    SampleWheelModes(dynamics, t, x, dynamics.ws->plant.held);
  }
  x_new_ = x;
  dxdt_new_.resize(x.size());
  x_try_.resize(x.size());
  dxdt_try_.resize(x.size());
  dynamics(x_new_, dxdt_new_, t);
  x_old_ = x_new_;
  dxdt_old_ = dxdt_new_;
  t_old_ = t_new_ = t;
  switching_.Reset(dynamics, t);
  at_switching_time_ = false;
}

void Integrator::SampleWheelModes(Dynamics& dynamics, double t, const State& x,
                                  std::vector<WheelMode>& modes) {
  const Model& model = *dynamics.model;
  if (dynamics.constraints != nullptr) {
    dynamics.constraints->CalcAcceleration(model, *dynamics.controls, dynamics.region_active, t,
                                           x.data(), x.data() + model.dof, *dynamics.ws, nullptr,
                                           nullptr);
  } else {
    CalcAcceleration(model, *dynamics.controls, dynamics.region_active, t, x.data(),
                     x.data() + model.dof, *dynamics.ws);
  }
  modes = dynamics.ws->plant.modes;
}

std::optional<std::pair<double, std::vector<WheelMode>>> Integrator::FindWheelSwitch(
    Dynamics& dynamics, double t1) {
  const std::vector<WheelMode> held = dynamics.ws->plant.held;
  State& x = x_probe_;
  x.resize(x_new_.size());
  // The trial's dense output between t_new_ and t1; the first of its stage times whose state
  // has other modes is the far end of the bisection.
  const double dt = t1 - t_new_;
  const double fractions[] = {1.0 / 5.0, 3.0 / 10.0, 4.0 / 5.0, 8.0 / 9.0, 1.0};
  double on = t_new_;
  std::optional<double> off;
  std::vector<WheelMode> off_modes;
  for (const double fraction : fractions) {
    const double t = fraction == 1.0 ? t1 : t_new_ + dt * fraction;
    stepper_->controlled.stepper().calc_state(t, x, x_new_, dxdt_new_, t_new_, x_try_, dxdt_try_,
                                              t1);
    SampleWheelModes(dynamics, t, x, probe_modes_);
    if (probe_modes_ != held) {
      off = t;
      off_modes = probe_modes_;
      break;
    }
    on = t;
  }
  if (!off) return std::nullopt;
  // Bisection down to two neighbouring doubles.
  for (;;) {
    const double mid = on + 0.5 * (*off - on);
    if (!(mid > on && mid < *off)) break;
    stepper_->controlled.stepper().calc_state(mid, x, x_new_, dxdt_new_, t_new_, x_try_, dxdt_try_,
                                              t1);
    SampleWheelModes(dynamics, mid, x, probe_modes_);
    if (probe_modes_ == held) {
      on = mid;
    } else {
      off = mid;
      off_modes = probe_modes_;
    }
  }
  return std::make_pair(on, off_modes);
}

void Integrator::LeaveSwitchingTime(Dynamics& dynamics) {
  // q̇ is continuous there; q̈ is taken on the new pieces, at the next double (whose distance
  // from the switching time is far below any step).
  const double after = std::nextafter(t_new_, INFINITY);
  dynamics(x_new_, dxdt_new_, after);
  switching_.Reset(dynamics, after);
  at_switching_time_ = false;
}

namespace {

bool AllFinite(const State& x) {
  // An exponent of all ones is Inf or NaN: the test or-ed over the vector, with no branch per
  // element.
  constexpr std::uint64_t kExponent = 0x7ff0000000000000;
  std::uint64_t any = 0;
  for (double v : x) any |= (std::bit_cast<std::uint64_t>(v) & kExponent) == kExponent;
  return any == 0;
}

}  // namespace

StepOutcome Integrator::Step(Dynamics& dynamics, std::optional<double> then_at) {
  if (at_switching_time_) LeaveSwitchingTime(dynamics);
  std::optional<double> switching_time;  // the end this step was shortened to
  double resume_dt = 0.0;                // the step size proposed before it was
  PlantWorkspace& plant = dynamics.ws->plant;
  const bool limited = !plant.held.empty();
  // The end this step was shortened to for a wheel mode change (wheel_switched: one is set).
  bool wheel_switched = false;
  double wheel_switch = 0.0;
  int switches_here = 0;  // wheel mode changes at t_new_ within this call
  for (;;) {
    plant.left_held = false;
    const long wraps = dynamics.warnings ? dynamics.warnings->count(WarningKind::kTanWrap) : 0;
    double t = t_new_;
    const double tried_end = t_new_ + dt_;  // the last stage's time, as the stepper forms it
    dynamics.ExpectStep(t, dt_, then_at);
    const odeint::controlled_step_result result =
        stepper_->controlled.try_step(dynamics, x_new_, dxdt_new_, t, x_try_, dxdt_try_, dt_);
    if (dynamics.warnings && dynamics.warnings->count(WarningKind::kTanWrap) > wraps) {
      // A stage left the outer box: refuse the step whatever its error estimate said.
      const double tried = result == odeint::success ? t - t_new_ : 2.0 * dt_;
      dt_ = 0.25 * tried;
      if (dt_ < kMinStep) return StepOutcome::kLeftRegion;
      continue;
    }
    if (const std::optional<double> found = switching_.Find(dynamics, tried_end)) {
      // A stage reached other pieces of the references: end the step where they change,
      // whatever the error estimate said (it cannot see the jump).
      if (*found == t_new_) {
        // The step begins on a switching time (a restart there). Leaving it moves the finder's
        // time past t_new_, so that this happens once.
        LeaveSwitchingTime(dynamics);
        continue;
      }
      if (!switching_time) resume_dt = dt_;
      switching_time = found;
      dt_ = *found - t_new_;
      while (t_new_ + dt_ > *found) dt_ = std::nextafter(dt_, 0.0);  // never past it
      continue;
    }
    if (limited && result == odeint::success && plant.left_held) {
      // A stage saw a commanded torque on another side of the limit than the held modes:
      // end the step where the first wheel changes mode, as at the references' switching times.
      if (const auto found = FindWheelSwitch(dynamics, t)) {
        if (found->first == t_new_) {
          // The modes change at the start: take the new ones from here (a bounded number of
          // times, so that a torque grazing the limit cannot hold the step forever).
          if (++switches_here <= 4) {
            plant.held = found->second;
            dynamics(x_new_, dxdt_new_, t_new_);
            wheel_switched = false;
            continue;
          }
        } else if (!wheel_switched || found->first < wheel_switch) {
          if (!switching_time && !wheel_switched) resume_dt = dt_;
          wheel_switched = true;
          wheel_switch = found->first;
          pending_modes_ = found->second;
          dt_ = found->first - t_new_;
          while (t_new_ + dt_ > found->first) dt_ = std::nextafter(dt_, 0.0);
          continue;
        }
      }
    }
    if (result != odeint::success) {
      if (!(dt_ >= kMinStep * 1e-3)) {
        // A stage ahead of t_new_ left the outer box, and the steps short of it shrink below
        // any step (the region force diverges at the wall): no step of at least kMinStep
        // stays inside, as when the wrap guard itself shrinks the step that far.
        if (dynamics.warnings && dynamics.warnings->count(WarningKind::kTanWrap) > 0 &&
            (*dynamics.warnings)[WarningKind::kTanWrap].last_t >= t_new_) {
          return StepOutcome::kLeftRegion;
        }
        // A last trial that is not finite means the dynamics themselves turn NaN or Inf
        // ahead: shrinking the step only walked up to where they do.
        const bool finite_trial = AllFinite(x_try_) && AllFinite(dxdt_try_);
        return finite_trial ? StepOutcome::kStepUnderflow : StepOutcome::kNonFinite;
      }
      continue;
    }
    if (!AllFinite(x_try_) || !AllFinite(dxdt_try_)) return StepOutcome::kNonFinite;
    x_old_.swap(x_new_);
    dxdt_old_.swap(dxdt_new_);
    x_new_.swap(x_try_);
    dxdt_new_.swap(dxdt_try_);
    t_old_ = t_new_;
    t_new_ = t;
    ++steps_;
    at_switching_time_ = switching_time && t == *switching_time;
    if (wheel_switched && t == wheel_switch) {
      // The held modes change here; the right-hand side is continuous across (the clamp is),
      // so q̈ on the new modes only restarts the stepper's FSAL derivative.
      plant.held = pending_modes_;
      dynamics(x_new_, dxdt_new_, t_new_);
      if (!at_switching_time_) dt_ = std::max(dt_, resume_dt);
    }
    if (at_switching_time_) {
      dt_ = std::max(dt_, resume_dt);  // the shortened step says nothing of the next one
    } else {
      switching_.Advance(t);
    }
    return StepOutcome::kAccepted;
  }
}

StepOutcome Integrator::AdvanceTo(Dynamics& dynamics, double t, long step_limit,
                                  bool evaluated_at_t) {
  while (t_new_ < t) {
    if (steps_ >= step_limit) return StepOutcome::kStalled;
    const StepOutcome outcome = Step(dynamics, evaluated_at_t ? std::optional(t) : std::nullopt);
    if (outcome != StepOutcome::kAccepted) return outcome;
  }
  return StepOutcome::kAccepted;
}

void Integrator::StateAt(double t, State& out) const {
  out.resize(x_new_.size());
  if (t == t_new_) {
    out = x_new_;
    return;
  }
  stepper_->controlled.stepper().calc_state(t, out, x_old_, dxdt_old_, t_old_, x_new_, dxdt_new_,
                                            t_new_);
}

}  // namespace guk
