#pragma once

// Second-order jets: a value with its first and second time derivatives. Evaluating an
// expression of t on Jet{t, 1, 0} gives h, ḣ and ḧ exactly (no finite differences).

namespace guk {

struct Jet {
  double v = 0.0;   // value
  double d = 0.0;   // d/dt
  double dd = 0.0;  // d²/dt²

  static constexpr Jet Constant(double value) { return {value, 0.0, 0.0}; }
  static constexpr Jet Time(double t) { return {t, 1.0, 0.0}; }
};

// The jets of one quantity at up to kCount times, a structure of arrays: arithmetic on all
// lanes at once compiles to vector instructions, and each lane gets the very bits a Jet would.
// Six lanes hold one integrator step's times (dopri5's five distinct stage times and a frame's
// instant when the step reaches it) in three SSE2 vectors.
struct JetLanes {
  static constexpr int kCount = 6;
  double v[kCount] = {};
  double d[kCount] = {};
  double dd[kCount] = {};

  Jet Lane(int l) const { return {v[l], d[l], dd[l]}; }
  void Set(int l, const Jet& jet) {
    v[l] = jet.v;
    d[l] = jet.d;
    dd[l] = jet.dd;
  }
};

}  // namespace guk
