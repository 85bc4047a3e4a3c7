#pragma once

// Jets in several variables: an expression φ(q, t) of a few robot coordinates and time,
// evaluated along the motion (q, q̇) with q̈ = 0, gives
//   along.v  = φ,
//   along.d  = φ̇ = ∇φ·q̇ + ∂φ/∂t,
//   along.dd = φ̈ at q̈ = 0 = q̇ᵀ(∇²φ)q̇ + 2 ∂∇φ/∂t·q̇ + ∂²φ/∂t²,
// and grad[k] = ∂φ/∂q_k for each variable k. Together they are what a constraint row needs:
// φ̈ = ∇φ·q̈ + along.dd. The along part is the time jet of engine/expr/jet.h on the seeds
// q_k = {q_k, q̇_k, 0} and t = {t, 1, 0}; the gradient is first-order forward mode, each partial
// derivative f'(u) taken from the same jet functions (the d of f on {u, 1, 0}), so the two never
// disagree about a function's derivative. Exact: no finite differences anywhere.

#include <array>

#include "engine/expr/apply.h"
#include "engine/expr/jet.h"

namespace guk {

// The most variables (distinct robot coordinates) one constraint expression may use.
inline constexpr int kMaxStateVariables = 12;

struct StateJet {
  Jet along;
  std::array<double, kMaxStateVariables> grad = {};
};

namespace expr {

// grad_out = f1·grad over the first `count` entries; a zero entry stays exactly zero, so a
// variable an argument does not depend on never meets an infinite f' (sqrt at 0).
inline void ScaleGradient(double f1, const StateJet& u, int count, StateJet& out) {
  for (int k = 0; k < count; ++k) out.grad[k] = u.grad[k] == 0.0 ? 0.0 : f1 * u.grad[k];
}

inline StateJet ApplyUnaryState(OpCode op, const StateJet& u, int count) {
  StateJet out;
  out.along = ApplyUnary(op, u.along);
  const double f1 = ApplyUnary(op, Jet{u.along.v, 1.0, 0.0}).d;
  ScaleGradient(f1, u, count, out);
  return out;
}

inline StateJet ApplyBinaryState(OpCode op, const StateJet& a, const StateJet& b, int count) {
  StateJet out;
  out.along = ApplyBinary(op, a.along, b.along);
  // ∂f/∂a and ∂f/∂b at (a, b), each with the other argument held constant.
  const double fa = ApplyBinary(op, Jet{a.along.v, 1.0, 0.0}, Jet::Constant(b.along.v)).d;
  const double fb = ApplyBinary(op, Jet::Constant(a.along.v), Jet{b.along.v, 1.0, 0.0}).d;
  for (int k = 0; k < count; ++k) {
    const double from_a = a.grad[k] == 0.0 ? 0.0 : fa * a.grad[k];
    const double from_b = b.grad[k] == 0.0 ? 0.0 : fb * b.grad[k];
    out.grad[k] = from_a + from_b;
  }
  return out;
}

}  // namespace expr

}  // namespace guk
