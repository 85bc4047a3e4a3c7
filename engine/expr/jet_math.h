#pragma once

// Arithmetic and elementary functions on second-order jets (engine/expr/jet.h). Every function
// of one argument applies the chain rule to second order: for y = f(u), ẏ = f'(u) u̇ and
// ÿ = f''(u) u̇² + f'(u) ü. The names are capitalised so that they never hide std::sin and
// friends from unqualified calls on doubles inside namespace guk.

#include <math.h>  // sincos (a GNU extension)

#include <cmath>

#include "engine/expr/jet.h"

namespace guk {

// y = f(u) from f(u), f'(u) and f''(u). A zero derivative of u contributes exactly zero, so a
// constant argument stays constant even where f' is infinite (sqrt(0), asin(1)).
inline Jet ChainRule(const Jet& u, double f, double f1, double f2) {
  const double d = u.d == 0.0 ? 0.0 : f1 * u.d;
  const double dd = (u.d == 0.0 ? 0.0 : f2 * u.d * u.d) + (u.dd == 0.0 ? 0.0 : f1 * u.dd);
  return {f, d, dd};
}

inline bool IsConstant(const Jet& u) { return u.d == 0.0 && u.dd == 0.0; }

// Arithmetic.

inline Jet operator+(const Jet& a, const Jet& b) { return {a.v + b.v, a.d + b.d, a.dd + b.dd}; }
inline Jet operator-(const Jet& a, const Jet& b) { return {a.v - b.v, a.d - b.d, a.dd - b.dd}; }
inline Jet operator-(const Jet& a) { return {-a.v, -a.d, -a.dd}; }

// Leibniz: (ab)'' = a''b + 2a'b' + ab''.
inline Jet operator*(const Jet& a, const Jet& b) {
  return {a.v * b.v, a.d * b.v + a.v * b.d, a.dd * b.v + 2.0 * a.d * b.d + a.v * b.dd};
}

// From a = q b: q' = (a' − q b') / b and q'' = (a'' − 2 q' b' − q b'') / b.
inline Jet operator/(const Jet& a, const Jet& b) {
  const double q = a.v / b.v;
  const double dq = (a.d - q * b.d) / b.v;
  const double ddq = (a.dd - 2.0 * dq * b.d - q * b.dd) / b.v;
  return {q, dq, ddq};
}

// Trigonometric functions.

// sin x and cos x from one call of glibc's sincos, which gives the bits of std::sin and
// std::cos. Written out because the compiler, seeing cos needed only when u̇ ≠ 0 in the
// chain rule, would otherwise call sin and cos apart, each as dear as the pair.
inline void SinCos(double x, double& s, double& c) { ::sincos(x, &s, &c); }

inline Jet Sin(const Jet& u) {
  double s, c;
  SinCos(u.v, s, c);
  return ChainRule(u, s, c, -s);
}

inline Jet Cos(const Jet& u) {
  double s, c;
  SinCos(u.v, s, c);
  return ChainRule(u, c, -s, -c);
}

// sin(u + c) and cos(u + c) for a constant c from sin u and cos u, by angle addition:
// sin(u + c) = sin u cos c + cos u sin c, cos(u + c) = cos u cos c − sin u sin c, with the
// chain rule on the jet `sum` of u + c. No sin or cos is evaluated, and the rounding of u + c
// (up to half an ulp of u, 3e-14 at u = 300) does not reach the value.
struct SinCosPair {
  double sin, cos;
};
inline SinCosPair AngleSum(double sin_u, double cos_u, double cos_c, double sin_c) {
  return {sin_u * cos_c + cos_u * sin_c, cos_u * cos_c - sin_u * sin_c};
}

inline Jet ShiftedSin(const Jet& sum, double sin_u, double cos_u, double cos_c, double sin_c) {
  const auto [s, c] = AngleSum(sin_u, cos_u, cos_c, sin_c);
  return ChainRule(sum, s, c, -s);
}

inline Jet ShiftedCos(const Jet& sum, double sin_u, double cos_u, double cos_c, double sin_c) {
  const auto [s, c] = AngleSum(sin_u, cos_u, cos_c, sin_c);
  return ChainRule(sum, c, -s, -c);
}

// tan' = sec² = 1 + tan², tan'' = 2 tan sec².
inline Jet Tan(const Jet& u) {
  const double tangent = std::tan(u.v);
  const double secant2 = 1.0 + tangent * tangent;
  return ChainRule(u, tangent, secant2, 2.0 * tangent * secant2);
}

// asin' = (1 − u²)^(−1/2), asin'' = u (1 − u²)^(−3/2).
inline Jet Asin(const Jet& u) {
  const double one_minus_u2 = 1.0 - u.v * u.v;
  const double f1 = 1.0 / std::sqrt(one_minus_u2);
  return ChainRule(u, std::asin(u.v), f1, u.v * f1 / one_minus_u2);
}

// acos = π/2 − asin.
inline Jet Acos(const Jet& u) {
  const double one_minus_u2 = 1.0 - u.v * u.v;
  const double f1 = 1.0 / std::sqrt(one_minus_u2);
  return ChainRule(u, std::acos(u.v), -f1, -u.v * f1 / one_minus_u2);
}

// atan' = 1 / (1 + u²), atan'' = −2u / (1 + u²)².
inline Jet Atan(const Jet& u) {
  const double f1 = 1.0 / (1.0 + u.v * u.v);
  return ChainRule(u, std::atan(u.v), f1, -2.0 * u.v * f1 * f1);
}

// atan2(y, x) is the angle of (x, y): its rate is (x ẏ − y ẋ) / (x² + y²).
inline Jet Atan2(const Jet& y, const Jet& x) {
  const double radius2 = x.v * x.v + y.v * y.v;
  const double d = (x.v * y.d - y.v * x.d) / radius2;
  const double radius2_rate = 2.0 * (x.v * x.d + y.v * y.d);
  const double dd = (x.v * y.dd - y.v * x.dd) / radius2 - d * radius2_rate / radius2;
  return {std::atan2(y.v, x.v), d, dd};
}

// Hyperbolic functions.

// r = √(a² + b²) (std::hypot's value): ṙ = (a ȧ + b ḃ)/r, r̈ = (ȧ² + a ä + ḃ² + b b̈ − ṙ²)/r.
// At r = 0 a constant pair stays constant; a moving one has no derivative there (NaN).
inline Jet Hypot(const Jet& a, const Jet& b) {
  const double r = std::hypot(a.v, b.v);
  if (IsConstant(a) && IsConstant(b)) return Jet::Constant(r);
  const double d = (a.v * a.d + b.v * b.d) / r;
  const double dd = (a.d * a.d + a.v * a.dd + b.d * b.d + b.v * b.dd - d * d) / r;
  return {r, d, dd};
}

inline Jet Sinh(const Jet& u) {
  const double sh = std::sinh(u.v);
  return ChainRule(u, sh, std::cosh(u.v), sh);
}

inline Jet Cosh(const Jet& u) {
  const double ch = std::cosh(u.v);
  return ChainRule(u, ch, std::sinh(u.v), ch);
}

// tanh' = 1 − tanh², tanh'' = −2 tanh (1 − tanh²).
inline Jet Tanh(const Jet& u) {
  const double th = std::tanh(u.v);
  const double f1 = 1.0 - th * th;
  return ChainRule(u, th, f1, -2.0 * th * f1);
}

// Exponential, logarithm, roots.

inline Jet Exp(const Jet& u) {
  const double ex = std::exp(u.v);
  return ChainRule(u, ex, ex, ex);
}

inline Jet Log(const Jet& u) {
  const double inverse = 1.0 / u.v;
  return ChainRule(u, std::log(u.v), inverse, -inverse * inverse);
}

// sqrt' = 1 / (2 √u), sqrt'' = −1 / (4 u^(3/2)) = −sqrt' / (2u).
inline Jet Sqrt(const Jet& u) {
  const double root = std::sqrt(u.v);
  const double f1 = 0.5 / root;
  return ChainRule(u, root, f1, -0.5 * f1 / u.v);
}

// u^n for a constant n by the power rule, so that a negative base with an integer n works
// ((−2)^3 = −8 with derivative 3 (−2)² u̇). n = 0 and n = 1 are special-cased because
// n · u^(n−1) would be 0 · ∞ at u = 0.
inline Jet PowConstantExponent(const Jet& base, double n) {
  if (n == 0.0) return Jet::Constant(1.0);  // like std::pow: x^0 = 1 for every x
  const double f = std::pow(base.v, n);
  const double f1 = n == 1.0 ? 1.0 : n * std::pow(base.v, n - 1.0);
  const double f2 = n == 1.0 ? 0.0 : n * (n - 1.0) * std::pow(base.v, n - 2.0);
  return ChainRule(base, f, f1, f2);
}

// a^b. A constant b uses the power rule; otherwise a^b = exp(b log a), defined for a > 0. The
// value is std::pow's (exact for 2^3), the derivatives are those of exp(b log a): with
// L = b log a, (a^b)' = a^b L' and (a^b)'' = a^b (L'' + L'²). Where a^b is 0 its derivatives
// are taken as 0 (a constant 0 base, or an underflow), rather than 0 · ∞.
inline Jet Pow(const Jet& base, const Jet& exponent) {
  if (IsConstant(exponent)) return PowConstantExponent(base, exponent.v);
  const double power = std::pow(base.v, exponent.v);
  if (power == 0.0) return Jet::Constant(0.0);
  const Jet log_power = exponent * Log(base);
  return {power, power * log_power.d, power * (log_power.dd + log_power.d * log_power.d)};
}

// Piecewise functions: the jet of the branch that is chosen at this t.

inline Jet Abs(const Jet& u) { return u.v < 0.0 ? -u : u; }
inline Jet Min(const Jet& a, const Jet& b) { return b.v < a.v ? b : a; }
inline Jet Max(const Jet& a, const Jet& b) { return b.v > a.v ? b : a; }

// Comparisons and logic give constant jets 1 (true) and 0 (false); any value other than 0 is
// true (as in C, NaN is true).

inline Jet Truth(bool value) { return Jet::Constant(value ? 1.0 : 0.0); }
inline bool IsTrue(const Jet& u) { return u.v != 0.0; }

inline Jet Less(const Jet& a, const Jet& b) { return Truth(a.v < b.v); }
inline Jet LessEqual(const Jet& a, const Jet& b) { return Truth(a.v <= b.v); }
inline Jet Greater(const Jet& a, const Jet& b) { return Truth(a.v > b.v); }
inline Jet GreaterEqual(const Jet& a, const Jet& b) { return Truth(a.v >= b.v); }
inline Jet Equal(const Jet& a, const Jet& b) { return Truth(a.v == b.v); }
inline Jet NotEqual(const Jet& a, const Jet& b) { return Truth(a.v != b.v); }
inline Jet And(const Jet& a, const Jet& b) { return Truth(IsTrue(a) && IsTrue(b)); }
inline Jet Or(const Jet& a, const Jet& b) { return Truth(IsTrue(a) || IsTrue(b)); }
inline Jet Not(const Jet& a) { return Truth(!IsTrue(a)); }

}  // namespace guk
