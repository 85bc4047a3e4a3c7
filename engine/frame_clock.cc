#include "engine/frame_clock.h"

#include <algorithm>
#include <cmath>

#include "engine/scenario_config.h"

namespace guk {

namespace {

// Integers up to 2⁵³ are exact doubles, so (k·p)/m is one correctly rounded division.
constexpr double kExactInteger = 9007199254740992.0;

}  // namespace

FrameClock::FrameClock(double dt_out, double control_dt)
    : dt_out_(dt_out),
      control_dt_(control_dt),
      controls_per_frame_(std::max(1L, std::lround(dt_out / control_dt))) {
  // The smallest m with dt_out == p/m for an integer p: m = 10 for 0.1, 50 for 0.02, 3 for 1/3.
  // Denominators up to 1000 one by one, then the powers of ten up to 10⁶ (0.000123).
  auto try_denominator = [&](long m) {
    const double p = std::round(dt_out * static_cast<double>(m));
    if (p < 1 || p > kExactInteger || p / static_cast<double>(m) != dt_out) return false;
    numerator_ = static_cast<long>(p);
    denominator_ = m;
    return true;
  };
  if (!(dt_out > 0) || !std::isfinite(dt_out)) return;
  for (long m = 1; m <= 1000; ++m) {
    if (try_denominator(m)) return;
  }
  for (long m = 10000; m <= kMaxDenominator; m *= 10) {
    if (try_denominator(m)) return;
  }
}

FrameClock::FrameClock(const SimConfig& sim) : FrameClock(sim.dt_out, sim.control_dt) {}

double FrameClock::FrameTime(long k) const {
  const double kd = static_cast<double>(k);
  if (denominator_ > 0 && kd * static_cast<double>(numerator_) <= kExactInteger) {
    return kd * static_cast<double>(numerator_) / static_cast<double>(denominator_);
  }
  return kd * dt_out_;
}

double FrameClock::ControlTime(long k, long c) const {
  if (c == 0) return FrameTime(k);
  const double ticks =
      static_cast<double>(k) * static_cast<double>(controls_per_frame_) + static_cast<double>(c);
  const double denominator =
      static_cast<double>(denominator_) * static_cast<double>(controls_per_frame_);
  if (denominator_ > 0 && ticks * static_cast<double>(numerator_) <= kExactInteger &&
      denominator <= kExactInteger) {
    return ticks * static_cast<double>(numerator_) / denominator;
  }
  return static_cast<double>(k) * dt_out_ + static_cast<double>(c) * control_dt_;
}

}  // namespace guk
