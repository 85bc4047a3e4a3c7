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

}  // namespace guk
