#pragma once

// Where the references change pieces within a step. h(t) and q₀ʳ(t) are smooth between the
// times where one of their piecewise functions (a ternary, a comparison, abs, min, max, atan2's
// cut) picks another piece; there h, ḣ or ḧ may jump, and with them the right-hand side (Fig. 3:
// Ṙ jumps at t = 300 s, and with it ḣ and ζ of (26)). A Dormand–Prince step across such a time
// integrates a jump its error estimate does not measure: Fig. 3's frames after t = 300 s were
// 5.5e-7 off in velocity. So the integrator ends the step at the last time on the old pieces,
// found here to the double, and starts the next one from the derivative on the new pieces, as
// integration restarts where the region flag changes (DESIGN §2 "Switching").

#include <cstdint>
#include <optional>
#include <vector>

#include "engine/dynamics.h"

namespace guk {

class SwitchingTimeFinder {
 public:
  // The pieces at t are the current ones: a run's start or restart, or the instant just after
  // a switching time.
  void Reset(const Dynamics& dynamics, double t);
  // A step accepted at t stayed on the pieces (Find found no stage off them, t's included):
  // t is the new start, at no evaluation.
  void Advance(double t) { t0_ = t; }
  // Whether the references have piecewise functions at all; without, Find never finds one.
  bool piecewise() const { return !pieces_.empty(); }

  // After a trial step to t1 from t0, the time of the last Reset or Advance, whose stage times
  // Dynamics::ExpectStep announced: when a stage in (t0, t1] is on other pieces, the last time
  // in [t0, t1) still on t0's (its successor double is not), by bisection; else nothing.
  std::optional<double> Find(const Dynamics& dynamics, double t1);

 private:
  // Whether t is on the current pieces, evaluated alone.
  bool OnPieces(const Dynamics& dynamics, double t);

  double t0_ = 0.0;                    // the last Reset's or Advance's time
  std::vector<std::uint64_t> pieces_;  // the pieces there
  std::vector<std::uint64_t> work_;    // the pieces being compared
};

}  // namespace guk
