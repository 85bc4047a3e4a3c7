#pragma once

// The instants of a run (DESIGN §2 "Switching"): frame k and control instant c of frame
// interval k, counted in integer ticks. When dt_out is a ratio p/m of small integers (every
// decimal such as 0.1 or 0.02 is, as 1/10 and 1/50), frame k is at t = k·p/m computed as one
// division (k·p)/m, which IEEE rounds correctly to the double nearest the exact value: frame
// 1216 of dt_out = 0.1 is 121.6, not 1216 × 0.1 = 121.60000000000001. Control instants are
// (k·r + c)·p/(m·r) with r = dt_out/control_dt. Otherwise (dt_out = π/10, say) t = k·dt_out
// and k·dt_out + c·control_dt, products and sums in double as before.

namespace guk {

struct SimConfig;

class FrameClock {
 public:
  // The largest denominator tried for dt_out = p/m.
  static constexpr long kMaxDenominator = 1000000;

  // control_dt divides dt_out (the scenario checks it): r = round(dt_out / control_dt).
  FrameClock(double dt_out, double control_dt);
  explicit FrameClock(const SimConfig& sim);

  double FrameTime(long k) const;
  // Control instant c ∈ [0, controls_per_frame) of frame interval k; c = 0 is FrameTime(k).
  double ControlTime(long k, long c) const;

  // The exact form, when found: dt_out = numerator / denominator (0 / 0 otherwise).
  long numerator() const { return numerator_; }
  long denominator() const { return denominator_; }

 private:
  double dt_out_;
  double control_dt_;
  long controls_per_frame_;
  long numerator_ = 0;
  long denominator_ = 0;
};

}  // namespace guk
